"""Case files: examples run, malformed files fail cleanly, VTK and plots carry the solution."""
import json
import os
import tomllib

import numpy as np
import pytest

from ancf.case import load_case, run_case, validate
from ancf.cli.main import main
from conftest import SMALL_STATIC

BASE = SMALL_STATIC


MALFORMED = {
    "missing section": ("[material]", "[unused_material]", "unknown section"),
    "missing key": ("thickness = 0.01", "", "missing key 'thickness'"),
    "wrong type": ("nx = 2", 'nx = "two"', "expected integer"),
    "unknown element": ("[material]", '[element]\nname = "Q9"\n[material]', "expected one of"),
    "nu = 0.5": ("nu = 0.3", "nu = 0.5", "nu = 0.5"),
    "negative thickness": ("thickness = 0.01", "thickness = -0.01", "thickness = -0.01"),
    "negative E": ("E = 1e9", "E = -1e9", "E = -1000000000.0"),
    "contradicting constraints": ('[[loads]]', '[[constraints]]\nnodes = [0]\nfix = "r3"\nvalue = 0.5\n[[loads]]',
                                  "fixed twice"),
    "load on a missing node": ("node = 2", "node = 999", "does not exist"),
    "constraint on a missing node": ('edge = "x0"', "nodes = [1000]", "do not exist"),
    "empty mesh (nx = 0)": ("nx = 2", "nx = 0", "at least one element"),
    "empty quad mesh": ([('type = "rectangle"\nlx = 1.0\nly = 0.5\nnx = 2\nny = 1', 'type = "quad_mesh"\nnodes = []\nelements = []')],
                        None, "empty mesh"),
    "unknown key": ("E = 1e9", "E = 1e9\nyoung = 2", "unknown key 'young'"),
    "invalid TOML": ("[analysis]", "[analysis", "not valid TOML"),
    "unknown analysis": ('type = "static"', 'type = "creep"', "expected one of static"),
    "dynamic without dt": ('type = "static"', 'type = "dynamic"\nt_end = 1.0', "needs key 'dt'"),
    "negative dt": ('type = "static"', 'type = "dynamic"\nt_end = 1.0\ndt = -0.1', "dt = -0.1"),
    "modal without density": ([("rho = 1000", "rho = 0"), ('type = "static"', 'type = "modal"')], None,
                              "needs rho > 0"),
    "two node selections": ('edge = "x0"', 'edge = "x0"\nnodes = [0]', "exactly one node selection"),
    "unsafe predicate": ('edge = "x0"', "where = \"__import__('os').system('true')\"", "may be called"),
    "unknown coordinate": ('fix = "all"', 'fix = ["w"]', "coordinate name 'w'"),
    "unconstrained static": ('[[constraints]]\nedge = "x0"\nfix = "all"', "", "free rigid-body"),
    "gravity without density": ("rho = 1000", "rho = 0.0\n[[loads]]\ntype = \"gravity\"", "rho > 0"),
    "missing mesh file": ('type = "rectangle"\nlx = 1.0\nly = 0.5\nnx = 2\nny = 1', 'type = "gmsh"\nfile = "nowhere.msh"',
                          "cannot read"),
    # keys that do not apply to the chosen type are errors, not ignored
    "t_end in a static analysis": ('type = "static"', 'type = "static"\nt_end = 1.0', "t_end: does not apply"),
    "gravity with a force": ('[[loads]]\ntype = "point"\nnode = 2\nforce = [0, 0, -1]',
                             '[[loads]]\ntype = "gravity"\nforce = [0, 0, -1]', "force: does not apply"),
    "radius for a rectangle": ("thickness = 0.01", "thickness = 0.01\nradius = 2.0", "radius: does not apply"),
    "rho_inf for central differences": ('type = "static"', 'type = "dynamic"\nt_end = 0.01\ndt = 1e-3\n'
                                        'method = "central-difference"\nrho_inf = 0.5', "rho_inf: does not apply"),
    "every in a static analysis": ('type = "static"', 'type = "static"\n[output]\nevery = 2', "every: does not apply"),
    "every = 0": ('type = "static"', 'type = "dynamic"\nt_end = 0.01\ndt = 1e-3\n[output]\nevery = 0', "every = 0"),
    "every = -1": ('type = "static"', 'type = "dynamic"\nt_end = 0.01\ndt = 1e-3\n[output]\nevery = -1', "every = -1"),
    "report point off the plate": ('type = "static"', 'type = "static"\n[output]\npoints = [[5.0, 0.0, 0.0]]',
                                   "not on the plate"),
    "report point above the plate": ('type = "static"', 'type = "static"\n[output]\npoints = [[0.5, 0.2, 0.02]]',
                                     "not on the plate"),
    "point load off the plate": ("node = 2", "at = [0.5, 3.0, 0.0]", "not on the plate"),
    "nan": ("E = 1e9", "E = nan", "must be finite"),
    "inf in a vector": ("force = [0, 0, -1]", "force = [0, 0, -inf]", "must be finite"),
    "checkpoint_every = 0": ('type = "static"', 'type = "dynamic"\nt_end = 0.01\ndt = 1e-3\ncheckpoint_every = 0',
                             "checkpoint_every = 0"),
    "absurd step count": ('type = "static"', 'type = "dynamic"\nt_end = 1e6\ndt = 1e-6', "--allow-long"),
    "mesh beyond the memory": ("nx = 2\nny = 1", "nx = 100000\nny = 100000", "of memory"),
    "model beyond the memory": ("nx = 2\nny = 1", "nx = 3000\nny = 3000", "of memory"),
}


@pytest.mark.parametrize("name", MALFORMED)
def test_malformed_case_fails_with_one_clear_error_and_no_output(name, tmp_path, capsys):
    old, new, message = MALFORMED[name]
    text = BASE
    for a, b in (old if isinstance(old, list) else [(old, new)]):
        assert a in text
        text = text.replace(a, b, 1)
    path = tmp_path / "bad.toml"
    path.write_text(text)
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert message in err and str(path) in err
    assert err.count("error:") == 1 and err.count("\n") == 1
    assert not out.exists()
    assert not [p for p in os.listdir(tmp_path) if p.startswith(".out")]  # no staging folder left


def test_failed_run_keeps_earlier_results(tmp_path, capsys):
    good = tmp_path / "good.toml"
    good.write_text(BASE)
    out = tmp_path / "out"
    assert main(["run", str(good), "--out", str(out), "--quiet"]) == 0
    before = (out / "result.json").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(BASE.replace("nu = 0.3", "nu = 0.7"))
    assert main(["run", str(bad), "--out", str(out), "--quiet"]) == 2
    assert (out / "result.json").read_text() == before


def test_vtu_point_data_matches_the_solution(tmp_path):
    import meshio

    from ancf import postprocess as pp
    from ancf.case.build import build_model
    case = validate(tomllib.loads(BASE))
    run_case(case, str(tmp_path))
    vtu = meshio.read(tmp_path / "result.vtu")
    model, _ = build_model(case)
    e = model.solve_static().e
    # point 0 is element 0 at (xi, eta, zeta) = (-1, -1, -1); the last is the last element's (1, 1, 1)
    for idx, (el, xi, eta, zeta) in ((0, (0, -1, -1, -1)), (-1, (model.mesh.n_elements - 1, 1, 1, 1))):
        ref = pp.evaluate(model, e, el, xi, eta, zeta)
        np.testing.assert_allclose(vtu.point_data["displacement"][idx], ref["displacement"][0], atol=1e-12)
        np.testing.assert_allclose(vtu.point_data["pk2_stress"][idx], ref["stress"][0],
                                   atol=1e-9 * np.abs(ref["stress"]).max())
        np.testing.assert_allclose(vtu.points[idx], ref["position"][0], atol=1e-12)
    # the surface points are where the shape functions put them: the top of element 0's first
    # node lies H/2 above its (displaced) mid-surface node along the deformed fibre
    r_z = e[9:12]
    np.testing.assert_allclose(vtu.points[0], e[0:3] - 0.5 * model.mesh.thickness * r_z, atol=1e-12)


def test_every_plot_kind_renders_a_non_empty_png(tmp_path):
    from ancf import plot
    from ancf.studies import examples, figure2
    modal = figure2.run(k=8)
    plot.mode_panel(modal, [6, 7], tmp_path / "modes.png")
    plot.convergence([{"element": "P48", "h_over_l": 0.01, "mesh": n, "normalized": 1 + 1 / n} for n in (1, 2, 4)],
                     tmp_path / "conv.png")
    model, corner = examples.pendulum_model(mesh=1)
    hist = model.integrate(0.01, 2e-3)
    plot.energies(hist, tmp_path / "energy.png")
    plot.trajectory(hist.positions(corner), tmp_path / "traj.png")
    plot.load_displacement([{"mesh": f, "u": f * 0.1, "element": "node 3"} for f in (0.5, 1.0)], tmp_path / "ld.png")
    for name in ("modes", "conv", "energy", "traj", "ld"):
        assert (tmp_path / f"{name}.png").stat().st_size > 5000


def test_bottom_stress_at_the_centre_matches_the_navier_series():
    """P48ps, Table 1 plate, 32 x 32: S_xx at the bottom centre = 6 M_x / H^2 within 2 %."""
    from ancf import postprocess as pp
    from ancf.studies import table1
    nu, q, H = 0.3, 5.0, 0.01
    m = np.arange(1, 400, 2)[:, None]
    n = np.arange(1, 400, 2)[None, :]
    Mx = np.sum(16 * q / (np.pi**4 * m * n) * (m**2 + nu * n**2) / (m**2 + n**2) ** 2
                * np.sin(m * np.pi / 2) * np.sin(n * np.pi / 2))
    model = table1.build_model("P48ps", nu, 32)
    e = model.solve_static(linear=True).e
    el, xi, eta, zeta = pp.locate(model, (0.0, 0.0, -H / 2))
    S = pp.evaluate(model, e, el, xi, eta, zeta)["stress"][0]
    assert S[0] == pytest.approx(6 * Mx / H**2, rel=0.02)
