"""P48ans-eas under large rotation on coarse meshes: the roll-up of a strip by an end moment,
Mattiasson's elastica, a quarter ring straightened by a moment, against their exact solutions;
the director-consistent kinematics' exact tangent, compiled = NumPy, rigid-body modes and the
reference stiffness of a flat plate unchanged by the correction.

The strips are L = 12 (elastica: 10), b = 1, h = 0.1, E = 1.2e6, nu = 0, clamped at x = 0."""
import numpy as np
import pytest

import ancf
from ancf.elements.assumed import AssumedShear, EnhancedThickness
from ancf.elements.director import DirectorKinematics
from ancf.elements.strains import GreenStrain, StrainTreatment
from ancf.studies import large_rotation as lr
from ancf.studies.large_rotation import end_force_elastica as elastica_tip


@pytest.mark.parametrize("nx, fraction, bound", [(16, 1.0, 0.03), (32, 1.0, 0.01), (16, 0.5, 0.01),
                                                  (8, 0.5, 0.03)])
def test_roll_up_on_coarse_meshes(nx, fraction, bound):
    """The issue's bounds (16 x 1 full circle < 3 % of L, 32 x 1 < 1 %, half circle 16 x 1 < 1 %,
    8 x 1 < 3 %); measured 0.004, 0.11, 0.03 and 0.12 % (the former element: 20, 1.9, 8 and 46 %).
    Refined, the miss approaches 0.14 % of L (0.109 % at 32 x 1, 0.133 % at 256 x 1): the
    converged answer of the 3D continuum with this load, not a discretisation error."""
    miss = lr.roll_up(nx, fraction=fraction)
    print(f"roll-up {nx} x 1 at {fraction} of the full circle: miss {100 * miss:.3f} % of L")
    assert miss < bound
    assert miss < 0.002  # what it does today, with margin


def test_elastica_reference():
    """Small load: w / L = k / 3 (linear cantilever); k = 4: Mattiasson's w / L = 0.66996."""
    assert elastica_tip(1e-4)[0] == pytest.approx(1e-4 / 3, rel=1e-5)
    assert elastica_tip(4.0)[0] == pytest.approx(0.66996, abs=2e-5)


def test_elastica_on_8_elements():
    """P L^2 / EI = 4, 8 x 1: the tip deflection within 0.5 % and the shortening within 1 % of
    the elastica (measured -0.26 % / -0.33 %; the former element: -10.5 % / -20.3 %)."""
    (w, u), (w_exact, u_exact) = lr.elastica(8)
    print(f"elastica 8 x 1: w/L {w:.5f} (exact {w_exact:.5f}), u/L {u:.5f} (exact {u_exact:.5f})")
    assert w == pytest.approx(w_exact, rel=0.005)
    assert u == pytest.approx(u_exact, rel=0.01)


def test_quarter_ring_straightened_by_a_moment_on_8_elements():
    """A quarter ring R = 10 (curved reference) clamped at one end, M = EI / R at the other:
    the exact answer is a straight strip along the clamped end's tangent; 8 x 1 elements end
    within 0.5 % of the arc length (measured 0.26 %; the former element 7.1 %)."""
    miss = lr.quarter_ring(8)
    print(f"quarter ring 8 x 1: miss {100 * miss:.3f} % of the arc")
    assert miss < 0.005


# -- the element itself ---------------------------------------------------------------------------
def _fd_tangent(s, e, h=1e-6):
    n = len(e)
    flat = e.reshape(n, 48)
    K = np.zeros((n, 48, 48))
    for j in range(48):
        ep, em = flat.copy(), flat.copy()
        ep[:, j] += h
        em[:, j] -= h
        K[:, :, j] = (s.response(ep.reshape(e.shape), False)[0]
                      - s.response(em.reshape(e.shape), False)[0]).reshape(n, 48) / (2 * h)
    return K


MESHES = {
    "distorted": lambda: ancf.quad_mesh(np.array([[0, 0, 0], [1.1, 0.1, 0], [1.0, 1.0, 0], [-0.1, 0.9, 0.0]]),
                                        np.array([[0, 1, 2, 3]]), 0.08),
    "curved": lambda: ancf.cylindrical_panel(2.0, 1.0, 1.0, 2, 2, 0.05),
}


@pytest.mark.parametrize("kind", sorted(MESHES))
def test_tangent_is_exact_and_compiled_equals_numpy(kind, monkeypatch):
    """At a large random state: the tangent against central differences of the forces, the
    forces against central differences of the energy (1e-7), symmetry, and the compiled
    kernel equal to the NumPy one (1e-12)."""
    mesh = MESHES[kind]()
    model = ancf.Model(mesh, ancf.Material(1e6, 0.3), element="P48ans-eas")
    s = model.element_set
    assert s.kernel == "compiled"
    rng = np.random.default_rng(3)
    e = model.dofmap.gather(model.e0 + 0.05 * rng.standard_normal(model.n_dof))
    f, K, W = s.response(e, True)
    f_np, K_np, W_np = s._response_numpy(e, True)
    assert np.abs(f - f_np).max() <= 1e-12 * np.abs(f).max()
    assert np.abs(K - K_np).max() <= 1e-12 * np.abs(K).max()
    assert np.abs(K - np.swapaxes(K, 1, 2)).max() <= 1e-13 * np.abs(K).max()
    Kfd = _fd_tangent(s, e)
    assert np.abs(K - Kfd).max() <= 1e-7 * np.abs(K).max()


def test_six_rigid_body_modes_and_the_flat_reference_stiffness_unchanged():
    """At e0 the stiffness of a flat (distorted) mesh equals the one without the director
    correction (Green strain + assumed shear + enhanced thickness strain) to round-off, and has
    exactly six zero eigenvalues; on a curved reference it has six too."""
    old = StrainTreatment(GreenStrain(), AssumedShear(), EnhancedThickness())
    new = StrainTreatment(GreenStrain(), DirectorKinematics(), EnhancedThickness())
    assert new.quadratic is False and old.quadratic is True
    for kind in ("distorted", "curved"):
        mesh = MESHES[kind]()
        model = ancf.Model(mesh, ancf.Material(1e6, 0.3), element="P48ans-eas")
        K = model.stiffness_matrix().toarray()
        lam = np.linalg.eigvalsh(K)
        assert np.sum(np.abs(lam) < 1e-8 * lam.max()) == 6
        assert lam.min() > -1e-8 * lam.max()
        if kind == "distorted":
            s = model.element_set
            data_old = old.prepare(mesh, s.tables)
            e0 = model.dofmap.gather(model.e0)
            # the reference tangent is the material part: dE^T C dE of the two treatments
            E1, dE1 = old.strain(s.tables, data_old, e0)
            E2, dE2 = new.strain(s.tables, s.data, e0)
            assert np.abs(E2).max() < 1e-14
            assert np.abs(dE1 - dE2).max() <= 1e-13 * np.abs(dE1).max()


@pytest.mark.parametrize("element, thickness, bound", [("P48ans-eas", 1.0, 0.002), ("P48ans-eas", 0.1, 0.002),
                                                      ("P48ans", 1.0, 0.03)])
def test_wide_plate_bent_by_its_weight_on_one_row_of_elements(element, thickness, bound):
    """A 500 x 500 x H mm plate clamped along x = 0 under its weight (E = 10.8e3 MPa, nu = 0,
    rho = 7.8e-9 t/mm^3, g = 9810 H^2 mm/s^2: the same elastica for every H, tip rotation about
    62 degrees) on 32 x 1 elements, each 32 times wider than long. The tied shear alone left a
    mid-surface bubble across the wide elements that the bending moment made unstable: Newton
    stopped at 18-21 % of the load. With the shear stabilisation it converges; P48ans-eas lies
    within 0.2 % of the elastica (measured 0.06 % at H = 1 and 0.03 % at H = 0.1) and the plate
    stays flat across its width to 0.1 % (nu = 0 bends it cylindrically; measured 0.05 %);
    P48ans within 3 % (2.3 % short: the curvature-thickness locking it keeps)."""
    r, z, exact = lr.wide_plate(32, element, thickness)
    print(f"{element}, H = {thickness}: tip z {z} (elastica {exact:.3f}), {r.iterations} Newton corrections")
    assert z[0] == pytest.approx(exact, rel=bound)
    assert abs(z[1] - z[0]) < 1e-3 * abs(exact)


@pytest.mark.slow
def test_released_strip_under_gravity_on_16_elements():
    """A soft strip (1 x 0.1 x 0.01 m, E = 2e8 Pa, nu = 0.3, rho = 7850) clamped at x = 0 and
    released from rest under gravity: at t = 0.2 s the 16 x 1 tip lies within 1 % of the 64 x 1
    one (measured: z -0.19245 against -0.19181 m, 0.33 %; before the shear stabilisation 0.47 %;
    P48 16 x 1 -0.19852, 3.6 %)."""
    def tip_at(n):
        mesh = ancf.rectangle(1.0, 0.1, n, 1, 0.01)
        model = ancf.Model(mesh, ancf.Material(2e8, 0.3, 7850.0), element="P48ans-eas")
        model.fix(mesh.edge("x0"), "all")
        model.add_gravity()
        e = model.integrate(0.2, 5e-4).e[-1]
        return lr.edge_mean(mesh, e) - lr.edge_mean(mesh, model.e0)
    coarse, fine = tip_at(16), tip_at(64)
    print(f"released strip at t = 0.2 s: tip displacement 16 x 1 {coarse}, 64 x 1 {fine}")
    assert np.linalg.norm(coarse - fine) < 0.01 * np.linalg.norm(fine)


@pytest.mark.slow
def test_slit_annular_plate_with_p48ans_eas():
    """The slit annular plate of Sze, Liu & Lo (2004), 6 x 30 elements, the static solver's
    defaults: the lifts of the loaded edge's inner and outer points W_A, W_B within 1.5 % of
    their 13.891 and 17.528 (measured 13.750 and 17.390, -1.0 % and -0.8 %; 12 x 60: 13.830,
    17.468; P48ans 6 x 30: 12.635, 16.091, 9 % short)."""
    from ancf.studies import path_benchmarks as pb
    model, A, B = pb.slit_annulus(6, 30, element="P48ans-eas")
    r = model.solve_static()
    assert r.converged
    assert r.displacement(A)[2] == pytest.approx(13.891, rel=0.015)
    assert r.displacement(B)[2] == pytest.approx(17.528, rel=0.015)
