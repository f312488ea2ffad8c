"""Fused numba kernel of the assumed-shear variants (P48ans, P48ans-eas): the P48 Green strain
corrected by the tied covariant transverse shears, optionally the condensed enhanced
thickness strain; forces, exact tangent and energy in one pass per element. Same algebra as
the NumPy path in :mod:`ancf.elements.assumed` (tested equal)."""
import numba as nb
import numpy as np

from .green_numba import FMA, finish_tangent, gradient, green_point, point_tangent



@nb.njit(inline="always")
def covariant_shear(u, dS, J0, el, p, h, val, var):
    """Covariant transverse shears E_a-zeta (a = xi, eta) at point p of element el, without
    cancellation: val (2) and their variations var (2, 48); h is scratch (3, 3)."""
    gradient(u, dS, el, p, h)
    for a in range(2):
        s = 0.0
        for cc in range(3):
            s += J0[el, p, cc, a] * h[cc, 2] + h[cc, a] * J0[el, p, cc, 2] + h[cc, a] * h[cc, 2]
        val[a] = 0.5 * s
        for k in range(16):
            for cc in range(3):
                var[a, 3 * k + cc] = 0.5 * (dS[el, p, k, a] * (J0[el, p, cc, 2] + h[cc, 2])
                                            + dS[el, p, k, 2] * (J0[el, p, cc, a] + h[cc, a]))


@nb.njit(parallel=True, fastmath=FMA, cache=True)
def _kernel(u, B, R0, dV, D, dSq, J0q, dSt, J0t, N, c, G, eas, tangent, f, K, W):
    ne, nq = dV.shape
    nt = dSt.shape[1]
    na = G.shape[1]
    for el in nb.prange(ne):
        # covariant transverse shears at the tying points: values and variations
        vt = np.zeros((nt, 2))
        dt = np.zeros((nt, 2, 48))
        h = np.empty((3, 3))
        for t in range(nt):
            covariant_shear(u, dSt, J0t, el, t, h, vt[t], dt[t])
        Eq = np.empty((nq, 6))
        dEq = np.empty((nq, 6, 48))
        F = np.empty((3, 3))
        H = np.empty((3, 3))
        vq = np.empty(2)
        dq = np.empty((2, 48))
        for q in range(nq):
            green_point(u, B, R0, el, q, H, F, Eq[q], dEq[q])
            # the quadrature point's own covariant shears, replaced by the tied ones
            covariant_shear(u, dSq, J0q, el, q, h, vq, dq)
            for a in range(2):
                delta = -vq[a]
                for t in range(nt):
                    delta += N[a, q, t] * vt[t, a]
                for I in range(6):
                    Eq[q, I] += c[el, a, q, I] * delta
                for m in range(48):
                    dd = -dq[a, m]
                    for t in range(nt):
                        dd += N[a, q, t] * dt[t, a, m]
                    for I in range(6):
                        dEq[q, I, m] += c[el, a, q, I] * dd
        # enhanced thickness strain, condensed exactly
        alpha = np.zeros(na)
        Kaa = np.zeros((na, na))
        if eas:
            fa = np.zeros(na)
            for q in range(nq):
                DE2 = 0.0
                for J in range(6):
                    DE2 += D[2, J] * Eq[q, J]
                for a in range(na):
                    fa[a] += G[q, a] * DE2 * dV[el, q]
                    for b in range(na):
                        Kaa[a, b] += D[2, 2] * G[q, a] * G[q, b] * dV[el, q]
            alpha = -np.linalg.solve(Kaa, fa)
            for q in range(nq):
                for a in range(na):
                    Eq[q, 2] += G[q, a] * alpha[a]
        Kg = np.zeros((16, 16))
        Wt = np.zeros((2, nt))
        Kea = np.zeros((48, na))
        S = np.empty(6)
        CA = np.empty((6, 48))
        ST = np.empty((3, 3))
        BS = np.empty((16, 3))
        for q in range(nq):
            w = dV[el, q]
            en = 0.0
            for I in range(6):
                acc = 0.0
                for J in range(6):
                    acc += D[I, J] * Eq[q, J]
                S[I] = acc * w
                en += acc * Eq[q, I]
            W[el] += 0.5 * en * w
            for m in range(48):
                acc = 0.0
                for I in range(6):
                    acc += S[I] * dEq[q, I, m]
                f[el, m] += acc
            if not tangent:
                continue
            point_tangent(B, el, q, dEq[q], D, w, S, K, Kg, CA, ST, BS)
            if eas:
                for m in range(48):
                    for a in range(na):
                        Kea[m, a] += CA[2, m] * G[q, a]
            for a in range(2):
                sa = 0.0
                for I in range(6):
                    sa += S[I] * c[el, a, q, I]
                for t in range(nt):
                    Wt[a, t] += N[a, q, t] * sa
                for k in range(16):
                    for m in range(k, 16):
                        Kg[k, m] -= 0.5 * sa * (dSq[el, q, k, a] * dSq[el, q, m, 2] + dSq[el, q, k, 2] * dSq[el, q, m, a])
        if not tangent:
            continue
        for a in range(2):
            for t in range(nt):
                wt = Wt[a, t]
                if wt == 0.0:
                    continue
                for k in range(16):
                    for m in range(k, 16):
                        Kg[k, m] += 0.5 * wt * (dSt[el, t, k, a] * dSt[el, t, m, 2] + dSt[el, t, k, 2] * dSt[el, t, m, a])
        if eas:
            X = np.linalg.solve(Kaa, Kea.T.copy())  # (na, 48)
            for a in range(48):
                for b in range(a, 48):
                    acc = 0.0
                    for i in range(na):
                        acc += Kea[a, i] * X[i, b]
                    K[el, a, b] -= acc
        finish_tangent(K, Kg, el)


def assumed_response(tables, data, c, e_el, D, G, eas, tangent=True):
    """F_e (e, 16, 3), tangent (e, 48, 48) or None and energy (e,) of P48ans (eas = False) or
    P48ans-eas (eas = True; G (q, 4) the enhanced-strain functions)."""
    ne = e_el.shape[0]
    u = np.ascontiguousarray(e_el - tables.e0_el)
    f = np.zeros((ne, 48))
    K = np.zeros((ne, 48, 48)) if tangent else np.zeros((1, 1, 1))
    W = np.zeros(ne)
    tt = data.tables
    _kernel(u, tables.B, tables.R0, tables.dV, np.ascontiguousarray(D, dtype=float),
            np.ascontiguousarray(tables.dS), np.ascontiguousarray(tables.J0), np.ascontiguousarray(tt.dS),
            np.ascontiguousarray(tt.J0), np.ascontiguousarray(data.N), np.ascontiguousarray(c),
            np.ascontiguousarray(G, dtype=float), eas, tangent, f, K, W)
    return f.reshape(ne, 16, 3), (K if tangent else None), W
