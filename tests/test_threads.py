"""The compiled kernels' parallel element loops give the results of one thread (the suite runs
on one thread, see conftest.py; this runs a separate process on two). Slow on a fresh machine:
it compiles the parallel forms of the kernels that have a serial twin (enhanced strains,
stresses, discrete gradient; ~1 min), which nothing else in the default run needs (small models
run the twins)."""
import os
import subprocess
import sys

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
    for element, diffs in json.loads(done.stdout).items():
        assert max(diffs) < 1e-13, (element, diffs)
