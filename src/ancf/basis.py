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

from . import kernels

try:
    from .kernels.tables_numba import build_tables
except ImportError:  # pragma: no cover - depends on the installation
    build_tables = None


#: elements per chunk while building tables: temporaries stay in cache instead of touching
#: fresh memory (page faults dominate whole-array temporaries of 10^4 elements)
CHUNK = 256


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
    ne, nq = mesh.n_elements, S_par.shape[-3]
    S = np.empty((ne, nq, 4, 4))
    dS = np.empty((ne, nq, 4, 4, 3))
    for lo in range(0, ne, CHUNK):
        c = slice(lo, min(lo + CHUNK, ne))
        Sp, dSp = (S_par[c], dS_par[c]) if per_element else (S_par[None], dS_par[None])
        J = mesh.J[c, None]  # (e, 1, n, b, a)
        # slot 0 (position) is unscaled; gradient slot b of node n: sum_a H_{n,a} J[b, a]
        S[c, :, :, 0] = Sp[:, :, :, 0]
        dS[c, :, :, 0] = dSp[:, :, :, 0]
        for b in range(3):
            S[c, :, :, 1 + b] = sum(Sp[:, :, :, 1 + a] * J[..., b, a] for a in range(3))
            dS[c, :, :, 1 + b] = sum(dSp[:, :, :, 1 + a] * J[..., b, a, None] for a in range(3))
    return S.reshape(ne, nq, 16), dS.reshape(ne, nq, 16, 3)


def local_frame(J0):
    """Orthonormal reference frame R (columns t1, t2, t3) from d rbar/d xi: t1 along d/dxi,
    t3 along the mid-surface normal d/dxi x d/deta. Shape: J0 (..., 3, 3) -> R (..., 3, 3)."""
    g1, g2 = J0[..., :, 0], J0[..., :, 1]
    t3 = np.cross(g1, g2)
    t3 /= np.linalg.norm(t3, axis=-1, keepdims=True)
    t1 = g1 / np.linalg.norm(g1, axis=-1, keepdims=True)
    t2 = np.cross(t3, t1)
    return np.stack([t1, t2, t3], axis=-1)


def det3(A):
    """Determinants of 3 x 3 matrices by cofactors. Shape: (..., 3, 3) -> (...)."""
    return (A[..., 0, 0] * (A[..., 1, 1] * A[..., 2, 2] - A[..., 1, 2] * A[..., 2, 1])
            - A[..., 0, 1] * (A[..., 1, 0] * A[..., 2, 2] - A[..., 1, 2] * A[..., 2, 0])
            + A[..., 0, 2] * (A[..., 1, 0] * A[..., 2, 1] - A[..., 1, 1] * A[..., 2, 0]))


def inv3(A, det):
    """Inverses of 3 x 3 matrices: adjugate / det (det from :func:`det3`). Shape: (..., 3, 3)."""
    inv = np.empty_like(A)
    for i in range(3):
        for j in range(3):  # cofactor C_ji: rows and columns other than j and i
            r0, r1 = [k for k in range(3) if k != j]
            c0, c1 = [k for k in range(3) if k != i]
            sign = -1.0 if (i + j) % 2 else 1.0
            inv[..., i, j] = sign * (A[..., r0, c0] * A[..., r1, c1] - A[..., r0, c1] * A[..., r1, c0])
    return inv / det[..., None, None]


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
        e0 = mesh.e0.reshape(-1, 12)[mesh.elements].reshape(mesh.n_elements, 16, 3)
        self.e0_el = e0
        compiled = build_tables is not None and kernels.compiled()
        if compiled:  # every table in one pass; degenerate points give inf/nan, caught below
            det = self._build_compiled(mesh)
        else:
            self.S, self.dS = effective_shape(mesh, self.points)
            self.J0 = kin.deformation_gradient(self.dS, e0)  # d rbar / d xi: (e, q, c, a)
            det = det3(self.J0)
        if np.any(det <= 0) or not np.all(np.isfinite(det)):
            bad = np.flatnonzero((det <= 0).any(axis=1) | ~np.isfinite(det).all(axis=1))
            raise MeshError(f"initial geometry: inverted or degenerate element(s) {bad[:5].tolist()} "
                            "(det(d rbar/d xi) <= 0 at a quadrature point)")
        self.dV = det * self.weights[None, :]
        if not compiled:
            self.R = local_frame(self.J0)
            G = inv3(self.J0, det) @ self.R  # d xi / dX along the local frame: (e, q, a, j)
            self.B = np.empty_like(self.dS)  # dS/dX along the local frame
            for lo in range(0, mesh.n_elements, CHUNK):
                c = slice(lo, lo + CHUNK)
                self.B[c] = sum(self.dS[c, :, :, a, None] * G[c, :, None, a, :] for a in range(3))
            self.R0 = np.ascontiguousarray(kin.deformation_gradient(self.B, e0))  # = R to round-off: F at e0

    def _build_compiled(self, mesh):
        S_par, dS_par = shape_functions(self.points[:, 0], self.points[:, 1], self.points[:, 2])
        ne, nq = mesh.n_elements, len(self.points)
        self.S, self.dS = np.empty((ne, nq, 16)), np.empty((ne, nq, 16, 3))
        self.J0, self.R, self.R0 = (np.empty((ne, nq, 3, 3)) for _ in range(3))
        self.B, det = np.empty((ne, nq, 16, 3)), np.empty((ne, nq))
        args = (np.ascontiguousarray(S_par.reshape(nq, 4, 4)), np.ascontiguousarray(dS_par.reshape(nq, 4, 4, 3)),
                np.ascontiguousarray(mesh.J, dtype=float), self.e0_el, self.S, self.dS, self.J0, det,
                self.R, self.B, self.R0)
        from .kernels.notice import announce
        announce(build_tables, args, "the quadrature-table kernel", 15.0)
        build_tables(*args)
        return det

