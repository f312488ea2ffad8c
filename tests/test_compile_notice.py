"""The one line before a compile: said when a kernel is about to compile, not when it is in
memory or in numba's cache (a second process), and the notice names what and how long."""
import os
import subprocess
import sys
import textwrap

ROOT = os.path.join(os.path.dirname(__file__), "..")

SCRIPT = textwrap.dedent("""
    import sys
    sys.path.insert(0, sys.argv[1])
    import numpy as np
    from ancf.kernels import notice
    import kern
    notice.notify = lambda text: print("NOTICE", text)
    x = np.arange(5.0)
    for _ in range(2):  # the second call is in memory: no notice
        notice.announce(kern.twice, (x,), "the test kernel", 3.0)
        print("RESULT", kern.twice(x).sum())
    notice.announce(kern.twice, (np.arange(3),), "the test kernel", 3.0)  # a new type: compiles
    print("RESULT", kern.twice(np.arange(3)).sum())
""")


def test_notice_is_said_once_before_a_compile_and_not_for_a_cached_kernel(tmp_path):
    (tmp_path / "kern.py").write_text("import numba\n\n@numba.njit(cache=True)\ndef twice(x):\n    return 2 * x\n")
    (tmp_path / "run.py").write_text(SCRIPT)
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "src"), NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    env.pop("ANCF_COMPILE_NOTICE", None)

    def run():
        out = subprocess.run([sys.executable, str(tmp_path / "run.py"), str(tmp_path)], env=env,
                             capture_output=True, text=True, timeout=300)
        assert out.returncode == 0, out.stderr
        return out.stdout.splitlines()

    first = run()
    notices = [line for line in first if line.startswith("NOTICE")]
    assert len(notices) == 2, first  # the float kernel, then the integer one
    assert "compiling the test kernel" in notices[0] and "about 3 s" in notices[0] and "once" in notices[0]
    assert [line for line in first if line.startswith("RESULT")] == ["RESULT 20.0"] * 2 + ["RESULT 6"]
    second = run()  # both loaded from the cache: nothing said, same results
    assert not [line for line in second if line.startswith("NOTICE")], second
    assert [line for line in second if line.startswith("RESULT")] == ["RESULT 20.0"] * 2 + ["RESULT 6"]
