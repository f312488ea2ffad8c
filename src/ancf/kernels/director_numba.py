"""Compiled stage of the director-consistent thickness kinematics (``DirectorKinematics``,
P48ans-eas): the same algebra as the NumPy part in :mod:`ancf.elements.director` (tested equal).

Per element (``element``): the current vectors a_a, d, d_,a at the in-plane points, d_n at the
nodes, a_a and d at the shear tying points, and per in-plane point p the covariant corrections
as delta(q) = D0[p] + zeta_q D1[p] with variations V0[p] + zeta_q V1[p] (6 x 48 each). Per point
(``point``): E += c delta, dE += c d delta. The geometric terms are summed per in-plane point
(``geometric_point``) and formed once per element (``geometric_element``): the K16 (x) I_3 part
into Kg, the full part of the scaled bending strain into K. The two element-level functions are
called, not inlined, into the staged kernels: inlined they triple the compile time (77 + 24 s
against 49 + 10 s for forces + tangent and stresses, numba 0.68) and run no faster (measured).
"""
from collections import namedtuple

import numba as nb
import numpy as np

from .stages import register_stage

DirectorStage = namedtuple("DirectorStage", ["Ba", "Bd", "Bdd", "Bn", "Bta", "Btd", "Nsh", "N", "dN", "c", "pidx",
                                             "z", "A", "D", "DD", "Dn", "At", "Dt", "K_ref"])

_BEND = (0, 1, 5)


@nb.njit(inline="always")
def _offsets(npt, nt):
    o_a = 0
    o_d = o_a + 6 * npt
    o_dd = o_d + 3 * npt
    o_dn = o_dd + 6 * npt
    o_at = o_dn + 12
    o_dt = o_at + 3 * nt
    o_sc = o_dt + 3 * nt  # l2, t2, rho, k0, k1, k2 per in-plane point
    o_D0 = o_sc + 6 * npt
    o_D1 = o_D0 + 6 * npt
    o_V0 = o_D1 + 6 * npt
    o_V1 = o_V0 + 288 * npt
    o_sp = o_V1 + 288 * npt
    o_sz = o_sp + 6 * npt
    o_tmp = o_sz + 6 * npt  # 6 vectors of 48, then Wt (2 nt), wn (4), ezn (4), st (nt)
    end = o_tmp + 288 + 2 * nt + 8 + nt
    return o_a, o_d, o_dd, o_dn, o_at, o_dt, o_sc, o_D0, o_D1, o_V0, o_V1, o_sp, o_sz, o_tmp, end


@nb.njit(inline="always")
def _workspace(d, nq):
    return np.zeros(_offsets(d.N.shape[0], d.Bta.shape[1])[14])


@nb.njit(inline="always")
def _h(B, el, i, u, c):
    """sum_k B[el, i, k] u[el, k, c]."""
    acc = 0.0
    for k in range(16):
        acc += B[el, i, k] * u[el, k, c]
    return acc


@nb.njit(cache=True)
def _element(d, el, u, ws):
    npt, nt = d.N.shape[0], d.Bta.shape[1]
    o_a, o_d, o_dd, o_dn, o_at, o_dt, o_sc, o_D0, o_D1, o_V0, o_V1, o_sp, o_sz, o_tmp, end = _offsets(npt, nt)
    o_wt = o_tmp + 288
    o_ezn = o_wt + 2 * nt + 4
    o_st = o_ezn + 4
    for i in range(o_sp, end):  # geometric accumulators and scratch
        ws[i] = 0.0
    Ba, Bd, Bdd, Bn, Bta, Btd = d.Ba, d.Bd, d.Bdd, d.Bn, d.Bta, d.Btd
    A, D, DD, Dn, At, Dt = d.A, d.D, d.DD, d.Dn, d.At, d.Dt
    hv = np.empty(3)
    hw = np.empty(3)
    for n in range(4):
        s = 0.0
        for c in range(3):
            h = _h(Bn, el, n, u, c)
            ws[o_dn + 3 * n + c] = Dn[el, n, c] + h
            s += 2.0 * Dn[el, n, c] * h + h * h
        ws[o_ezn + n] = 0.5 * s
    for t in range(nt):
        s = 0.0
        for c in range(3):
            hv[c] = _h(Bta, el, t, u, c)
            hw[c] = _h(Btd, el, t, u, c)
            ws[o_at + 3 * t + c] = At[el, t, c] + hv[c]
            ws[o_dt + 3 * t + c] = Dt[el, t, c] + hw[c]
            s += At[el, t, c] * hw[c] + hv[c] * Dt[el, t, c] + hv[c] * hw[c]
        ws[o_st + t] = 0.5 * s
    hd = np.empty(3)
    ha = np.empty((2, 3))
    hdd = np.empty((2, 3))
    nb48 = o_tmp  # sum_n N_n Bn (x) d_n
    for p in range(npt):
        for c in range(3):
            hd[c] = 0.0
            for k in range(16):
                hd[c] += Bd[el, p, k] * u[el, k, c]
            ws[o_d + 3 * p + c] = D[el, p, c] + hd[c]
            for al in range(2):
                x = 0.0
                y = 0.0
                for k in range(16):
                    x += Ba[el, p, al, k] * u[el, k, c]
                    y += Bdd[el, p, al, k] * u[el, k, c]
                ha[al, c] = x
                hdd[al, c] = y
                ws[o_a + 6 * p + 3 * al + c] = A[el, p, al, c] + x
                ws[o_dd + 6 * p + 3 * al + c] = DD[el, p, al, c] + y
        l2 = 0.0
        ebar = 0.0
        for n in range(4):
            dn2 = 0.0
            for c in range(3):
                dn2 += ws[o_dn + 3 * n + c] ** 2
            l2 += d.N[p, n] * dn2
            ebar += d.N[p, n] * ws[o_ezn + n]
        t2 = 0.0
        ezz = 0.0
        for c in range(3):
            t2 += ws[o_d + 3 * p + c] ** 2
            ezz += 2.0 * D[el, p, c] * hd[c] + hd[c] * hd[c]
        ezz *= 0.5
        rho = np.sqrt(l2 / t2)
        ws[o_sc + 6 * p] = l2
        ws[o_sc + 6 * p + 1] = t2
        ws[o_sc + 6 * p + 2] = rho
        D0 = o_D0 + 6 * p
        D1 = o_D1 + 6 * p
        V0 = o_V0 + 288 * p
        V1 = o_V1 + 288 * p
        for i in range(6):
            ws[D0 + i] = 0.0
            ws[D1 + i] = 0.0
        for i in range(288):
            ws[V0 + i] = 0.0
            ws[V1 + i] = 0.0
        for k in range(16):
            for c in range(3):
                acc = 0.0
                for n in range(4):
                    acc += d.N[p, n] * Bn[el, n, k] * ws[o_dn + 3 * n + c]
                ws[nb48 + 3 * k + c] = acc
        # 1. thickness strain tied at the nodes
        ws[D0 + 2] = ebar - ezz
        for k in range(16):
            for c in range(3):
                ws[V0 + 96 + 3 * k + c] = ws[nb48 + 3 * k + c] - Bd[el, p, k] * ws[o_d + 3 * p + c]
        # 3. transverse shear
        for al in range(2):
            I = 4 if al == 0 else 3
            tied = 0.0
            for t in range(nt):
                tied += d.Nsh[al, p, t] * ws[o_st + t]
            grad = 0.0
            for n in range(4):
                grad += d.dN[p, n, al] * ws[o_ezn + n]
            own = 0.0
            own_z = 0.0
            for c in range(3):
                own += A[el, p, al, c] * hd[c] + ha[al, c] * D[el, p, c] + ha[al, c] * hd[c]
                own_z += DD[el, p, al, c] * hd[c] + hdd[al, c] * D[el, p, c] + hdd[al, c] * hd[c]
            ws[D0 + I] = tied - 0.5 * own
            ws[D1 + I] = 0.5 * grad - 0.5 * own_z
            for k in range(16):
                for c in range(3):
                    acc = 0.0
                    for t in range(nt):
                        w = d.Nsh[al, p, t]
                        if w != 0.0:
                            acc += w * (Bta[el, t, k] * ws[o_dt + 3 * t + c] + Btd[el, t, k] * ws[o_at + 3 * t + c])
                    ws[V0 + 48 * I + 3 * k + c] = 0.5 * acc - 0.5 * (Ba[el, p, al, k] * ws[o_d + 3 * p + c]
                                                                     + Bd[el, p, k] * ws[o_a + 6 * p + 3 * al + c])
                    g = 0.0
                    for n in range(4):
                        g += d.dN[p, n, al] * Bn[el, n, k] * ws[o_dn + 3 * n + c]
                    ws[V1 + 48 * I + 3 * k + c] = 0.5 * g - 0.5 * (Bdd[el, p, al, k] * ws[o_d + 3 * p + c]
                                                                  + Bd[el, p, k] * ws[o_dd + 6 * p + 3 * al + c])
        # 2. bending with the nodal fibre length
        oa, odd = o_a + 6 * p, o_dd + 6 * p
        k0 = 0.0
        k1 = 0.0
        k2 = 0.0
        for c in range(3):
            k0 += ws[oa + c] * ws[odd + c]
            k1 += ws[oa + 3 + c] * ws[odd + 3 + c]
            k2 += 0.5 * (ws[oa + c] * ws[odd + 3 + c] + ws[oa + 3 + c] * ws[odd + c])
        ws[o_sc + 6 * p + 3] = k0
        ws[o_sc + 6 * p + 4] = k1
        ws[o_sc + 6 * p + 5] = k2
        r1 = rho - 1.0
        ws[D1 + 0] = r1 * k0 - d.K_ref[el, p, 0]
        ws[D1 + 1] = r1 * k1 - d.K_ref[el, p, 1]
        ws[D1 + 5] = r1 * k2 - d.K_ref[el, p, 2]
        for k in range(16):
            for c in range(3):
                m = 3 * k + c
                v = 2.0 * ws[nb48 + m] / l2 - 2.0 * Bd[el, p, k] * ws[o_d + 3 * p + c] / t2
                dr = 0.5 * rho * v
                a0, a1 = ws[oa + c], ws[oa + 3 + c]
                e0, e1 = ws[odd + c], ws[odd + 3 + c]
                b0, b1 = Ba[el, p, 0, k], Ba[el, p, 1, k]
                f0, f1 = Bdd[el, p, 0, k], Bdd[el, p, 1, k]
                ws[V1 + m] = dr * k0 + r1 * (b0 * e0 + f0 * a0)
                ws[V1 + 48 + m] = dr * k1 + r1 * (b1 * e1 + f1 * a1)
                ws[V1 + 240 + m] = dr * k2 + r1 * 0.5 * (b0 * e1 + f1 * a0 + b1 * e0 + f0 * a1)


@nb.njit(inline="always")
def _point(d, el, q, u, ws, E, dE, full):
    npt, nt = d.N.shape[0], d.Bta.shape[1]
    o = _offsets(npt, nt)
    p = d.pidx[q]
    z = d.z[q]
    c = d.c
    D0, D1, V0, V1 = o[7] + 6 * p, o[8] + 6 * p, o[9] + 288 * p, o[10] + 288 * p
    for A in range(6):
        dl = ws[D0 + A] + z * ws[D1 + A]
        for I in range(6):
            E[I] += c[el, q, A, I] * dl
    if not full:
        return
    for A in range(6):
        for m in range(48):
            dd = ws[V0 + 48 * A + m] + z * ws[V1 + 48 * A + m]
            if dd != 0.0:
                for I in range(6):
                    dE[I, m] += c[el, q, A, I] * dd


@nb.njit(inline="always")
def _geometric_point(d, el, q, S_w, ws, Kg):
    npt, nt = d.N.shape[0], d.Bta.shape[1]
    o = _offsets(npt, nt)
    p = d.pidx[q]
    z = d.z[q]
    for A in range(6):
        s = 0.0
        for I in range(6):
            s += S_w[I] * d.c[el, q, A, I]
        ws[o[11] + 6 * p + A] += s
        ws[o[12] + 6 * p + A] += z * s


@nb.njit(inline="always")
def _force_element(d, el, ws, f):
    """f += sum_p (s_p . V0[p] + s_z,p . V1[p]), the covariant stresses gathered by
    ``geometric_point`` (which serves as ``force_point``)."""
    npt, nt = d.N.shape[0], d.Bta.shape[1]
    o = _offsets(npt, nt)
    for p in range(npt):
        sp, sz, V0, V1 = o[11] + 6 * p, o[12] + 6 * p, o[9] + 288 * p, o[10] + 288 * p
        for A in range(6):
            a0, a1 = ws[sp + A], ws[sz + A]
            if a0 != 0.0:
                for m in range(48):
                    f[el, m] += a0 * ws[V0 + 48 * A + m]
            if a1 != 0.0:
                for m in range(48):
                    f[el, m] += a1 * ws[V1 + 48 * A + m]


@nb.njit(inline="always")
def _sym(Kg, w, X, Y):
    """Kg += w (X (x) Y + Y (x) X), upper triangle; X, Y 16-vectors."""
    for k in range(16):
        xk, yk = w * X[k], w * Y[k]
        for m in range(k, 16):
            Kg[k, m] += xk * Y[m] + yk * X[m]


@nb.njit(cache=True)
def _geometric_element(d, el, ws, Kg, K):
    npt, nt = d.N.shape[0], d.Bta.shape[1]
    o_a, o_d, o_dd, o_dn, o_at, o_dt, o_sc, o_D0, o_D1, o_V0, o_V1, o_sp, o_sz, o_tmp, end = _offsets(npt, nt)
    o_wt = o_tmp + 288
    o_wn = o_wt + 2 * nt
    Ba, Bd, Bdd, Bn, Bta, Btd = d.Ba[el], d.Bd[el], d.Bdd[el], d.Bn[el], d.Bta[el], d.Btd[el]
    v, w, dl2, dt2 = o_tmp, o_tmp + 48, o_tmp + 96, o_tmp + 144
    for p in range(npt):
        sp, sz = o_sp + 6 * p, o_sz + 6 * p
        l2, t2, rho = ws[o_sc + 6 * p], ws[o_sc + 6 * p + 1], ws[o_sc + 6 * p + 2]
        k0, k1, k2 = ws[o_sc + 6 * p + 3], ws[o_sc + 6 * p + 4], ws[o_sc + 6 * p + 5]
        s22 = ws[sp + 2]
        sb0, sb1, sb2 = ws[sz + 0], ws[sz + 1], ws[sz + 5]
        sigma = sb0 * k0 + sb1 * k1 + sb2 * k2
        f = sigma * rho
        r1 = rho - 1.0
        # K16 (x) I_3 part: nodal weights, Bd (x) Bd, the shear and bending pairs
        for n in range(4):
            ws[o_wn + n] += s22 * d.N[p, n] + 0.5 * (ws[sz + 4] * d.dN[p, n, 0] + ws[sz + 3] * d.dN[p, n, 1]) \
                + f / l2 * d.N[p, n]
        cd = -s22 - f / t2
        for k in range(16):
            x = cd * Bd[p, k]
            for m in range(k, 16):
                Kg[k, m] += x * Bd[p, m]
        for al in range(2):
            I = 4 if al == 0 else 3
            for t in range(nt):
                ws[o_wt + al * nt + t] += d.Nsh[al, p, t] * ws[sp + I]
            _sym(Kg, -0.5 * ws[sp + I], Ba[p, al], Bd[p])
            _sym(Kg, -0.5 * ws[sz + I], Bdd[p, al], Bd[p])
        _sym(Kg, r1 * sb0, Ba[p, 0], Bdd[p, 0])
        _sym(Kg, r1 * sb1, Ba[p, 1], Bdd[p, 1])
        _sym(Kg, 0.5 * r1 * sb2, Ba[p, 0], Bdd[p, 1])
        _sym(Kg, 0.5 * r1 * sb2, Ba[p, 1], Bdd[p, 0])
        if sb0 == 0.0 and sb1 == 0.0 and sb2 == 0.0:
            continue
        # the full part of the scaled bending strain (48 x 48, upper triangle into K)
        oa, odd, od = o_a + 6 * p, o_dd + 6 * p, o_d + 3 * p
        for k in range(16):
            for c in range(3):
                m = 3 * k + c
                acc = 0.0
                for n in range(4):
                    acc += d.N[p, n] * Bn[n, k] * ws[o_dn + 3 * n + c]
                ws[dl2 + m] = 2.0 * acc
                ws[dt2 + m] = 2.0 * Bd[p, k] * ws[od + c]
                ws[v + m] = ws[dl2 + m] / l2 - ws[dt2 + m] / t2
                a0, a1 = ws[oa + c], ws[oa + 3 + c]
                e0, e1 = ws[odd + c], ws[odd + 3 + c]
                b0, b1 = Ba[p, 0, k], Ba[p, 1, k]
                f0, f1 = Bdd[p, 0, k], Bdd[p, 1, k]
                ws[w + m] = (sb0 * (b0 * e0 + f0 * a0) + sb1 * (b1 * e1 + f1 * a1)
                             + sb2 * 0.5 * (b0 * e1 + f1 * a0 + b1 * e0 + f0 * a1))
        hr, qr = 0.5 * rho, 0.25 * sigma * rho
        cl, ct = 0.5 * sigma * rho / (l2 * l2), 0.5 * sigma * rho / (t2 * t2)
        for a in range(48):
            va, wa, la, ta = ws[v + a], ws[w + a], ws[dl2 + a], ws[dt2 + a]
            for b in range(a, 48):
                K[el, a, b] += (hr * (va * ws[w + b] + wa * ws[v + b]) + qr * va * ws[v + b]
                                - cl * la * ws[dl2 + b] + ct * ta * ws[dt2 + b])
    for n in range(4):
        wn = ws[o_wn + n]
        for k in range(16):
            x = wn * Bn[n, k]
            for m in range(k, 16):
                Kg[k, m] += x * Bn[n, m]
    for al in range(2):
        for t in range(nt):
            wt = ws[o_wt + al * nt + t]
            if wt != 0.0:
                _sym(Kg, 0.5 * wt, Bta[t], Btd[t])


register_stage(DirectorStage, lambda d, nq: _workspace(d, nq), lambda d, el, u, ws: _element(d, el, u, ws),
               lambda d, el, q, u, ws, E, dE, full: _point(d, el, q, u, ws, E, dE, full),
               lambda d, el, q, S_w, ws, f: _geometric_point(d, el, q, S_w, ws, None),
               lambda d, el, ws, f: _force_element(d, el, ws, f),
               lambda d, el, q, S_w, ws, Kg: _geometric_point(d, el, q, S_w, ws, Kg),
               lambda d, el, ws, Kg, K: _geometric_element(d, el, ws, Kg, K))
