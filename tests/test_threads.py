"""The compiled kernels' parallel element loops give the results of one thread bit for bit (the
suite runs on one thread, see conftest.py; this runs a separate process on two): the solvers
choose the kernels' thread count by their timings (ancf.kernels.staged.adaptive), which must
not change a result. Slow on a fresh machine: it compiles the parallel forms of the kernels
that have a serial twin (enhanced strains, stresses, discrete gradient; ~1 min), which nothing
else in the default run needs (the suite runs the twins)."""
import os
import subprocess
import sys

import numpy as np
import pytest

CODE = r"""
import json, sys
import numba, numpy as np, ancf
from ancf.solvers.linear import threads as threads_context
rng = np.random.default_rng(1)
out = {}
for element in ("P48", "P48ans-eas"):
    model = ancf.Model(ancf.rectangle(1, 1, 8, 8, 0.01), ancf.Material(2.1e11, 0.3, 7850.0), element=element)
    e = model.e0 + 1e-3 * rng.standard_normal(model.n_dof)
    rows = {}
    e2 = e + 1e-4 * rng.standard_normal(model.n_dof)
    for threads in (1, 2):
        with threads_context(threads):  # as the solvers set it: small models get parallel kernels too
            assert numba.get_num_threads() == threads
            F, K, W = model.internal(e)
            Fd = model.algorithmic_forces(e, e2)  # the discrete gradient's kernel
            S = model.strains_and_stresses(e)[1]  # the stress kernel
        rows[threads] = (F, K.toarray(), Fd, S)
    out[element] = [float(np.abs(a - b).max() / np.abs(a).max()) for a, b in zip(rows[1], rows[2])]
# a static solve with the default threads (kernels by their timings: some calls on one thread,
# some on two) against one thread throughout (PARDISO on one thread in both at this size)
from ancf.kernels import staged
for element in ("P48", "P48ans", "P48ans-eas"):
    states = []
    for threads in (None, 1):
        mesh = ancf.rectangle(1.0, 0.1, 8, 1, 0.01)
        model = ancf.Model(mesh, ancf.Material(2.1e11, 0.3), element=element).fix(mesh.edge("x0"), "all")
        model.add_end_moment(mesh.edge("x1"), 0.25 * np.pi * 2.1e11 * 0.1 * 1e-6 / 12, (0, -1, 0))
        states.append(model.solve_static(steps=2, threads=threads).e)
    out["solve " + element] = [float(np.abs(states[0] - states[1]).max())]
out["timed"] = sorted({len(t.seconds) for t in staged._timings.values()})
print(json.dumps(out))
"""


@pytest.mark.slow
def test_two_threads_give_the_one_thread_results():
    pytest.importorskip("numba")
    env = dict(os.environ, NUMBA_NUM_THREADS="2",
               PYTHONPATH=os.path.join(os.path.dirname(__file__), "..", "src"))
    done = subprocess.run([sys.executable, "-c", CODE], env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    import json
    out = json.loads(done.stdout)
    assert out.pop("timed") == [2]  # the default solves timed their kernels on one and two threads
    for element, diffs in out.items():
        assert max(diffs) == 0.0, (element, diffs)


def test_kernel_threads_follow_the_timings():
    """The adaptive choice: each count once, then the faster, the other again after 4, 8, ...
    calls; a probe that finds the other count faster switches and looks again soon."""
    pytest.importorskip("numba")
    from ancf.kernels.staged import _Timing
    t = _Timing()
    assert t.pick(2) == 2
    t.record(2, 2, 1.0)
    assert t.pick(2) == 1
    t.record(1, 2, 3.0)  # two threads faster
    picks = []
    for _ in range(40):
        c = t.pick(2)
        picks.append(c)
        t.record(c, 2, 1.0 if c == 2 else 3.0)
    probes = [i for i, c in enumerate(picks) if c == 1]
    assert probes and all(b - a >= 4 for a, b in zip(probes, probes[1:]))  # rare, and rarer
    assert np.diff(probes).tolist() == sorted(np.diff(probes).tolist())
    for _ in range(8):  # the machine becomes busy: two threads now slow
        c = t.pick(2)
        t.record(c, 2, 20.0 if c == 2 else 3.0)
    assert t.pick(2) == 1
