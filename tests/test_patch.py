"""Patch tests: homogeneous deformations on a distorted mesh and uniform bending are exact."""
import numpy as np
import pytest
from conftest import distorted_2x2

import ancf
from ancf.kinematics import VOIGT


def rotation(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.cross(np.eye(3), axis)
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def homogeneous(model, A, c):
    """Coordinates of r = A X + c: positions A X + c, every gradient vector mapped by A."""
    e = model.e0.reshape(-1, 4, 3).copy()
    e[:, 0] = e[:, 0] @ A.T + c
    e[:, 1:] = e[:, 1:] @ A.T
    return e.ravel()


# in-plane Green strains (E_xx, E_yy, 2 E_xy) and a rigid rotation on top of them
FIELDS = {
    "uniform stretch": ((0.02, -0.01, 0.0), np.eye(3)),
    "shear": ((0.0, 0.0, 0.03), np.eye(3)),
    "rotation 70 deg with stretch": ((0.05, -0.03, 0.02), rotation([0.3, -0.5, 0.8], np.radians(70))),
}


def traction_free_deformation(D, in_plane, R):
    """F = R U with Green strain E = (U^2 - I)/2 such that S_zz = S_xz = S_yz = 0 (free faces)."""
    exx, eyy, gxy = in_plane
    ezz = -(D[2, 0] * exx + D[2, 1] * eyy + D[2, 5] * gxy) / D[2, 2]
    E = np.array([[exx, gxy / 2, 0], [gxy / 2, eyy, 0], [0, 0, ezz]])
    w, V = np.linalg.eigh(np.eye(3) + 2 * E)
    return R @ (V * np.sqrt(w)) @ V.T, E


@pytest.mark.parametrize("name", FIELDS)
def test_linear_displacement_field_on_distorted_mesh_is_reproduced(element, name):
    mesh = distorted_2x2()
    model = ancf.Model(mesh, ancf.Material(2e9, 0.3), element=element)
    A, Eg = traction_free_deformation(model.D, *FIELDS[name])
    exact = homogeneous(model, A, np.array([0.1, -0.2, 0.05]))
    boundary = [n for n in range(mesh.n_nodes) if n != 4]
    model.fix(boundary, "all", exact.reshape(-1, 12)[boundary])
    result = model.solve_static(steps=2, rtol=1e-11)
    np.testing.assert_allclose(result.e, exact, atol=1e-9)
    # the matching constant Green strain E = (A^T A - I)/2 and stress S = D E
    E, S = model.strains_and_stresses(result.e)
    R = model.tables.R  # local frames (e, q, 3, 3)
    E_loc = np.einsum("eqia,ij,eqjb->eqab", R, Eg, R)
    expected = np.stack([E_loc[..., i, j] * (1 if i == j else 2) for i, j in VOIGT], axis=-1)
    np.testing.assert_allclose(E, expected, atol=1e-10)
    np.testing.assert_allclose(S, expected @ model.D, atol=1e-10 * np.abs(model.D).max())


def test_uniform_bending_curvature_is_reproduced_exactly_on_unequal_elements(element):
    """nu = 0 pure bending u = (-k x z, 0, k x^2/2) solves linear 3D elasticity exactly and
    lies in the element space; with the boundary nodes prescribed, the interior follows."""
    kappa = 0.05
    mesh = ancf.rectangle(None, None, None, None, 0.02, x=[0.0, 0.3, 0.45, 1.0], y=[0.0, 0.12, 0.4])
    model = ancf.Model(mesh, ancf.Material(1e9, 0.0), element=element)
    X = mesh.nodes[:, 0]
    exact = model.e0.reshape(-1, 4, 3).copy()
    exact[:, 0, 2] = kappa * X**2 / 2
    exact[:, 1, 2] = kappa * X  # r_x = (1, 0, k x)
    exact[:, 3, 0] = -kappa * X  # r_z = (-k x, 0, 1)
    exact = exact.ravel()
    interior = [5, 6]
    boundary = [n for n in range(mesh.n_nodes) if n not in interior]
    model.fix(boundary, "all", exact.reshape(-1, 12)[boundary])
    result = model.solve_static(linear=True)
    np.testing.assert_allclose(result.e, exact, atol=1e-12)
    E, _ = model.strains_and_stresses(model.e0 + (result.e - model.e0) * 1e-6)  # linear regime
    zeta = model.tables.points[:, 2]
    np.testing.assert_allclose(E[..., 0] / 1e-6, -kappa * zeta * 0.01 * np.ones((mesh.n_elements, 1)),
                               atol=1e-7)
