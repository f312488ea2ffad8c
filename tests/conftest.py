import os

# The test models are small (at most a few hundred elements): there the parallel element loops
# of the compiled kernels only add thread hand-offs, which on a shared 2-core machine cost far
# more than the work (measured at load 7: the default run took 656 s with 2 threads, 176 s with
# 1). So the suite runs the kernels on one thread (subprocesses inherit it);
# tests/test_threads.py checks that several threads give the same results.
# ANCF_TEST_THREADS=N runs the suite on N threads instead.
os.environ["NUMBA_NUM_THREADS"] = os.environ.get("ANCF_TEST_THREADS", "1")
# Tests that count the lines a command prints must not depend on whether an earlier test has
# already compiled a kernel: the compile notice is off in the suite (and its subprocesses);
# tests/test_compile_notice.py checks it.
os.environ["ANCF_COMPILE_NOTICE"] = "0"

import numpy as np  # noqa: E402
import pytest  # noqa: E402


def pytest_configure(config):
    # numba's pedantic SSA check while it compiles the inlined stages (harmless; the kernel module
    # filters it too, but pytest resets the filters inside each test). Here, not in pyproject.toml:
    # naming the category there imports numba before NUMBA_NUM_THREADS above is set.
    config.addinivalue_line("filterwarnings", "ignore::numba.core.errors.NumbaIRAssumptionWarning")


import ancf  # noqa: E402

STEEL = dict(E=2.1e11, nu=0.3, rho=7850.0)

#: a small static case file (2 x 1 clamped plate, a point force) that case and CLI tests vary
SMALL_STATIC = """
[geometry]
type = "rectangle"
lx = 1.0
ly = 0.5
nx = 2
ny = 1
thickness = 0.01
[material]
E = 1e9
nu = 0.3
rho = 1000
[[constraints]]
edge = "x0"
fix = "all"
[[loads]]
type = "point"
node = 2
force = [0, 0, -1]
[analysis]
type = "static"
"""


@pytest.fixture(params=ancf.element_names())
def element(request):
    """Every registered element variant."""
    return request.param


def one_error(capsys, *needles):
    """The one stderr line of a refused command, holding every needle."""
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "error:" in err, err
    for n in needles:
        assert n in err, err
    return err


def random_deformation(model, scale=0.1, seed=0):
    rng = np.random.default_rng(seed)
    return model.e0 + scale * rng.standard_normal(model.n_dof)


def distorted_2x2(thickness=0.02):
    """A 2 x 2 patch of distorted quadrilaterals with one interior node (4)."""
    nodes = np.array([[0, 0], [0.5, 0], [1, 0], [0, 0.5], [0.58, 0.43], [1, 0.5], [0, 1], [0.45, 1], [1, 1.0]])
    elements = np.array([[0, 1, 4, 3], [1, 2, 5, 4], [3, 4, 7, 6], [4, 5, 8, 7]])
    return ancf.quad_mesh(nodes, elements, thickness)

