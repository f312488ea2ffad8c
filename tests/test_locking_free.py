"""P48ans (assumed transverse shear) and P48ans-eas (plus enhanced thickness strain): free of
shear locking and of Poisson thickness locking, checked against analytical values."""
import numpy as np
import pytest

import ancf
from ancf.studies import figure3, table1


def test_p48ans_has_no_shear_locking():
    """nu = 0, simply supported plate at 4x4: P48ans gives the same normalised deflection for
    H/L = 0.01, 0.001 and 0.0001 (within 0.5 %), while P48 locks ever more as H/L shrinks."""
    def w(element, h_over_l):
        model = table1.build_model(element, 0.0, 4, H=h_over_l, support="hard")
        return model.solve_static(linear=True).displacement(0)[2] / table1.reference_deflection(0.0, H=h_over_l)
    ans = [w("P48ans", h) for h in (0.01, 0.001, 0.0001)]
    p48 = [w("P48", h) for h in (0.01, 0.001, 0.0001)]
    assert max(ans) - min(ans) < 0.005 * np.mean(ans)
    assert p48[0] > 3 * p48[1] > 9 * p48[2]


def test_eas_removes_thickness_locking_on_the_simply_supported_plate():
    """nu = 0.3, correct normalisation, hard supports: within 1 % at 16x16, 0.2 % at 64x64."""
    for n, tol in ((16, 0.01), (64, 0.002)):
        model = table1.build_model("P48ans-eas", 0.3, n, support="hard")
        w = model.solve_static(linear=True).displacement(0)[2]
        assert w / table1.reference_deflection(0.3) == pytest.approx(1.0, rel=tol), n


@pytest.mark.parametrize("load", ["tip force", "self weight"])
def test_cantilever_strip_with_poisson_ratio(load):
    """0.508 x 0.0127 x 0.003175 m, 20 x 1, E = 71.7 GPa, nu = 0.33: within 1 % of beam theory
    (P48 is ~12 % stiff here)."""
    L, b, H, E, nu, rho = 0.508, 0.0127, 0.003175, 71.7e9, 0.33, 2810.0
    res = {}
    for element in ("P48", "P48ans-eas"):
        mesh = ancf.rectangle(L, b, 20, 1, H)
        model = ancf.Model(mesh, ancf.Material(E, nu, rho), element=element)
        model.fix(mesh.edge("x0"), "all")
        I = b * H**3 / 12
        if load == "tip force":
            for k in mesh.edge("x1"):
                model.add_point_force(k, (0, 0, -0.5))
            ref = L**3 / (3 * E * I)
        else:
            model.add_gravity((0, 0, -9.81))
            ref = rho * 9.81 * b * H * L**4 / (8 * E * I)
        r = model.solve_static(linear=True)
        res[element] = -np.mean([r.displacement(k)[2] for k in mesh.edge("x1")]) / ref
    assert res["P48ans-eas"] == pytest.approx(1.0, rel=0.01)
    assert res["P48"] < 0.9


@pytest.mark.parametrize("nu", [0.0, 0.3])
def test_cylindrical_roll_up_closes_with_poisson_ratio(nu):
    """Cylindrical bending (y displacements fixed, plane strain): M = 2 pi D b / L with
    D = E H^3 / (12 (1 - nu^2)) rolls the strip into a circle; the tip returns within 1 % of L."""
    L, b, H, E = 1.0, 0.1, 0.01, 2.1e11
    mesh = ancf.rectangle(L, b, 64, 1, H)
    model = ancf.Model(mesh, ancf.Material(E, nu), element="P48ans-eas")
    model.fix(mesh.edge("x0"), "all")
    model.fix(np.arange(mesh.n_nodes), ["r2", "rx2", "rz2"])
    D = E * H**3 / (12 * (1 - nu**2))
    model.add_end_moment(mesh.edge("x1"), 2 * np.pi * D * b / L, (0, -1, 0))
    r = model.solve_static(steps=24)
    tip = np.mean([r.position(k) for k in mesh.edge("x1")], axis=0)
    assert np.linalg.norm(tip - [0, b / 2, 0]) < 0.01 * L


# The elastica is a beam clamped with its cross-section free to contract: fix the position, the
# axial gradient r_x, and the rotations carried by r_y (x, z parts) and r_z (x part); r_y's width
# stretch and r_z's y and z parts stay free. Clamping "all" also freezes the Poisson contraction
# of the whole first element, an error of order nu^2 h / L (16x1, nu = 0.3: w -0.85 %, u -1.5 %).
BEAM_CLAMP = ["r", "rx", "ry1", "ry3", "rz1"]


@pytest.mark.parametrize("nu", [0.0, 0.3])
def test_thin_cantilever_follows_the_elastica(nu):
    """L/H = 100, P L^2 / EI = 1, 16 x 1 elements: w/L = 0.30172 and u/L = 0.05643 within 1 %."""
    L, b, H, E = 1.0, 0.01, 0.01, 2.1e11
    mesh = ancf.rectangle(L, b, 16, 1, H)
    model = ancf.Model(mesh, ancf.Material(E, nu), element="P48ans-eas")
    model.fix(mesh.edge("x0"), BEAM_CLAMP)
    EI = E * b * H**3 / 12
    for k in mesh.edge("x1"):
        model.add_point_force(k, (0, 0, -EI / L**2 / 2))
    r = model.solve_static(steps=4)
    d = np.mean([r.displacement(k) for k in mesh.edge("x1")], axis=0)
    assert -d[2] / L == pytest.approx(0.30172, rel=0.01)
    assert -d[0] / L == pytest.approx(0.05643, rel=0.01)


def test_roll_up_of_a_narrow_strip_closes_with_poisson_ratio():
    """Free edges, square section (b = H, so beam theory holds), nu = 0.3: M = 2 pi EI / L rolls
    the 64 x 1 strip into a circle; the tip returns within 0.25 % of L (measured 0.13 %, 32 x 1
    0.03 %; before the shear stabilisation 0.16 % on both, the 3D continuum's answer under this
    load, about (kappa H)^2 / 2 of the rotation at kappa H = 0.063: these elements are about as
    long as thick, where the stabilisation keeps much of the Green shear; tests/test_large_rotation.py,
    docs/locking-free.md)."""
    L, b, H, E = 1.0, 0.01, 0.01, 2.1e11
    mesh = ancf.rectangle(L, b, 64, 1, H)
    model = ancf.Model(mesh, ancf.Material(E, 0.3), element="P48ans-eas")
    model.fix(mesh.edge("x0"), "all")
    model.add_end_moment(mesh.edge("x1"), 2 * np.pi * E * b * H**3 / 12 / L, (0, -1, 0))
    r = model.solve_static(steps=24)
    tip = np.mean([r.position(k) for k in mesh.edge("x1")], axis=0)
    assert np.linalg.norm(tip - [0, b / 2, 0]) < 0.0025 * L


def test_free_plate_first_frequency_with_poisson_ratio():
    """nu = 0.3, 16x16, H/L = 0.01: within 0.5 % of the Kirchhoff value lambda_1 = 13.468."""
    assert figure3.run_row("P48ans-eas", 0.01, 16)["normalized"] == pytest.approx(1.0, abs=0.005)
