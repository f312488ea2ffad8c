"""Linearised buckling against Euler and the plate-buckling coefficient, and the properties
of K_sigma that the method rests on."""
import numpy as np
import pytest

import ancf
from ancf.studies import path_benchmarks as pb


def test_clamped_free_strip_buckles_at_euler_load():
    """pi^2 EI / (4 L^2) within 0.5 % (8 x 1 P48 elements, nu = 0); on 16 x 1 the second load
    factor is the cantilever's second Euler load, (3 pi / 2)^2 EI / L^2 = 9 P_cr, within 1 %."""
    model, tip, P = pb.strip(n=8, element="P48")
    result = model.solve_buckling(k=2)
    assert result.load_factors[0] == pytest.approx(1.0, rel=0.005)
    assert pb.strip(n=16, element="P48")[0].solve_buckling(k=2).load_factors[1] == pytest.approx(9.0, rel=0.01)
    phi = result.shapes[:, 0].reshape(-1, 12)
    w = phi[tip, 2]
    assert np.abs(w).max() == pytest.approx(1.0)  # out of plane, largest at the tip
    assert np.abs(phi[:, 0]).max() < 1e-6  # no axial part


def test_simply_supported_square_plate_under_uniaxial_compression():
    """N_cr = 4 pi^2 D / b^2 within 1 % (16 x 16 P48ans-eas, nu = 0.3, b / H = 100); the next
    two are the modes of 2 and 3 half-waves, k = 6.25 and 11.11, within 2 %. The first mode
    has one half-wave each way: the deflection keeps one sign."""
    model, Ncr = pb.ss_plate(16)
    result = model.solve_buckling(k=3)
    assert result.load_factors[0] / Ncr == pytest.approx(1.0, rel=0.01)
    for m, lam in zip((2, 3), result.load_factors[1:]):
        assert lam / Ncr == pytest.approx(pb.plate_buckling_k(m) / 4, rel=0.02)
    w = result.shapes[:, 0].reshape(-1, 12)[:, 2]
    inside = np.abs(w) > 1e-6
    assert np.all(w[inside] > 0) or np.all(w[inside] < 0)


def test_k_sigma_is_exact_for_the_quadratic_tangent():
    """For strains quadratic in e (Green strain and its tied interpolations) the tangent is
    quadratic in e, so the central difference that defines K_sigma does not depend on its step:
    load factors equal to 1e-9 for steps of 1e-4 and 1e-1 of the model size. P48ans-eas's
    bending at the nodal fibre length is not quadratic: there the difference is O(step^2), and
    the default step of 1e-4 agrees with 1e-3 to 1e-8."""
    quadratic = [name for name in ancf.element_names() if ancf.get_element(name).strain.quadratic]
    assert "P48" in quadratic and "P48ans-eas" not in quadratic
    for element in ancf.element_names():
        model, Ncr = pb.ss_plate(2, element=element)
        a = model.solve_buckling(k=2, step=1e-4).load_factors
        if element in quadratic:
            np.testing.assert_allclose(a, model.solve_buckling(k=2, step=1e-1).load_factors, rtol=1e-9)
        else:
            np.testing.assert_allclose(a, model.solve_buckling(k=2, step=1e-3).load_factors, rtol=1e-8)


def test_prestressed_state_gives_the_same_critical_load():
    """About the static state at half the Euler load (a straight strip, nearly linear
    pre-buckling path) the remaining load factor is about 1/2: base + lambda agrees with the
    reference-state value within 1e-4; a result object carries its own load factor."""
    model, tip, P = pb.strip(n=8, element="P48")
    ref = model.solve_buckling(k=1).load_factors[0]
    half = model.solve_path(control="load", load_factor=0.5, steps=1, rotation_limit=0)
    pre = model.solve_buckling(k=1, e=half)
    assert pre.base == pytest.approx(0.5)
    assert pre.critical_loads[0] == pytest.approx(ref, rel=1e-4)
    assert pre.load_factors[0] == pytest.approx(ref - 0.5, rel=1e-3)


def test_sparse_and_dense_eigensolvers_agree(monkeypatch):
    """Above the dense limit ARPACK on the factorised K_0: the same load factors."""
    from ancf.solvers import buckling
    model, Ncr = pb.ss_plate(6)
    dense = model.solve_buckling(k=3).load_factors
    monkeypatch.setattr(buckling, "DENSE_LIMIT", 10)
    sparse = model.solve_buckling(k=3).load_factors
    np.testing.assert_allclose(sparse, dense, rtol=1e-8)


def test_buckling_past_a_stability_limit_is_refused_and_bad_input_named():
    model, tip, P = pb.strip(n=4, element="P48")
    beyond = model.solve_path(control="load", load_factor=1.2, steps=2, rotation_limit=0)
    assert beyond.negative_pivots[-1] == 1
    with pytest.raises(ancf.SolverError, match="negative eigenvalue"):
        model.solve_buckling(e=beyond)
    with pytest.raises(ancf.InputError, match="k ="):
        model.solve_buckling(k=0)
    with pytest.raises(ancf.InputError, match="shape"):
        model.solve_buckling(e=np.zeros(3))


def test_mode_shapes_go_to_vtk_and_a_plot(tmp_path):
    model, tip, P = pb.strip(n=4, element="P48")
    result = model.solve_buckling(k=2)
    result.to_vtk(tmp_path / "vtk")
    assert (tmp_path / "vtk" / "buckling.pvd").exists()
    assert len(list((tmp_path / "vtk").glob("*.vtu"))) == 2
    result.plot(tmp_path / "modes.png")
    assert (tmp_path / "modes.png").stat().st_size > 1000
