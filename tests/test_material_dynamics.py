"""A hyperelastic plate in dynamics: the trapezoidal rule with the discrete gradient keeps the
total energy to the Newton tolerance for a strain quadratic in e (P48) and bounded with the
condensed enhanced strain (P48ans-eas, third order per step; docs/materials.md)."""
import numpy as np
import pytest

import ancf


def rubber_plate(element, law):
    """A free 0.2 x 0.2 x 0.01 m plate released stretched (20 % along x, sheared), spinning
    about z at 20 rad/s and bending out of plane. Returns (model, e_init, v_init)."""
    mesh = ancf.rectangle(0.2, 0.2, 2, 2, 0.01)
    model = ancf.Model(mesh, law, element=element)
    A = np.array([[1.2, 0.1, 0.0], [0.0, 0.9, 0.0], [0.0, 0.0, 1.0]])
    e = model.e0.reshape(-1, 4, 3).copy()
    e[:, 0] = (e[:, 0] - [0.1, 0.1, 0.0]) @ A.T
    e[:, 1:] = e[:, 1:] @ A.T
    w = np.array([0.0, 0.0, 20.0])
    v = np.cross(w, e)  # a rigid spin of positions and gradients
    x = mesh.nodes[:, 0] - 0.1
    v[:, 0, 2] += 40.0 * x ** 2  # out-of-plane bending velocity [m/s]
    v[:, 1, 2] += 80.0 * x
    return model, e.ravel(), v.ravel()


@pytest.mark.parametrize("law", [ancf.NeoHookean(1e6, 0.4, rho=1000.0), ancf.MooneyRivlin(1.5e5, 5e4, 2e6, rho=1000.0)],
                         ids=repr)
def test_hyperelastic_plate_conserves_energy_with_the_discrete_gradient(law):
    model, e, v = rubber_plate("P48", law)
    hist = model.integrate(0.01, 2.5e-4, rho_inf=1.0, e_init=e, v_init=v, newton_tol=1e-10)
    E = hist.total_energy
    strain = hist.energy["strain"]
    assert strain.max() > 0.2 * E[0] and strain.min() < 0.8 * strain.max()  # a real nonlinear exchange
    drift = np.abs(E - E[0]).max() / E[0]
    print(f"P48 {law!r}: max |E - E0| / E0 = {drift:.2e} over {len(E) - 1} steps")
    assert drift <= 1e-8


def test_hyperelastic_enhanced_strain_plate_keeps_energy_bounded():
    """P48ans-eas with Neo-Hooke: not exact, bounded. The energy error of a step is the enhanced
    parameters' share of the discrete gradient (third order in their change per step); here the
    stiff thickness breathing, which the step does not resolve, changes them by O(1) of their
    size per step, so the error stays ~1e-6 of the energy (4.0e-6 with dt = 2.5e-4, measured)
    instead of falling with dt, and changes sign from step to step instead of drifting."""
    model, e, v = rubber_plate("P48ans-eas", ancf.NeoHookean(1e6, 0.4, rho=1000.0))
    E = model.integrate(0.01, 5e-4, rho_inf=1.0, e_init=e, v_init=v, newton_tol=1e-10).total_energy
    drift = np.abs(E - E[0]).max() / E[0]
    print(f"P48ans-eas NeoHookean: max |E - E0| / E0 = {drift:.2e} over {len(E) - 1} steps")
    assert drift < 1e-4
    assert np.any(np.diff(E) > 0) and np.any(np.diff(E) < 0)
