"""Material laws on their own: parameter validation, stress = d psi / dE and tangent = dS/dE by
central differences, the small-strain limits, the compiled law equal to the NumPy one, and the
closed-form compressible Neo-Hooke / Mooney-Rivlin responses in uniaxial and equibiaxial
stretch."""
import numpy as np
import pytest
from scipy.optimize import brentq

import ancf
from ancf import materials as mat

HYPER = [ancf.NeoHookean(1e6, 0.3), ancf.MooneyRivlin(3e5, 1e5, 2e6), ancf.MooneyRivlin(4e5, 0.0, 5e5)]


@pytest.mark.parametrize("make, name", [
    (lambda: ancf.Orthotropic((1e9, 1e9, 1e9), (1.1, 0.1, 0.1), (1e8, 1e8, 1e8)), "positive definite"),
    (lambda: ancf.Orthotropic((1e9, 1e9, 1e9), (0.5, 0.5, 0.5), (1e8, 1e8, 1e8)), "positive definite"),
    (lambda: ancf.Orthotropic((1e9, -1e9, 1e9), (0.1, 0.1, 0.1), (1e8, 1e8, 1e8)), "^E ="),
    (lambda: ancf.Orthotropic((1e9, 1e9), (0.1, 0.1, 0.1), (1e8, 1e8, 1e8)), "^E ="),
    (lambda: ancf.Orthotropic((1e9, 1e9, 1e9), (0.1, 0.1, 0.1), (1e8, 0.0, 1e8)), "^G ="),
    (lambda: ancf.Ply(ancf.Material(1e9, 0.3), 0.0, 0.0), "^ply thickness ="),
    (lambda: ancf.Ply(ancf.Material(1e9, 0.3), -1e-3, 0.0), "^ply thickness ="),
    (lambda: ancf.Ply("steel", 1e-3, 0.0), "expected a material law"),
    (lambda: ancf.Laminate([]), "expected a list of ancf.Ply"),
    (lambda: ancf.NeoHookean(1e6, 0.5), "^nu ="),
    (lambda: ancf.NeoHookean(-1e6, 0.3), "^E ="),
    (lambda: ancf.MooneyRivlin(0.0, 0.0, 1e6), "^c10 \\+ c01"),
    (lambda: ancf.MooneyRivlin(1e5, -1.0, 1e6), "^c01 ="),
    (lambda: ancf.MooneyRivlin(1e5, 1e4, 0.0), "^kappa ="),
])
def test_invalid_law_parameters_raise_one_material_error_naming_them(make, name):
    with pytest.raises(ancf.MaterialError, match=name):
        make()


def test_laminate_ply_material_cannot_be_a_laminate():
    lam = ancf.Laminate([ancf.Ply(ancf.Material(1e9, 0.3), 1e-3, 0)])
    with pytest.raises(ancf.MaterialError, match="not a laminate"):
        ancf.Ply(lam, 1e-3, 0)


def test_orthotropic_with_isotropic_constants_is_the_isotropic_law():
    E, nu = 7e10, 0.33
    G = E / (2 * (1 + nu))
    o = ancf.Orthotropic((E, E, E), (nu, nu, nu), (G, G, G), k_s=5 / 6)
    m = ancf.Material(E, nu, k_s=5 / 6)
    np.testing.assert_allclose(o.stiffness(), mat.svk_3d(m), atol=1e-12 * E)
    np.testing.assert_allclose(o.plane_stress().D, mat.plane_stress(m), atol=1e-12 * E)
    # the compliance: E1 = 1 / S11, nu12 = -S12 E1, G12 = 1 / S66 from the stiffness inverse
    Ex, Ey = 1.7e11, 1.1e10
    o = ancf.Orthotropic((Ex, Ey, Ey), (0.28, 0.28, 0.4), (6e9, 6e9, 4e9))
    C = np.linalg.inv(o.stiffness())
    assert 1 / C[0, 0] == pytest.approx(Ex, rel=1e-12) and -C[0, 1] * Ex == pytest.approx(0.28, rel=1e-12)
    assert 1 / C[5, 5] == pytest.approx(6e9, rel=1e-12) and 1 / C[3, 3] == pytest.approx(4e9, rel=1e-12)


def test_rotation_about_the_normal_turns_the_axes():
    o = ancf.Orthotropic((1.7e11, 1.1e10, 1.1e10), (0.28, 0.28, 0.4), (6e9, 6e9, 4e9)).stiffness()
    R = mat.rotate_about_normal(o, np.pi / 2)
    perm = [1, 0, 2, 4, 3, 5]  # x <-> y: yz <-> xz
    np.testing.assert_allclose(R, o[np.ix_(perm, perm)], atol=1e-14 * np.abs(o).max())
    # an arbitrary angle: the energy of a strain in local axes equals that of the strain turned
    # into the law's axes, E_law = Q^T E Q
    th = 0.7
    E = np.array([1e-3, -4e-4, 2e-4, 3e-4, -1e-4, 5e-4])
    Et = np.array([[E[0], E[5] / 2, E[4] / 2], [E[5] / 2, E[1], E[3] / 2], [E[4] / 2, E[3] / 2, E[2]]])
    Q = np.array([[np.cos(th), -np.sin(th), 0], [np.sin(th), np.cos(th), 0], [0, 0, 1]])
    El = Q.T @ Et @ Q
    e_law = np.array([El[0, 0], El[1, 1], El[2, 2], 2 * El[1, 2], 2 * El[0, 2], 2 * El[0, 1]])
    assert E @ mat.rotate_about_normal(o, th) @ E == pytest.approx(e_law @ o @ e_law, rel=1e-12)


def _fd_check(response, E, h=1e-6):
    psi, S, C = response(E)
    Sfd = np.empty_like(S)
    Cfd = np.empty_like(C)
    for J in range(6):
        d = np.zeros(6)
        d[J] = h
        pp, Sp, _ = response(E + d)
        pm, Sm, _ = response(E - d)
        Sfd[:, J] = (pp - pm) / (2 * h)
        Cfd[:, :, J] = (Sp - Sm) / (2 * h)
    return np.abs(Sfd - S).max() / np.abs(S).max(), np.abs(Cfd - C).max() / np.abs(C).max()


@pytest.mark.parametrize("law", HYPER, ids=repr)
def test_hyperelastic_stress_and_tangent_match_central_differences(law):
    E = 0.1 * np.random.default_rng(1).standard_normal((40, 6))
    err_S, err_C = _fd_check(law.response, E)
    assert err_S < 1e-8 and err_C < 1e-8
    _, _, C = law.response(E)
    assert np.abs(C - np.swapaxes(C, 1, 2)).max() < 1e-12 * np.abs(C).max()


@pytest.mark.parametrize("law", HYPER, ids=repr)
def test_hyperelastic_small_strain_limit_is_st_venant_kirchhoff(law):
    """At E = 0: zero stress and energy, tangent = the isotropic SVK D of (lambda, mu); at strains
    t E the stress is D t E + O(t^2): no cancellation loses the small strains."""
    psi, S, C = law.response(np.zeros((1, 6)))
    assert psi[0] == 0 and np.abs(S).max() == 0
    D = law.stiffness()
    np.testing.assert_allclose(C[0], D, atol=1e-14 * np.abs(D).max())
    E = np.random.default_rng(2).standard_normal(6)
    for t in (1e-6, 1e-9, 1e-12):
        _, S, _ = law.response(t * E[None])
        assert np.abs(S[0] - t * E @ D).max() < 20 * t * np.abs(t * E @ D).max()
    if isinstance(law, ancf.NeoHookean):
        np.testing.assert_allclose(D, mat.svk_3d(ancf.Material(law.E, law.nu)), atol=1e-12 * law.E)


@pytest.mark.parametrize("law", HYPER + [ancf.Material(2e9, 0.3)], ids=repr)
def test_compiled_law_equals_the_numpy_law(law):
    from ancf.kernels.laws_numba import SCRATCH, law_point
    import numba as nb

    @nb.njit
    def run(code, Dt, P, E, S, C):
        L = np.empty(SCRATCH)
        psi = np.empty(len(E))
        for n in range(len(E)):
            psi[n] = law_point(code, Dt, P, 0, E[n], S[n], C[n], L)
        return psi
    E = 0.1 * np.random.default_rng(3).standard_normal((30, 6))
    S, C = np.empty((30, 6)), np.empty((30, 6, 6))
    psi = run(law.code, law.stiffness()[None], law.parameters()[None], E, S, C)
    p0, S0, C0 = law.response(E)
    assert np.abs(psi - p0).max() <= 1e-13 * np.abs(p0).max()
    assert np.abs(S - S0).max() <= 1e-13 * np.abs(S0).max()
    assert np.abs(C - C0).max() <= 1e-13 * np.abs(C0).max()


# -- closed forms in principal stretches (independent of the C-based implementation) ------------------
def kirchhoff_principal(law, lam):
    """Principal Kirchhoff stresses tau_i = lambda_i d psi / d lambda_i of the law at principal
    stretches lam (3,), from psi written in stretches. [Pa]"""
    lam = np.asarray(lam, dtype=float)
    J = lam.prod()
    if isinstance(law, ancf.NeoHookean):
        return law.mu * (lam ** 2 - 1) + law.lam * np.log(J)
    c10, c01, k = law.c10, law.c01, law.kappa
    I1, I2 = (lam ** 2).sum(), (lam[0] * lam[1]) ** 2 + (lam[1] * lam[2]) ** 2 + (lam[0] * lam[2]) ** 2
    return (c10 * J ** (-2 / 3) * (2 * lam ** 2 - 2 / 3 * I1)
            + c01 * J ** (-4 / 3) * (2 * lam ** 2 * (I1 - lam ** 2) - 4 / 3 * I2) + k * J * (J - 1))


def uniaxial(law, stretch):
    """Lateral stretch (tau_2 = tau_3 = 0) and nominal stress P_1 = tau_1 / lambda_1 [Pa]."""
    lt = brentq(lambda x: kirchhoff_principal(law, (stretch, x, x))[1], 0.2, 1.5, xtol=1e-15)
    return lt, kirchhoff_principal(law, (stretch, lt, lt))[0] / stretch


def equibiaxial(law, stretch):
    """Thickness stretch (tau_3 = 0) and nominal stress P_1 = P_2 [Pa]."""
    l3 = brentq(lambda x: kirchhoff_principal(law, (stretch, stretch, x))[2], 0.05, 1.5, xtol=1e-15)
    return l3, kirchhoff_principal(law, (stretch, stretch, l3))[0] / stretch


def test_closed_forms_agree_with_the_law_at_a_homogeneous_state():
    """The principal-stretch closed forms and the C-based laws agree on S = F^-1 P (a check of
    both before they are used as references)."""
    for law in HYPER:
        lam = np.array([1.7, 0.8, 0.9])
        tau = kirchhoff_principal(law, lam)
        E = np.zeros(6)
        E[:3] = 0.5 * (lam ** 2 - 1)
        _, S, _ = law.response(E[None])
        np.testing.assert_allclose(S[0, :3], tau / lam ** 2, rtol=1e-12)
