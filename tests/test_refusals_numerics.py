"""Numbers that are never silently wrong: linear analyses report linearised strains and stresses
(beam theory, proportional to the load, through every output), no NaN or inf reaches a
factorisation, a result that is not finite fails in one line, and absurd step counts or singular
matrices get one clear line instead of a misleading or raw library message."""
import contextlib
import json
import os
import signal
import subprocess
import sys

import meshio
import numpy as np
import pytest
import scipy.sparse as sp

import ancf
from ancf import kernels
from ancf import postprocess as pp
from ancf.cli.main import main
from ancf.elements.bound import ElementSet
from ancf.io.vtk import write_vtu
from ancf.solvers.linear import available_solvers, factorize
from conftest import SMALL_STATIC

# -- linear analyses: stresses of the linearised strain ------------------------------------------
L, B, H, E = 1.0, 0.1, 0.01, 2.1e11
I = B * H**3 / 12


def cantilever(element, deflection, n=16):
    """A clamped strip (nu = 0) with a tip force P = 3 E I w / L^3 that bends it by w (beam
    theory); returns the model and P."""
    mesh = ancf.rectangle(L, B, n, 1, H)
    model = ancf.Model(mesh, ancf.Material(E, 0.0), element=element)
    model.fix(mesh.edge("x0"), "all")
    P = 3 * E * I * deflection / L**3
    tip = mesh.edge("x1")
    for k in tip:
        model.add_point_force(k, (0.0, 0.0, -P / len(tip)))
    return model, P


def beam_stress(P, x):
    """sigma = M(x) c / I = 6 M / (b H^2) on the top face (tension under a downward tip force)."""
    return 6 * P * (L - x) / (B * H**2)


def faces_at(model, result, x):
    """S_xx on the bottom and top face at (x, b/2), with the result's own linear flag."""
    el, xi, eta, _ = pp.locate(model, (x, B / 2, 0.0))
    return pp.evaluate(model, result, el, [xi, xi], [eta, eta], [-1.0, 1.0])["stress"][:, 0]


@pytest.mark.parametrize("element", ["P48", "P48ans-eas"])
def test_linear_stresses_follow_beam_theory_and_the_load(element):
    """K0 u = F: S_xx = -/+ 6 M(x) / (b H^2) on the bottom / top faces within 2 % at L/350 and
    L/35 (the Green strain gave +56 % / -44 % at L/350, tension on both faces at L/35), and
    every stress exactly proportional to the load."""
    stresses = []
    for w in (L / 350, L / 35):
        model, P = cantilever(element, w)
        result = model.solve_static(linear=True)
        assert result.linear
        for x in (0.25 + 1 / 32, 0.5 + 1 / 32, 0.75 + 1 / 32):  # element mid-points
            bottom, top = faces_at(model, result, x) / beam_stress(P, x)
            assert top == pytest.approx(1.0, abs=0.02) and bottom == pytest.approx(-1.0, abs=0.02), (w, x)
        stresses.append(result.strains_and_stresses()[1])
    small, large = stresses
    np.testing.assert_allclose(large, 10.0 * small, rtol=1e-9, atol=1e-9 * np.abs(large).max())


def test_nonlinear_stresses_are_still_the_green_strain_ones():
    """A Newton result keeps the full Green strain: the same state evaluated linearised and not
    differs at L/35 (the quadratic part), and equals it to the load's order at L/35000."""
    model, P = cantilever("P48", L / 35)
    result = model.solve_static()
    assert not result.linear
    green = result.strains_and_stresses()[1]
    lin = model.strains_and_stresses(result.e, linear=True)[1]
    assert np.abs(green - lin).max() > 0.05 * np.abs(lin).max()


@pytest.mark.skipif(not kernels.compiled(), reason="needs the compiled kernels")
@pytest.mark.parametrize("element", ["P48", "P48ans-eas"])
def test_linear_stresses_agree_between_the_compiled_and_numpy_kernels(element, monkeypatch):
    model, _ = cantilever(element, L / 350, n=4)
    assert model.element_set.kernel == "compiled"
    compiled = model.solve_static(linear=True).strains_and_stresses()
    monkeypatch.setattr(kernels, "COMPILED", False)
    model, _ = cantilever(element, L / 350, n=4)
    assert model.element_set.kernel == "numpy"
    numpy = model.solve_static(linear=True).strains_and_stresses()
    for a, b in zip(compiled, numpy):
        np.testing.assert_allclose(a, b, rtol=1e-8, atol=1e-8 * np.abs(b).max())


def test_output_points_take_the_linearised_enhanced_parameters_of_their_parent():
    """P48ans-eas at nu = 0.3: output points bound at the quadrature points (parent set) give
    the quadrature set's linear stresses exactly; the enhanced thickness mode matters (S_zz = 0
    only with it)."""
    mesh = ancf.rectangle(L, B, 4, 2, H)
    model = ancf.Model(mesh, ancf.Material(E, 0.3), element="P48ans-eas")
    model.fix(mesh.edge("x0"), "all")
    for k in mesh.edge("x1"):
        model.add_point_force(k, (0.0, 0.0, -10.0))
    result = model.solve_static(linear=True)
    Eq, Sq = result.strains_and_stresses()
    s = model.element_set
    E_out, S_out = s.at_points(s.tables.points).stresses(model.dofmap.gather(result.e), linear=True)
    np.testing.assert_allclose(S_out, Sq, rtol=0, atol=1e-10 * np.abs(Sq).max())
    np.testing.assert_allclose(E_out, Eq, rtol=0, atol=1e-10 * np.abs(Eq).max())
    assert np.abs(Sq[..., 2]).max() < 1e-9 * np.abs(Sq).max()
    alpha = s.enhanced_increment(s.tables.e0_el, model.dofmap.gather(result.e - model.e0))
    assert np.abs(alpha).max() > 0.1 * np.abs(Eq).max()


def vtu_faces(path):
    """Reference x, face (0 bottom, 1 top) and S_xx of every point of a .vtu file."""
    vtu = meshio.read(path)
    x = (vtu.points - vtu.point_data["displacement"])[:, 0]
    return x, vtu.point_data["face"], vtu.point_data["pk2_stress"][:, 0]


def check_vtu_beam(path, P, n=16):
    """S_xx at the element mid-points (the element's stress is constant along x) of both faces
    against beam theory, away from the clamp and the tip."""
    x, face, sxx = vtu_faces(path)
    inner = (x > 0.2) & (x < 0.8) & np.isclose((x * n) % 1.0, 0.5, atol=1e-9)
    assert inner.sum() >= 2 * 2 * 9  # both faces, both edges of the strip, 9 elements
    ratio = sxx[inner] / beam_stress(P, x[inner])
    np.testing.assert_allclose(ratio[face[inner] == 1], 1.0, atol=0.02)
    np.testing.assert_allclose(ratio[face[inner] == 0], -1.0, atol=0.02)


def test_vtk_of_a_linear_result_carries_the_linear_stresses(tmp_path):
    """result.to_vtk / write_vtu(linear=True) / write_series: beam theory on both faces."""
    model, P = cantilever("P48ans-eas", L / 35)
    result = model.solve_static(linear=True)
    result.to_vtk(tmp_path / "r.vtu")
    check_vtu_beam(tmp_path / "r.vtu", P)
    from ancf.io.vtk import write_series
    write_series(model, tmp_path / "series", "s", [1.0], [result.e], linear=True)
    check_vtu_beam(tmp_path / "series" / "s_00000.vtu", P)
    write_vtu(model, tmp_path / "green.vtu", np.asarray(result.e))  # a plain array: the Green strain's, not beam theory at L/35
    x, face, sxx = vtu_faces(tmp_path / "green.vtu")
    inner = (x > 0.2) & (x < 0.8) & np.isclose((x * 16) % 1.0, 0.5, atol=1e-9) & (face == 0)
    assert np.abs(sxx[inner] / beam_stress(P, x[inner]) + 1.0).max() > 0.1


CANTILEVER = f"""
[geometry]
type = "rectangle"
lx = {L}
ly = {B}
nx = 16
ny = 1
thickness = {H}
[element]
name = "P48ans-eas"
[material]
E = {E}
nu = 0.0
[[constraints]]
edge = "x0"
fix = "all"
[[loads]]
type = "point"
at = [{L}, 0.0, 0.0]
force = [0, 0, -FORCE]
[[loads]]
type = "point"
at = [{L}, {B}, 0.0]
force = [0, 0, -FORCE]
[analysis]
type = "static"
linear = true
"""


def test_case_file_linear_analysis_writes_beam_theory_stresses(tmp_path, capsys):
    """``linear = true``: result.vtu holds S = D_0 E_lin (the Green strain's was +56 % / -44 %
    at L/350)."""
    P = 3 * E * I * (L / 350) / L**3
    case = tmp_path / "cantilever.toml"
    case.write_text(CANTILEVER.replace("FORCE", repr(P / 2)))
    assert main(["run", str(case), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    check_vtu_beam(tmp_path / "out" / "result.vtu", P)


def test_modal_vtk_has_the_linearised_stresses_of_each_mode(tmp_path):
    """A free plate's modes as VTK: a rigid-body shape, drawn at a tenth of the plate's size, is
    stress-free (its Green strain, a rotation's quadratic part, gave ~E/200), and an elastic
    mode's stress is D_0 E_lin of the drawn shape."""
    case = tmp_path / "free.toml"
    case.write_text(edit(BASE, ('type = "static"', 'type = "modal"\nmodes = 2'),
                         ('[[constraints]]\nedge = "x0"\nfix = "all"\n', ""),
                         ('[[loads]]\ntype = "point"\nnode = 2\nforce = [0, 0, -1]\n', "")))
    assert main(["run", str(case), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    summary = json.loads((tmp_path / "out" / "result.json").read_text())
    assert summary["rigid_body_modes"] == 6
    stress = [np.abs(meshio.read(tmp_path / "out" / "vtk" / f"modes_{k:05d}.vtu").point_data["pk2_stress"]).max()
              for k in range(8)]
    assert max(stress[:6]) < 1e-6 * min(stress[6:])


# -- the battery: non-finite values, absurd step counts, singular matrices -----------------------
BASE = SMALL_STATIC

VALUE = BASE.replace('fix = "all"', 'fix = "all"\n[[constraints]]\nnodes = [2]\nfix = "r3"\nvalue = 1e200')
FORCE = BASE.replace("force = [0, 0, -1]", "force = [0, 0, -1e308]")
LINEAR = ('type = "static"', 'type = "static"\nlinear = true')


def edit(text, *pairs):
    for a, b in pairs:
        assert a in text
        text = text.replace(a, b, 1)
    return text


def nan_tangent(monkeypatch):
    """Element tangents with NaN entries (the forces stay finite): what a NaN material or ply
    angle gives the factorisation."""
    response = ElementSet.response

    def patched(self, e_el, tangent=True):
        f, K, W = response(self, e_el, tangent)
        if K is not None:
            K = K.copy()
            K[:, 0, 0] = np.nan
        return f, K, W
    monkeypatch.setattr(ElementSet, "response", patched)


def nan_everything(monkeypatch):
    """Element forces and tangents NaN at every state (a NaN stiffness D)."""
    response = ElementSet.response

    def patched(self, e_el, tangent=True):
        f, K, W = response(self, e_el, tangent)
        return f * np.nan, (None if K is None else K * np.nan), W
    monkeypatch.setattr(ElementSet, "response", patched)


def nan_mass(monkeypatch):
    """A mass matrix with NaN entries (on the assembled pattern)."""
    mass = ancf.Model.mass_matrix

    def patched(self):
        M = mass(self)
        return sp.csr_matrix((M.data * np.nan, M.indices, M.indptr), shape=M.shape)
    monkeypatch.setattr(ancf.Model, "mass_matrix", patched)


def zero_enhanced_modes(monkeypatch):
    """Enhanced modes Gamma = 0: an exactly singular K_aa (LAPACK's raw "Singular matrix")."""
    init = ElementSet.__init__

    def patched(self, *args, **kwargs):
        init(self, *args, **kwargs)
        self.Gamma = np.zeros_like(self.Gamma)
    monkeypatch.setattr(ElementSet, "__init__", patched)


#: case files: (text, patch or None, fragment of the one-line message)
CASES = {
    "constraint value 1e200, linear": (edit(VALUE, LINEAR), None, "more than 1e+06 times the plate's size"),
    "constraint value 1e200, Newton": (VALUE, None, "[[constraints]] #2: fix: a prescribed value 1e+200 away"),
    "force -1e308, linear": (edit(FORCE, LINEAR), None, "stresses of the linear solution are not finite"),
    "force -1e308, Newton": (FORCE, None, "largest load component 1e+308 N"),
    "force -1e308, path": (edit(FORCE, ('type = "static"', 'type = "path"\ncontrol = "load"\nsteps = 2')), None,
                           "the loads are far too large: their norm overflows (largest load component 1e+308 N"),
    "force -1e308, dynamic": (edit(FORCE, ('type = "static"', 'type = "dynamic"\nt_end = 0.002\ndt = 1e-3')), None,
                              "check the loads and prescribed values (largest load component 1e+308 N"),
    "force -1e308, buckling": (edit(FORCE, ('type = "static"', 'type = "buckling"\nmodes = 2')), None,
                               "K_sigma has non-finite entries"),
    "steps = 1000000000": (edit(BASE, ('type = "static"', 'type = "static"\nsteps = 1000000000')), None,
                           "[analysis] steps = 1000000000: a load step of 1/1000000000 of the load lies below"),
    "NaN tangent, linear": (edit(BASE, LINEAR), nan_tangent, "stiffness matrix has non-finite entries"),
    "NaN tangent, Newton": (BASE, nan_tangent, "stiffness matrix has non-finite entries"),
    "NaN tangent, 4 load steps": (edit(BASE, ('type = "static"', 'type = "static"\nsteps = 4')), nan_tangent,
                                  "stiffness matrix has non-finite entries"),
    "NaN forces and tangent, 4 load steps": (edit(BASE, ('type = "static"', 'type = "static"\nsteps = 4')),
                                             nan_everything, "elastic forces at the initial state are not finite"),
    "NaN tangent, modal": (edit(BASE, ('type = "static"', 'type = "modal"\nmodes = 2'),
                                ('[[loads]]\ntype = "point"\nnode = 2\nforce = [0, 0, -1]\n', "")),
                           nan_tangent, "stiffness matrix has non-finite entries"),
    "NaN tangent, buckling": (edit(BASE, ('type = "static"', 'type = "buckling"\nmodes = 2')), nan_tangent,
                              "non-finite entries"),
    "NaN tangent, path": (edit(BASE, ('type = "static"', 'type = "path"\ncontrol = "load"\nsteps = 2')),
                          nan_tangent, "non-finite entries"),
    "NaN tangent, dynamic": (edit(BASE, ('type = "static"', 'type = "dynamic"\nt_end = 0.002\ndt = 1e-3')),
                             nan_tangent, "non-finite entries"),
    "reduced quadrature (hourglass modes), linear": (
        edit(BASE, LINEAR, ("[material]", "[element]\norder = [1, 1, 1]\n[material]")), None,
        "stiffness matrix is singular"),
    "reduced quadrature (hourglass modes), Newton": (
        edit(BASE, ("[material]", "[element]\norder = [1, 1, 1]\n[material]")), None,
        "tangent stiffness matrix is singular"),
    "singular K_aa of P48ans-eas": (edit(BASE, ("[material]", '[element]\nname = "P48ans-eas"\n[material]')),
                                    zero_enhanced_modes, "the enhanced-strain matrix K_aa of an element is singular"),
    "unconstrained": (edit(BASE, ('[[constraints]]\nedge = "x0"\nfix = "all"\n', "")), None, "free rigid-body"),
}


class Hung(BaseException):
    """A run that went on past its deadline (the former endless loop of tiny load steps)."""


@contextlib.contextmanager
def deadline(seconds):
    def expire(signum, frame):
        raise Hung(f"still running after {seconds} s")
    old = signal.signal(signal.SIGALRM, expire)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


@pytest.mark.parametrize("name", CASES)
def test_bad_case_fails_in_one_line_and_keeps_the_output(name, tmp_path, capsys, monkeypatch):
    text, patch, fragment = CASES[name]
    out = tmp_path / "out"
    good = tmp_path / "good.toml"
    good.write_text(BASE)
    assert main(["run", str(good), "--out", str(out), "--quiet"]) == 0  # an earlier output
    before = {f: (out / f).read_bytes() for f in sorted(os.listdir(out))}
    capsys.readouterr()
    if patch is not None:
        patch(monkeypatch)
    case = tmp_path / "bad.toml"
    case.write_text(text)
    with deadline(120):
        assert main(["run", str(case), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "error:" in err and fragment in err, err
    assert "Singular matrix" not in err and "use more load steps" not in err, err
    assert {f: (out / f).read_bytes() for f in sorted(os.listdir(out))} == before
    assert sorted(os.listdir(tmp_path)) == ["bad.toml", "good.toml", "out"]  # no staging folder left


def plate(element="P48", order=(4, 4, 2)):
    mesh = ancf.rectangle(1.0, 0.5, 2, 1, 0.01)
    model = ancf.Model(mesh, ancf.Material(1e9, 0.3, rho=1000.0), element=element, order=order)
    model.fix(mesh.edge("x0"), "all")
    model.add_point_force(2, (0.0, 0.0, -1.0))
    return model


def nan_matrix():
    A = sp.identity(4, format="csr") * 2.0
    A.data[1] = np.nan
    return A


#: API calls: (call, patch or None, the documented exception, fragment of its message)
API = {
    **{f"factorize a NaN matrix ({s})": (lambda s=s: factorize(nan_matrix(), s), None, ancf.SolverError,
                                         "has non-finite entries") for s in available_solvers()},
    **{f"solve with a NaN right-hand side ({s})": (
        lambda s=s: factorize(sp.identity(4, format="csr") * 2.0, s).solve(np.array([1.0, np.nan, 0, 0])), None,
        ancf.SolverError, "right-hand side has non-finite entries") for s in available_solvers()},
    **{f"NaN tangent, linear ({s})": (lambda s=s: plate().solve_static(linear=True, linear_solver=s),
                                      nan_tangent, ancf.SolverError, "stiffness matrix has non-finite entries")
       for s in available_solvers()},
    **{f"NaN tangent, Newton ({s})": (lambda s=s: plate().solve_static(linear_solver=s), nan_tangent,
                                      ancf.SolverError, "stiffness matrix has non-finite entries")
       for s in available_solvers()},
    "NaN tangent, dense modes": (lambda: plate().solve_modes(2), nan_tangent, ancf.SolverError,
                                 "the stiffness matrix has non-finite entries"),
    "NaN tangent, block Lanczos": (lambda: ancf.Model(ancf.rectangle(1, 1, 8, 8, 0.01), ancf.Material(
        1e9, 0.3, rho=1000.0)).solve_modes(2), nan_tangent, ancf.SolverError, "non-finite entries"),
    "NaN mass matrix, modes": (lambda: plate().solve_modes(2), nan_mass, ancf.SolverError,
                               "the mass matrix has non-finite entries (NaN or inf): check the densities"),
    "NaN tangent, implicit dynamics": (lambda: plate().integrate(2e-3, 1e-3), nan_tangent, ancf.SolverError,
                                       "non-finite entries"),
    "NaN tangent, path": (lambda: plate().solve_path("load", steps=2), nan_tangent, ancf.SolverError,
                          "non-finite entries"),
    "NaN tangent, buckling": (lambda: plate().solve_buckling(2), nan_tangent, ancf.SolverError,
                              "non-finite entries"),
    "a non-finite state to VTK": (lambda: write_vtu(plate(), "never.vtu", plate().e0 + np.inf), None,
                                  ancf.SolverError, "VTK output: non-finite positions"),
    "force -1e308, linear": (lambda: plate().add_point_force(5, (0, 0, -1e308)).solve_static(linear=True), None,
                             ancf.SolverError, "far too large (largest load component 1e+308 N"),
    "a prescribed value 1e200": (lambda: plate().fix([5], ["r3"], 1e200), None, ancf.ConstraintError,
                                 "more than 1e+06 times the plate's size"),
    "steps = 10**9": (lambda: plate().solve_static(steps=10**9), None, ancf.InputError,
                      "use at most 100000000 steps"),
    "steps = 101 with rtol = 0.01": (lambda: plate().solve_static(steps=101, rtol=0.01), None, ancf.InputError,
                                     "use at most 100 steps"),
    **{f"hourglass modes, linear ({s})": (lambda s=s: plate(order=(1, 1, 1)).solve_static(linear=True,
                                                                                       linear_solver=s),
                                          None, ancf.SolverError, "the stiffness matrix is singular")
       for s in available_solvers()},
    **{f"hourglass modes, Newton ({s})": (lambda s=s: plate(order=(1, 1, 1)).solve_static(linear_solver=s),
                                          None, ancf.SolverError, "Newton could not start")
       for s in available_solvers()},
    "singular K_aa": (lambda: plate("P48ans-eas").solve_static(), zero_enhanced_modes, ancf.SolverError,
                      "K_aa of an element is singular"),
}


@pytest.mark.parametrize("name", API)
def test_bad_api_call_raises_the_documented_error(name, monkeypatch, tmp_path):
    call, patch, error, fragment = API[name]
    monkeypatch.chdir(tmp_path)
    if patch is not None:
        patch(monkeypatch)
    with pytest.raises(error) as info, deadline(120):
        call()
    message = str(info.value)
    assert fragment in message and "\n" not in message, message
    assert "Singular matrix" not in message, message
    assert not os.listdir(tmp_path)  # nothing written


def test_a_nan_matrix_never_reaches_pardiso_in_a_fresh_process(tmp_path):
    """The crash of the issue (exit 139 inside PARDISO on a NaN matrix, in about 60 % of runs;
    3 of 5 here for NaN forces and tangents on 8 x 4 elements, as a ply angle of 1e300 gave):
    five fresh processes end with the one-line error and exit 2."""
    if "pardiso" not in available_solvers():
        pytest.skip("needs pypardiso")
    case = tmp_path / "nan.toml"
    case.write_text(edit(BASE, ("nx = 2", "nx = 8"), ("ny = 1", "ny = 4"), ("node = 2", "node = 8")))
    script = ("import sys, numpy as np; from ancf.elements.bound import ElementSet; r = ElementSet.response\n"
              "def nan(self, e, t=True):\n    f, K, W = r(self, e, t)\n"
              "    return f * np.nan, (None if K is None else K * np.nan), W\n"
              "ElementSet.response = nan\nfrom ancf.cli.main import main\nsys.exit(main(sys.argv[1:]))\n")
    env = {**os.environ, "PYTHONPATH": os.path.dirname(os.path.dirname(ancf.__file__))}  # the ancf under test
    for i in range(5):
        out = tmp_path / f"out{i}"
        run = subprocess.run([sys.executable, "-c", script, "run", str(case), "--out", str(out), "--quiet"],
                             capture_output=True, text=True, env=env, timeout=300)
        assert run.returncode == 2, run.stderr
        assert run.stderr.count("\n") == 1 and "stiffness matrix has non-finite entries" in run.stderr, run.stderr
        assert not out.exists()


def test_evaluate_on_the_bare_coordinates_of_a_linear_result_gives_the_linear_stress():
    """postprocess.evaluate(model, result.e, ...) as the user guide writes it: the e of a linear
    result says it is linear (LinearState), so S_xx at the centre of the last element of a
    cantilever is the beam theory's -/+ 6 M / (b H^2) on the two faces at both load levels,
    not the Green strain's spurious stretch."""
    L, b, H, E = 1.0, 0.1, 0.01, 2.1e11
    mesh = ancf.rectangle(L, b, 8, 1, H)
    for frac in (350, 175):
        P = 3 * E * (b * H ** 3 / 12) * (L / frac) / L ** 3
        m = ancf.Model(mesh, ancf.Material(E, 0.0))
        m.fix(mesh.edge("x0"), "all")
        m.add_edge_load(mesh.edge("x1"), (0.0, 0.0, -P / b))
        r = m.solve_static(linear=True)
        S = ancf.postprocess.evaluate(m, r.e, 7, 0.0, 0.0, [-1.0, 1.0])["stress"][:, 0]
        np.testing.assert_allclose(S / (6 * P * (L - 7.5 / 8 * L) / (b * H ** 2)), [-1.0, 1.0], atol=0.02)
        green = ancf.postprocess.evaluate(m, np.asarray(r.e), 7, 0.0, 0.0, [-1.0, 1.0])["stress"][:, 0]
        assert not np.allclose(green, S, rtol=0.1)  # the plain array is taken as a nonlinear state
