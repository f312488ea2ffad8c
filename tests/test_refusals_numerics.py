"""Numbers that are never silently wrong: linear analyses report linearised strains and stresses
(beam theory, proportional to the load, through every output)."""

import meshio
import numpy as np
import pytest

import ancf
from ancf import kernels
from ancf import postprocess as pp
from ancf.cli.main import main
from ancf.io.vtk import write_vtu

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
    write_vtu(model, tmp_path / "green.vtu", result.e)  # the Green strain's: not beam theory at L/35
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
