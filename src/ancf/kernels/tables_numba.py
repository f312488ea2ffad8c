"""Compiled construction of the quadrature tables (:class:`ancf.basis.Tables`), one pass per
element and point, with the same algebra as the NumPy code there (tested equal): effective
shape functions with the nodal scaling J, d rbar/d xi, its determinant, the local frame, dS/dX
along the frame and F at e0. Every output is written once, without whole-array temporaries."""
import numba as nb
import numpy as np

from .green_numba import gradient


@nb.njit(parallel=True, cache=True, error_model="numpy")  # degenerate: inf/nan, reported as MeshError
def build_tables(S_par, dS_par, J, e0, S, dS, J0, det, R, B, R0):
    """Shapes: S_par (q, 4, 4), dS_par (q, 4, 4, 3) parametric functions at the points; J
    (e, 4, 3, 3) nodal scaling; e0 (e, 16, 3); outputs S (e, q, 16), dS (e, q, 16, 3), J0, R,
    R0 (e, q, 3, 3), det (e, q), B (e, q, 16, 3)."""
    ne, nq = S.shape[0], S.shape[1]
    for el in nb.prange(ne):
        Ji = np.empty((3, 3))
        G = np.empty((3, 3))
        for q in range(nq):
            for n in range(4):
                S[el, q, 4 * n] = S_par[q, n, 0]
                for d in range(3):
                    dS[el, q, 4 * n, d] = dS_par[q, n, 0, d]
                for b in range(3):
                    acc = 0.0
                    for a in range(3):
                        acc += S_par[q, n, 1 + a] * J[el, n, b, a]
                    S[el, q, 4 * n + 1 + b] = acc
                    for d in range(3):
                        acc = 0.0
                        for a in range(3):
                            acc += dS_par[q, n, 1 + a, d] * J[el, n, b, a]
                        dS[el, q, 4 * n + 1 + b, d] = acc
            A = J0[el, q]
            gradient(e0, dS, el, q, A)  # d rbar / d xi = sum_k e0_k (x) dS_k
            dt = (A[0, 0] * (A[1, 1] * A[2, 2] - A[1, 2] * A[2, 1])
                  - A[0, 1] * (A[1, 0] * A[2, 2] - A[1, 2] * A[2, 0])
                  + A[0, 2] * (A[1, 0] * A[2, 1] - A[1, 1] * A[2, 0]))
            det[el, q] = dt
            # local frame: t1 along d/dxi, t3 along d/dxi x d/deta, t2 = t3 x t1
            n1 = np.sqrt(A[0, 0] ** 2 + A[1, 0] ** 2 + A[2, 0] ** 2)
            t3x = A[1, 0] * A[2, 1] - A[2, 0] * A[1, 1]
            t3y = A[2, 0] * A[0, 1] - A[0, 0] * A[2, 1]
            t3z = A[0, 0] * A[1, 1] - A[1, 0] * A[0, 1]
            n3 = np.sqrt(t3x ** 2 + t3y ** 2 + t3z ** 2)
            t3x, t3y, t3z = t3x / n3, t3y / n3, t3z / n3
            t1x, t1y, t1z = A[0, 0] / n1, A[1, 0] / n1, A[2, 0] / n1
            Rq = R[el, q]
            Rq[0, 0], Rq[1, 0], Rq[2, 0] = t1x, t1y, t1z
            Rq[0, 1], Rq[1, 1], Rq[2, 1] = t3y * t1z - t3z * t1y, t3z * t1x - t3x * t1z, t3x * t1y - t3y * t1x
            Rq[0, 2], Rq[1, 2], Rq[2, 2] = t3x, t3y, t3z
            # inverse by the adjugate, G = J0^-1 R, B = dS G, R0 = sum_k e0_k (x) B_k
            Ji[0, 0] = (A[1, 1] * A[2, 2] - A[1, 2] * A[2, 1]) / dt
            Ji[0, 1] = (A[0, 2] * A[2, 1] - A[0, 1] * A[2, 2]) / dt
            Ji[0, 2] = (A[0, 1] * A[1, 2] - A[0, 2] * A[1, 1]) / dt
            Ji[1, 0] = (A[1, 2] * A[2, 0] - A[1, 0] * A[2, 2]) / dt
            Ji[1, 1] = (A[0, 0] * A[2, 2] - A[0, 2] * A[2, 0]) / dt
            Ji[1, 2] = (A[0, 2] * A[1, 0] - A[0, 0] * A[1, 2]) / dt
            Ji[2, 0] = (A[1, 0] * A[2, 1] - A[1, 1] * A[2, 0]) / dt
            Ji[2, 1] = (A[0, 1] * A[2, 0] - A[0, 0] * A[2, 1]) / dt
            Ji[2, 2] = (A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]) / dt
            for a in range(3):
                for j in range(3):
                    G[a, j] = Ji[a, 0] * Rq[0, j] + Ji[a, 1] * Rq[1, j] + Ji[a, 2] * Rq[2, j]
            for k in range(16):
                for j in range(3):
                    B[el, q, k, j] = dS[el, q, k, 0] * G[0, j] + dS[el, q, k, 1] * G[1, j] + dS[el, q, k, 2] * G[2, j]
            gradient(e0, B, el, q, R0[el, q])
