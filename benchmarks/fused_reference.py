"""The fused St. Venant-Kirchhoff P48 kernel the element set replaced (one D for the whole mesh,
Green strain, S = D E, F_e, tangent and energy in one pass), kept here only as the baseline of
benchmarks/bench_elements.py and as an independent check of the staged kernel
(tests/test_materials_kernels.py)."""
import numba as nb
import numpy as np

from ancf.kernels.green_numba import FMA, finish_tangent, gradient

_PAIRS = np.array([[0, 0], [1, 1], [2, 2], [1, 2], [0, 2], [0, 1]], dtype=np.int64)


@nb.njit(inline="always")
def green_point(u, B, R0, el, q, H, F, E, dE):
    pairs = _PAIRS
    gradient(u, B, el, q, H)
    for c in range(3):
        for j in range(3):
            F[c, j] = R0[el, q, c, j] + H[c, j]
    for I in range(6):
        i = pairs[I, 0]
        j = pairs[I, 1]
        a = 0.0
        for c in range(3):
            a += R0[el, q, c, i] * H[c, j] + H[c, i] * R0[el, q, c, j] + H[c, i] * H[c, j]
        E[I] = 0.5 * a if i == j else a
        for k in range(16):
            for c in range(3):
                if i == j:
                    dE[I, 3 * k + c] = B[el, q, k, i] * F[c, i]
                else:
                    dE[I, 3 * k + c] = B[el, q, k, i] * F[c, j] + B[el, q, k, j] * F[c, i]


@nb.njit(inline="always")
def point_tangent(B, el, q, dE, D, w, S_w, K, Kg, CA, ST, BS):
    pairs = _PAIRS
    for I in range(6):
        for m in range(48):
            acc = 0.0
            for J in range(6):
                acc += D[I, J] * dE[J, m]
            CA[I, m] = acc * w
    for a in range(0, 48, 4):
        for b in range(a, 48):
            for r in range(4):
                acc = 0.0
                for I in range(6):
                    acc += dE[I, a + r] * CA[I, b]
                K[el, a + r, b] += acc
    for I in range(6):
        ST[pairs[I, 0], pairs[I, 1]] = S_w[I]
        ST[pairs[I, 1], pairs[I, 0]] = S_w[I]
    for k in range(16):
        for j in range(3):
            acc = 0.0
            for i in range(3):
                acc += B[el, q, k, i] * ST[i, j]
            BS[k, j] = acc
    for k in range(16):
        for m in range(k, 16):
            acc = 0.0
            for j in range(3):
                acc += BS[k, j] * B[el, q, m, j]
            Kg[k, m] += acc


@nb.njit(parallel=True, fastmath=FMA, cache=True)
def _kernel(u, B, R0, dV, D, tangent, f, K, W):
    ne, nq = dV.shape
    for el in nb.prange(ne):
        dE = np.empty((6, 48))
        CA = np.empty((6, 48))
        Kg = np.zeros((16, 16))
        H = np.empty((3, 3))
        F = np.empty((3, 3))
        E = np.empty(6)
        S = np.empty(6)
        ST = np.empty((3, 3))
        BS = np.empty((16, 3))
        for q in range(nq):
            green_point(u, B, R0, el, q, H, F, E, dE)
            w = dV[el, q]
            energy = 0.0
            for I in range(6):
                acc = 0.0
                for J in range(6):
                    acc += D[I, J] * E[J]
                S[I] = acc
                energy += acc * E[I]
            W[el] += 0.5 * energy * w
            for I in range(6):
                S[I] *= w
            for m in range(48):
                acc = 0.0
                for I in range(6):
                    acc += S[I] * dE[I, m]
                f[el, m] += acc
            if tangent:
                point_tangent(B, el, q, dE, D, w, S, K, Kg, CA, ST, BS)
        if tangent:
            finish_tangent(K, Kg, el)


def fused_response(tables, e_el, D, tangent=True):
    """F_e (e, 16, 3), tangent (e, 48, 48) or None, energy (e,) of the fused P48 kernel."""
    ne = e_el.shape[0]
    u = np.ascontiguousarray(e_el - tables.e0_el)
    f = np.zeros((ne, 48))
    K = np.zeros((ne, 48, 48)) if tangent else np.zeros((1, 1, 1))
    W = np.zeros(ne)
    _kernel(u, tables.B, tables.R0, tables.dV, np.ascontiguousarray(D, dtype=float), tangent, f, K, W)
    return f.reshape(ne, 16, 3), (K if tangent else None), W
