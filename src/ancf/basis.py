"""State-independent tables at the quadrature points, built once per model.

For every element: effective shape functions (the parametric Hermite functions combined
with the mesh's nodal scaling J), their derivatives with respect to the local orthonormal
reference frame, the reference frame itself and the volume weights w det(d rbar/d xi).
"""
import numpy as np

from . import kinematics as kin
from .errors import MeshError
from .quadrature import tensor_rule
from .shape import shape_functions


def effective_shape(mesh, points):
    """Element shape functions at parametric ``points`` including the nodal scaling J.

    ``points``: (n_qp, 3), the same in every element, or (n_elem, n_qp, 3) per element.
    Shape: returns S (n_elem, n_qp, 16) and dS (n_elem, n_qp, 16, 3) (derivatives along xi,
    eta, zeta), so that r = sum_k S_k e_el[k] with e_el the element's global-slot coordinates.
    """
    points = np.asarray(points, dtype=float)
    per_element = points.ndim == 3
    S_par, dS_par = shape_functions(points[..., 0], points[..., 1], points[..., 2])  # (..q,16), (..q,16,3)
    S_par = S_par.reshape(points.shape[:-1] + (4, 4))
    dS_par = dS_par.reshape(points.shape[:-1] + (4, 4, 3))
    if not per_element:
        S_par = np.broadcast_to(S_par, (mesh.n_elements,) + S_par.shape)
        dS_par = np.broadcast_to(dS_par, (mesh.n_elements,) + dS_par.shape)
    nq = S_par.shape[1]
    # slot 0 (position) is unscaled; gradient slot b of node n: sum_a H_{n,a} J[b, a]
    J = mesh.J  # (e, n, b, a)
    S = np.empty((mesh.n_elements, nq, 4, 4))
    S[:, :, :, 0] = S_par[:, :, :, 0]
    S[:, :, :, 1:] = np.einsum("eqna,enba->eqnb", S_par[:, :, :, 1:], J)
    dS = np.empty((mesh.n_elements, nq, 4, 4, 3))
    dS[:, :, :, 0] = dS_par[:, :, :, 0]
    dS[:, :, :, 1:] = np.einsum("eqnad,enba->eqnbd", dS_par[:, :, :, 1:], J)
    return S.reshape(mesh.n_elements, nq, 16), dS.reshape(mesh.n_elements, nq, 16, 3)


def local_frame(J0):
    """Orthonormal reference frame R (columns t1, t2, t3) from d rbar/d xi: t1 along d/dxi,
    t3 along the mid-surface normal d/dxi x d/deta. Shape: J0 (..., 3, 3) -> R (..., 3, 3)."""
    g1, g2 = J0[..., :, 0], J0[..., :, 1]
    t3 = np.cross(g1, g2)
    t3 /= np.linalg.norm(t3, axis=-1, keepdims=True)
    t1 = g1 / np.linalg.norm(g1, axis=-1, keepdims=True)
    t2 = np.cross(t3, t1)
    return np.stack([t1, t2, t3], axis=-1)


class Tables:
    """Quadrature tables for one mesh and one rule ``order`` = (n_xi, n_eta, n_zeta).

    Attributes (shapes): points (q, 3), weights (q,), S (e, q, 16) shape values,
    dS (e, q, 16, 3) parametric derivatives, B (e, q, 16, 3) derivatives dS/dX along the
    local frame, R (e, q, 3, 3) local frame, dV (e, q) = w det(d rbar / d xi) [m^3].
    """

    def __init__(self, mesh, order=(4, 4, 2), points=None, weights=None):
        """``points`` (n, 3) / ``weights`` (n,) replace the Gauss rule (e.g. output points)."""
        if points is None:
            self.order = tuple(order)
            self.points, self.weights = tensor_rule(order)
        else:
            self.order = None
            self.points = np.asarray(points, dtype=float).reshape(-1, 3)
            self.weights = np.ones(len(self.points)) if weights is None else np.asarray(weights, float)
        self.S, self.dS = effective_shape(mesh, self.points)
        e0 = mesh.e0.reshape(-1, 12)[mesh.elements].reshape(mesh.n_elements, 16, 3)
        J0 = np.einsum("ekc,eqka->eqca", e0, self.dS)  # d rbar / d xi: (e, q, c, a)
        det = np.linalg.det(J0)
        if np.any(det <= 0) or not np.all(np.isfinite(det)):
            bad = np.flatnonzero((det <= 0).any(axis=1) | ~np.isfinite(det).all(axis=1))
            raise MeshError(f"initial geometry: inverted or degenerate element(s) {bad[:5].tolist()} "
                            "(det(d rbar/d xi) <= 0 at a quadrature point)")
        self.R = local_frame(J0)
        Jinv = np.linalg.inv(J0)  # (e, q, a, c)
        self.B = np.ascontiguousarray(self.dS @ (Jinv @ self.R))  # dS/dX along the local frame
        self.dV = det * self.weights[None, :]
        self.J0 = J0
        self.e0_el = e0
        self.R0 = np.ascontiguousarray(kin.deformation_gradient(self.B, e0))  # = R to round-off: F at e0

