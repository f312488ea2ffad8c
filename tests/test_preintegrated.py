"""The pre-integrated St. Venant-Kirchhoff form equals the Gauss-point kernel."""
import numpy as np
import pytest
from conftest import distorted_2x2

import ancf
from ancf.kernels.preintegrated import PreIntegratedSVK


@pytest.mark.parametrize("element", ["P48", "P48ps"])
def test_preintegrated_forces_tangent_and_energy_equal_the_gauss_kernel(element):
    model = ancf.Model(ancf.rectangle(1.0, 0.5, 3, 2, 0.02), ancf.Material(2.1e11, 0.3, 7850.0), element=element)
    e_el = model.dofmap.gather(model.e0 + 0.05 * np.random.default_rng(3).standard_normal(model.n_dof))
    f0, K0, W0 = model.element_set.response(e_el, True)
    f1, K1, W1 = PreIntegratedSVK(model.tables, model.D).response(e_el, True, chunk=4)
    assert np.abs(f1 - f0).max() < 1e-12 * np.abs(f0).max()
    assert np.abs(K1 - K0).max() < 1e-12 * np.abs(K0).max()
    assert np.abs(W1 - W0).max() < 1e-12 * np.abs(W0).max()


def test_preintegrated_form_refuses_elements_of_different_shapes():
    model = ancf.Model(distorted_2x2(), ancf.Material(2.1e11, 0.3, 7850.0))
    with pytest.raises(ValueError, match="identical elements"):
        PreIntegratedSVK(model.tables, model.D)


def test_preintegrated_form_is_exact_for_rigid_motion_far_from_the_origin():
    """G = e_k.e_l is not translation invariant; centring each element keeps the strain energy
    of a rotated plate 100 m away at round-off."""
    model = ancf.Model(ancf.rectangle(1.0, 1.0, 2, 2, 0.01), ancf.Material(2.1e11, 0.3, 7850.0))
    Q, _ = np.linalg.qr(np.random.default_rng(5).standard_normal((3, 3)))
    e = (model.e0.reshape(-1, 4, 3) @ Q.T).ravel()
    e.reshape(-1, 4, 3)[:, 0] += [100.0, -40.0, 70.0]
    pre = PreIntegratedSVK(model.tables, model.D)
    f, K, W = pre.response(model.dofmap.gather(e), True)
    f_ref, K_ref, _ = model.element_set.response(model.dofmap.gather(e), True)
    scale = np.abs(model.elastic_forces(model.e0 + 1e-3 * np.random.default_rng(6).standard_normal(model.n_dof))).max()
    assert np.abs(f).max() < 1e-9 * scale
    assert np.abs(W).max() < 1e-12 * scale
    assert np.abs(K - K_ref).max() < 1e-10 * np.abs(K_ref).max()
