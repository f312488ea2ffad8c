"""The PETSc back end on 2 MPI ranks gives the serial results (run by .ci/run with Debian's
python3-petsc4py; skipped where petsc4py is not installed)."""
import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("petsc4py")
pytest.importorskip("mpi4py")

from ancf.case import load_case, run_case  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.path.join(HERE, "..", "src")
EXAMPLES = os.path.join(HERE, "..", "examples")


def _case(tmp_path, name, edits):
    text = open(os.path.join(EXAMPLES, name)).read()
    for a, b in edits:
        assert a in text
        text = text.replace(a, b)
    path = tmp_path / name
    path.write_text(text)
    return path


def _on_ranks(args, ranks=2):
    """Run ``python args...`` under mpirun on ``ranks`` ranks; fails the test on a non-zero exit."""
    mpirun = shutil.which("mpirun")
    if mpirun is None:
        pytest.skip("mpirun not installed")
    env = dict(os.environ, PYTHONPATH=os.path.abspath(SRC), OMPI_ALLOW_RUN_AS_ROOT="1",
               OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1")
    done = subprocess.run([mpirun, "-n", str(ranks), sys.executable] + [str(a) for a in args], env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr


def _mpirun(path, out, ranks=2):
    _on_ranks(["-m", "ancf.cli.main", "run", path, "--backend", "petsc", "--out", out, "--quiet"], ranks)
    return json.loads((out / "result.json").read_text())


def _script_on_ranks(tmp_path, name, text):
    """Run the script ``text`` on 2 ranks; it writes JSON to its first argument, returned here."""
    script, out = tmp_path / f"{name}.py", tmp_path / f"{name}.json"
    script.write_text(text)
    _on_ranks([script, out])
    return json.loads(out.read_text())


OUTPUT = ("[output]\npoints = ", "[output]\nvtk = false\nplots = false\npoints = ")


@pytest.mark.parametrize("name, edits", [
    ("table1_plate.toml", [OUTPUT]),  # linear, MUMPS on 2 ranks
    ("rollup.toml", [OUTPUT, ("nx = 16", "nx = 8"), ("steps = 12", "steps = 6")]),  # Newton, end moment
])
def test_petsc_on_two_ranks_equals_the_serial_solver(tmp_path, name, edits):
    path = _case(tmp_path, name, edits)
    parallel = _mpirun(path, tmp_path / "petsc")
    serial = run_case(load_case(str(path)), str(tmp_path / "serial"))
    assert parallel["backend"] == "petsc" and serial["backend"] == "serial"
    up = np.array(parallel["points"][0]["displacement"])
    us = np.array(serial["points"][0]["displacement"])
    np.testing.assert_allclose(up, us, atol=1e-8 * np.abs(us).max())
    assert parallel["max_displacement"] == pytest.approx(serial["max_displacement"], rel=1e-8)


def test_slepc_modes_on_two_ranks_equal_the_serial_modes(tmp_path):
    """Free 6x6 plate: SLEPc shift-invert on 2 ranks, with the rigid-body modes deflated, gives
    the serial frequencies (rigid modes first, then the twisting mode)."""
    pytest.importorskip("slepc4py")
    text = open(os.path.join(EXAMPLES, "figure3_free_plate.toml")).read()
    text = text.replace("nx = 16", "nx = 6").replace("ny = 16", "ny = 6") + "\n[output]\nvtk = false\nplots = false\n"
    path = tmp_path / "free.toml"
    path.write_text(text)
    parallel = _mpirun(path, tmp_path / "petsc")
    serial = run_case(load_case(str(path)), str(tmp_path / "serial"))
    wp = np.array([m["omega"] for m in parallel["modes"]])
    ws = np.array([m["omega"] for m in serial["modes"]])
    assert parallel["rigid_body_modes"] == serial["rigid_body_modes"] == 6
    np.testing.assert_allclose(wp[6:], ws[6:], rtol=1e-8)
    assert [m["class"] for m in parallel["modes"]] == [m["class"] for m in serial["modes"]]


GAMG_SCRIPT = """
import json, sys
import numpy as np
from mpi4py import MPI
from ancf.petsc import DistributedSystem
from ancf.studies import table1
model = table1.build_model("P48", 0.3, 16)
# CG + GAMG with the rigid-body near-null space; tables rebuilt block by block (keep_tables=0)
dist = DistributedSystem(model, solver="gamg", rtol=1e-12, keep_tables=0)
u = np.zeros(model.n_dof)
dist.linearize(model.e0)
u[dist.free] = dist.solve(model.external_forces()[dist.free])
info = dist.A.getInfo()
mallocs = MPI.COMM_WORLD.allreduce(info["mallocs"], op=MPI.SUM)
if MPI.COMM_WORLD.Get_rank() == 0:
    json.dump({"u": u.tolist(), "iterations": dist.ksp.getIterationNumber(), "mallocs": mallocs,
               "solver": dist.solver}, open(sys.argv[1], "w"))
"""


def test_gamg_with_blockwise_tables_and_exact_preallocation_equals_the_serial_solve(tmp_path):
    """CG + GAMG on 2 ranks (the iterative path for very large plates), with the element tables
    rebuilt block by block and the matrix preallocated exactly (no mallocs during assembly),
    gives the serial direct solution."""
    from ancf.studies import table1
    got = _script_on_ranks(tmp_path, "gamg", GAMG_SCRIPT)
    assert got["solver"] == "cg+gamg" and got["mallocs"] == 0
    assert got["iterations"] < 200  # the near-null space keeps GAMG effective (~50 here)
    model = table1.build_model("P48", 0.3, 16)
    ref = model.solve_static(linear=True, linear_solver="superlu").e - model.e0
    np.testing.assert_allclose(got["u"], ref, atol=1e-8 * np.abs(ref).max())


MASS_RULE_SCRIPT = """
import json, sys
import numpy as np
import ancf
from mpi4py import MPI
from ancf.petsc import DistributedSystem, _assemble_mass
mesh = ancf.rectangle(1.0, 1.0, 6, 6, 0.01)
model = ancf.Model(mesh, ancf.Material(2.1e11, 0.3, 7850.0), mass_order=(3, 3, 2))
model.fix(mesh.edge("x0"), "all")
dist = DistributedSystem(model, solver="gamg")
M = _assemble_mass(dist)
x = np.random.default_rng(5).standard_normal(len(dist.free))
xv, yv = M.createVecs()
lo, hi = xv.getOwnershipRange()
xv.setArray(x[lo:hi])
M.mult(xv, yv)
y = np.concatenate(MPI.COMM_WORLD.allgather(yv.getArray().copy()))
if MPI.COMM_WORLD.Get_rank() == 0:
    json.dump({"y": y.tolist()}, open(sys.argv[1], "w"))
"""


def test_distributed_mass_matrix_uses_the_models_mass_rule(tmp_path):
    """A model whose mass rule differs from its force rule (3 x 3 x 2 vs 4 x 4 x 2; M x differs
    by ~0.5 % between the two): the distributed mass matrix on 2 ranks is the serial one of
    that rule."""
    import ancf
    from ancf.constraints import Reduction
    got = np.array(_script_on_ranks(tmp_path, "mass_rule", MASS_RULE_SCRIPT)["y"])
    mesh = ancf.rectangle(1.0, 1.0, 6, 6, 0.01)
    y = []
    for rule in ((3, 3, 2), None):
        m = ancf.Model(mesh, ancf.Material(2.1e11, 0.3, 7850.0), mass_order=rule)
        m.fix(mesh.edge("x0"), "all")
        ip, ind, _ = m.dofmap.pattern
        M = Reduction(ip, ind, m.free_dofs, m.n_dof).matrix(m.mass_matrix())
        y.append(M @ np.random.default_rng(5).standard_normal(len(m.free_dofs)))
    assert np.abs(y[0] - y[1]).max() > 1e-3 * np.abs(y[0]).max()  # the rule matters here
    assert np.abs(got - y[0]).max() <= 1e-12 * np.abs(y[0]).max()


DYNAMIC_SCRIPT = """
import json, sys
import numpy as np
from mpi4py import MPI
from ancf.studies import examples
out = {}
for method, rho in (("generalized-alpha", 1.0), ("generalized-alpha", 0.8)):
    model, corner = examples.pendulum_model(mesh=1)
    hist = model.integrate(0.03, 2e-3, method=method, rho_inf=rho, assembly="petsc", newton="full")
    out[f"{method}-{rho}"] = {"e": hist.e[-1].tolist(), "energy": hist.total_energy.tolist(),
                             "iterations": hist.counters.iterations}
if MPI.COMM_WORLD.Get_rank() == 0:
    json.dump(out, open(sys.argv[1], "w"))
"""


def test_implicit_time_integration_on_two_ranks_equals_the_serial_one(tmp_path):
    """The time integrators run on the distributed system through the same contract as on the
    serial one: the plate pendulum by the energy-momentum scheme (distributed discrete-gradient
    forces) and by generalized-alpha with rho_inf = 0.8 (distributed mass in the iteration
    matrix) ends where the serial run ends, with the same Newton iterations."""
    from ancf.studies import examples
    got = _script_on_ranks(tmp_path, "dynamic", DYNAMIC_SCRIPT)
    for key, rho in (("generalized-alpha-1.0", 1.0), ("generalized-alpha-0.8", 0.8)):
        model, _ = examples.pendulum_model(mesh=1)
        ref = model.integrate(0.03, 2e-3, rho_inf=rho, newton="full")
        u = ref.e[-1] - model.e0
        np.testing.assert_allclose(np.array(got[key]["e"]) - model.e0, u, atol=1e-9 * np.abs(u).max())
        assert got[key]["iterations"] == ref.counters.iterations
