"""Fused numba kernel: Green strain (Eq. 12), S = D E, F_e (Eq. 21), exact tangent, energy.

One pass per element over its quadrature points, parallel over elements; identical algebra
to :meth:`ancf.elements.base.ElementVariant.response` with the default strain.
"""
import numba as nb
import numpy as np

#: Fused multiply-add only: a*b + c in one rounding, no reordering of sums (IEEE otherwise).
FMA = {"contract"}

_PAIRS = np.array([[0, 0], [1, 1], [2, 2], [1, 2], [0, 2], [0, 1]], dtype=np.int64)


@nb.njit(inline="always")
def gradient(u, T, el, q, out):
    """out[c, j] = sum_k u[el, k, c] T[el, q, k, j]: the gradient of the displacement u along
    the three directions of the shape-function derivatives T (dS/dX, or dS/dxi)."""
    for c in range(3):
        for j in range(3):
            acc = 0.0
            for k in range(16):
                acc += u[el, k, c] * T[el, q, k, j]
            out[c, j] = acc


@nb.njit(inline="always")
def green_point(u, B, R0, el, q, H, F, E, dE):
    """At quadrature point q of element el: H = du/dX, F = R + H, the Voigt Green strain E (6)
    from the displacement gradient (Eq. 12) and its variation dE (6, 48)."""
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
    """Add one quadrature point's material tangent dE^T D dE w (upper triangle of K[el], plus a few
    entries just below the diagonal that finish_tangent overwrites) and its geometric part
    dS/dX S dS/dX^T (upper triangle of Kg); S_w is the weighted stress."""
    pairs = _PAIRS
    for I in range(6):
        for m in range(48):
            acc = 0.0
            for J in range(6):
                acc += D[I, J] * dE[J, m]
            CA[I, m] = acc * w
    for a in range(0, 48, 4):  # four rows at a time: each CA[:, b] is loaded once for all four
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


@nb.njit(inline="always")
def finish_tangent(K, Kg, el):
    """K[el] += Kg (x) I_3, then mirror the upper triangle."""
    for k in range(16):
        for m in range(k, 16):
            g = Kg[k, m]
            for c in range(3):
                K[el, 3 * k + c, 3 * m + c] += g
    for a in range(48):
        for b in range(a + 1, 48):
            K[el, b, a] = K[el, a, b]



@nb.njit(parallel=True, fastmath=FMA, cache=True)
def _kernel(u, B, R0, dV, D, tangent, f, K, W):
    ne, nq = dV.shape
    pairs = _PAIRS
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


def green_response(tables, e_el, D, tangent=True):
    """F_e (e, 16, 3), tangent (e, 48, 48) or None and strain energy (e,) of the Green-strain
    St. Venant-Kirchhoff element (the default strain of every variant)."""
    ne = e_el.shape[0]
    u = np.ascontiguousarray(e_el - tables.e0_el)
    f = np.zeros((ne, 48))
    K = np.zeros((ne, 48, 48)) if tangent else np.zeros((1, 1, 1))
    W = np.zeros(ne)
    _kernel(u, tables.B, tables.R0, tables.dV, np.ascontiguousarray(D, dtype=float), tangent, f, K, W)
    return f.reshape(ne, 16, 3), (K if tangent else None), W


@nb.njit(parallel=True, fastmath=FMA, cache=True)
def _algorithmic_kernel(ua, ub, B, R0, dV, D, f):
    ne, nq = dV.shape
    pairs = _PAIRS
    for el in nb.prange(ne):
        Ha = np.empty((3, 3))
        Hb = np.empty((3, 3))
        Fm = np.empty((3, 3))
        Ebar = np.empty(6)
        S = np.empty(6)
        for q in range(nq):
            gradient(ua, B, el, q, Ha)
            gradient(ub, B, el, q, Hb)
            for c in range(3):
                for j in range(3):
                    Fm[c, j] = R0[el, q, c, j] + 0.5 * (Ha[c, j] + Hb[c, j])
            for I in range(6):
                i = pairs[I, 0]
                j = pairs[I, 1]
                a = 0.0
                for c in range(3):
                    r_i = R0[el, q, c, i]
                    r_j = R0[el, q, c, j]
                    a += r_i * Ha[c, j] + Ha[c, i] * r_j + Ha[c, i] * Ha[c, j]
                    a += r_i * Hb[c, j] + Hb[c, i] * r_j + Hb[c, i] * Hb[c, j]
                Ebar[I] = 0.25 * a if i == j else 0.5 * a
            w = dV[el, q]
            for I in range(6):
                acc = 0.0
                for J in range(6):
                    acc += D[I, J] * Ebar[J]
                S[I] = acc * w
            for k in range(16):
                for c in range(3):
                    acc = 0.0
                    for I in range(6):
                        i = pairs[I, 0]
                        j = pairs[I, 1]
                        if i == j:
                            acc += S[I] * B[el, q, k, i] * Fm[c, i]
                        else:
                            acc += S[I] * (B[el, q, k, i] * Fm[c, j] + B[el, q, k, j] * Fm[c, i])
                    f[el, 3 * k + c] += acc


def green_algorithmic(tables, ea_el, eb_el, D):
    """Discrete-gradient elastic force (midpoint dE/de, mean Green strain) per element, (e, 16, 3)."""
    ne = ea_el.shape[0]
    f = np.zeros((ne, 48))
    _algorithmic_kernel(np.ascontiguousarray(ea_el - tables.e0_el), np.ascontiguousarray(eb_el - tables.e0_el),
                        tables.B, tables.R0, tables.dV, np.ascontiguousarray(D, dtype=float), f)
    return f.reshape(ne, 16, 3)
