"""The command line as a user meets it: one-line errors with exit status 2 naming the input,
outputs replaced as a whole, permissions from the umask, interrupts that leave nothing behind,
checkpoint and resume."""
import json
import os
import signal
import stat
import subprocess
import sys
import time

import numpy as np
import pytest

from ancf.cli.main import main
from conftest import SMALL_STATIC, one_error

ROOT = os.path.join(os.path.dirname(__file__), "..")

STATIC = '\ntitle = "static"' + SMALL_STATIC + "steps = 2\n"

MODAL = STATIC.replace('type = "static"\nsteps = 2', 'type = "modal"\nmodes = 2').replace(
    '[[loads]]\ntype = "point"\nnode = 2\nforce = [0, 0, -1]\n', "")

DYNAMIC = """
title = "dynamic"
[geometry]
type = "rectangle"
lx = 0.6
ly = 0.3
nx = 2
ny = 1
thickness = 0.01
[material]
E = 1e7
nu = 0.3
rho = 1000
[[constraints]]
nodes = [0]
fix = "r"
[[loads]]
type = "gravity"
[analysis]
type = "dynamic"
t_end = T_END
dt = 1e-3
checkpoint_every = 10
[output]
every = 5
points = [[0.6, 0.3, 0.0]]
"""


def write(tmp_path, name, text, encoding="utf-8"):
    path = tmp_path / name
    path.write_bytes(text.encode(encoding) if isinstance(text, str) else text)
    return str(path)


# -- one-line errors -------------------------------------------------------------------
def test_version(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    import ancf
    assert capsys.readouterr().out.strip() == f"ancf {ancf.__version__}"


@pytest.mark.parametrize("argv, needle", [
    (["table1", "--max-mesh", "0"], "--max-mesh"),
    (["table1", "--max-mesh", "1"], "smallest Table 1 mesh"),
    (["example", "pendulum", "--dt", "0"], "--dt"),
    (["example", "pendulum", "--dt", "nan"], "must be finite"),
    (["example", "pendulum", "--t-end", "inf"], "must be finite"),
    (["example", "pendulum", "--rho-inf", "2"], "[0, 1]"),
    (["modes", "--E", "nan"], "must be finite"),
    (["modes", "--thickness", "-1"], "must be > 0"),
    (["modes", "--nx", "0"], "positive integer"),
    (["figure3", "--max-mesh", "0"], "--max-mesh"),
    (["run"], "CASE.toml"),
])
def test_bad_arguments_exit_2_with_one_line(argv, needle, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    one_error(capsys, needle)


def test_case_file_problems_name_the_file(tmp_path, capsys):
    folder = tmp_path / "a_folder.toml"
    folder.mkdir()
    assert main(["run", str(folder), "--quiet"]) == 2
    one_error(capsys, str(folder), "is a folder")
    latin = write(tmp_path, "latin.toml", STATIC.replace('title = "static"', 'title = "Größe"'), encoding="latin-1")
    assert main(["run", latin, "--quiet"]) == 2
    one_error(capsys, latin, "not UTF-8")
    assert main(["run", str(tmp_path / "missing.toml"), "--quiet"]) == 2
    one_error(capsys, "missing.toml", "no such file")


def test_a_byte_order_mark_is_accepted(tmp_path, capsys):
    path = write(tmp_path, "bom.toml", b"\xef\xbb\xbf" + STATIC.encode())
    assert main(["run", path, "--out", str(tmp_path / "out"), "--quiet"]) == 0
    assert json.loads((tmp_path / "out" / "result.json").read_text())["title"] == "static"


def test_out_that_cannot_be_a_folder_is_refused_before_running(tmp_path, capsys):
    case = write(tmp_path, "case.toml", STATIC)
    afile = tmp_path / "afile"
    afile.write_text("keep me")
    assert main(["run", case, "--out", str(afile), "--quiet"]) == 2
    one_error(capsys, str(afile), "existing file")
    assert main(["run", case, "--out", str(afile / "sub"), "--quiet"]) == 2
    one_error(capsys, "is a file, not a folder")
    assert afile.read_text() == "keep me"
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("precious")
    assert main(["run", case, "--out", str(foreign), "--quiet"]) == 2
    one_error(capsys, "thesis.tex was not written by ancf")
    assert (foreign / "thesis.tex").read_text() == "precious"
    assert main(["table1", "--max-mesh", "2", "--json", str(tmp_path), "--quiet"]) == 2
    one_error(capsys, "--json", "is a folder")


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write anywhere")
def test_unwritable_out_is_refused(tmp_path, capsys):  # pragma: no cover - not as root
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    case = write(tmp_path, "case.toml", STATIC)
    assert main(["run", case, "--out", str(locked / "out"), "--quiet"]) == 2
    one_error(capsys, "permission denied")


# -- whole-folder replacement and permissions -----------------------------------------
def test_a_run_replaces_the_output_folder_as_a_whole(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", write(tmp_path, "s.toml", STATIC), "--out", str(out), "--quiet"]) == 0
    assert (out / "load_displacement.png").exists()
    assert main(["run", write(tmp_path, "m.toml", MODAL), "--out", str(out), "--quiet"]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert "load_displacement.png" not in names and "modes.png" in names  # nothing of the old case is left
    assert json.loads((out / "result.json").read_text())["analysis"] == "modal"
    assert sorted(os.listdir(tmp_path)) == ["m.toml", "out", "s.toml"]  # no staging folder beside it


@pytest.mark.parametrize("mask, file_mode, dir_mode", [(0o022, 0o644, 0o755), (0o077, 0o600, 0o700)],
                         ids=["022", "077"])
def test_outputs_follow_the_umask(mask, file_mode, dir_mode, tmp_path, capsys):
    old = os.umask(mask)
    try:
        out = tmp_path / "out"
        assert main(["run", write(tmp_path, "s.toml", STATIC), "--out", str(out), "--quiet"]) == 0
        json_out = tmp_path / "t.json"
        assert main(["table1", "--max-mesh", "2", "--json", str(json_out), "--quiet"]) == 0
    finally:
        os.umask(old)
    assert stat.S_IMODE(out.stat().st_mode) == dir_mode
    for p in [json_out, *out.rglob("*")]:
        assert stat.S_IMODE(p.stat().st_mode) == (dir_mode if p.is_dir() else file_mode), p


# -- interrupts, checkpoints and resume ---------------------------------------------------
def _spawn(args, cwd):
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "src"))
    return subprocess.Popen([sys.executable, "-m", "ancf.cli.main", *args], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for(pred, proc, timeout=120):
    t0 = time.time()
    while not pred():
        assert proc.poll() is None, proc.communicate()
        assert time.time() - t0 < timeout
        time.sleep(0.01)


@pytest.mark.parametrize("sig, code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)], ids=["SIGTERM", "SIGINT"])
def test_an_interrupted_run_leaves_nothing_and_resumes(sig, code, tmp_path):
    case = write(tmp_path, "dyn.toml", DYNAMIC.replace("T_END", "0.1"))
    out = tmp_path / "out"
    assert main(["run", write(tmp_path, "s.toml", STATIC), "--out", str(out), "--quiet"]) == 0
    earlier = (out / "result.json").read_text()  # an earlier result that must survive
    ckpt = tmp_path / "out.checkpoint.npz"
    proc = _spawn(["run", case, "--out", str(out), "--quiet"], tmp_path)
    _wait_for(ckpt.exists, proc)
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == code, stderr
    assert stderr.count("\n") == 1 and "interrupted by" in stderr and signal.Signals(sig).name in stderr
    assert sorted(os.listdir(tmp_path)) == ["dyn.toml", "out", "out.checkpoint.npz", "s.toml"]
    assert (out / "result.json").read_text() == earlier
    with np.load(ckpt) as d:
        t_stop = float(d["state_t"])
    assert 0 < t_stop < 0.1
    if sig == signal.SIGINT:
        return
    # resuming finishes the run and gives the uninterrupted answer
    assert main(["run", case, "--out", str(out), "--quiet", "--resume"]) == 0
    resumed = json.loads((out / "result.json").read_text())
    assert main(["run", case, "--out", str(tmp_path / "whole"), "--quiet"]) == 0
    whole = json.loads((tmp_path / "whole" / "result.json").read_text())
    assert resumed["steps"] == whole["steps"] == 100
    np.testing.assert_allclose(resumed["points"][0]["displacement"], whole["points"][0]["displacement"],
                               rtol=1e-9, atol=1e-12)


def test_resume_refuses_a_checkpoint_that_does_not_fit(tmp_path, capsys):
    case = write(tmp_path, "dyn.toml", DYNAMIC.replace("T_END", "0.02"))
    out = str(tmp_path / "out")
    assert main(["run", case, "--out", out, "--quiet", "--resume"]) == 2
    one_error(capsys, "--resume", "no checkpoint")
    assert main(["run", case, "--out", out, "--quiet"]) == 0
    other_dt = write(tmp_path, "dyn2.toml", DYNAMIC.replace("T_END", "0.04").replace("dt = 1e-3", "dt = 2e-3"))
    assert main(["run", other_dt, "--out", out, "--quiet", "--resume"]) == 2
    one_error(capsys, "dt")
    other_mesh = write(tmp_path, "dyn3.toml", DYNAMIC.replace("T_END", "0.04").replace("nx = 2", "nx = 3"))
    assert main(["run", other_mesh, "--out", out, "--quiet", "--resume"]) == 2
    one_error(capsys, "coordinates")
    static = write(tmp_path, "s.toml", STATIC)
    assert main(["run", static, "--out", out, "--quiet", "--resume"]) == 2
    one_error(capsys, "dynamic")


def test_dynamic_runs_announce_their_step_count(tmp_path, capsys):
    case = write(tmp_path, "dyn.toml", DYNAMIC.replace("T_END", "0.02"))
    assert main(["run", case, "--out", str(tmp_path / "out")]) == 0
    err = capsys.readouterr().err
    assert "20 steps of dt = 0.001 s" in err


def test_memory_estimate_refuses_a_model_beyond_the_available_memory(monkeypatch):
    import ancf
    from ancf import mesh as mesh_module
    m = ancf.rectangle(1, 1, 8, 8, 0.01)
    needed = mesh_module.model_bytes(m.n_nodes, m.n_elements)
    monkeypatch.setattr(mesh_module, "available_memory", lambda: needed // 2)
    with pytest.raises(ancf.MeshError, match="of memory"):
        ancf.Model(m, ancf.Material(1e9, 0.3))
    ancf.Model(m, ancf.Material(1e9, 0.3), check_memory=False)  # the override
    monkeypatch.setattr(mesh_module, "available_memory", lambda: 2 * needed)
    ancf.Model(m, ancf.Material(1e9, 0.3))


def test_a_staging_folder_of_a_killed_process_is_removed_by_the_next_run(tmp_path):
    """SIGKILL cannot be handled: the next run into the same folder removes what the dead
    process left (and leaves a live process's staging folder alone)."""
    from ancf.io.atomic import output_folder
    done = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    dead = int(done.stdout)
    (tmp_path / f".out.stage-{dead}-abc").mkdir()
    (tmp_path / f".out.stage-{os.getpid()}-live").mkdir()
    with output_folder(tmp_path / "out") as stage:
        (open(os.path.join(stage, "result.json"), "w")).close()
    assert sorted(os.listdir(tmp_path)) == [f".out.stage-{os.getpid()}-live", "out"]


def test_no_memory_check_overrides_the_estimate(tmp_path, monkeypatch, capsys):
    from ancf import mesh as mesh_module
    monkeypatch.setattr(mesh_module, "available_memory", lambda: 1000)  # bytes
    case = write(tmp_path, "s.toml", STATIC)
    assert main(["run", case, "--out", str(tmp_path / "a"), "--quiet"]) == 2
    one_error(capsys, "of memory", "--no-memory-check")
    assert main(["run", case, "--out", str(tmp_path / "b"), "--quiet", "--no-memory-check"]) == 0
