"""Compiled stage of the director-consistent thickness kinematics (``DirectorKinematics``,
P48ans-eas): the same algebra as the NumPy part in :mod:`ancf.elements.director` (tested equal).

Per element (``element``): the current vectors a_a, d, d_,a at the in-plane points, d_n at the
nodes, a_a and d at the shear tying points (with the 48-vectors Bn (x) d_n per node and
Bta (x) d_t + Btd (x) a_t per tying point, combined per in-plane point: 2-3x fewer operations
than forming each variation from the B rows), and per in-plane point p the covariant corrections
as delta(q) = D0[p] + zeta_q D1[p] with variations V0[p] + zeta_q V1[p] (6 x 48 each). Per point
(``point``): E += c delta, dE += c d delta. The geometric terms are summed per in-plane point
(``geometric_point``) and formed once per element (``geometric_element``): the K16 (x) I_3 part
into Kg, the full part of the scaled bending strain into K (its terms in the nodal vectors
Bn (x) d_n summed over the in-plane points as 4 x 4 and 4 x 48 coefficients and formed once,
the rest as one symmetric rank-2 update per point: half the time of five rank-1 updates). The two element-level functions are
called, not inlined, into the staged kernels: inlined they triple the compile time (77 + 24 s
against 49 + 10 s for forces + tangent and stresses, numba 0.68) and run no faster (measured);
the per-point functions are compiled once and inlined by LLVM (:func:`.green_numba.inlined`).
"""
from collections import namedtuple

import numba as nb
import numpy as np

from .green_numba import inlined
from .stages import register_stage

DirectorStage = namedtuple("DirectorStage", ["Ba", "Bd", "Bdd", "Bn", "Bta", "Btd", "Nsh", "N", "dN", "c", "pidx",
                                             "z", "A", "D", "DD", "Dn", "At", "Dt", "K_ref"])

_BEND = (0, 1, 5)


@inlined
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
    o_tmp = o_sz + 6 * npt  # 6 vectors of 48, then Wt (2 nt), wn (4), ezn (4), st (nt), G (nt, 48), Hn (4, 48)
    end = o_tmp + 288 + 2 * nt + 8 + nt + 48 * nt + 192
    return o_a, o_d, o_dd, o_dn, o_at, o_dt, o_sc, o_D0, o_D1, o_V0, o_V1, o_sp, o_sz, o_tmp, end


@inlined
def _workspace(d, nq):
    return np.zeros(_offsets(d.N.shape[0], d.Bta.shape[1])[14])


@inlined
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
    o_G = o_st + nt
    o_Hn = o_G + 48 * nt
    for i in range(o_sp, o_G):  # geometric accumulators and scratch
        ws[i] = 0.0
    Ba, Bd, Bdd, Bn, Bta, Btd = d.Ba, d.Bd, d.Bdd, d.Bn, d.Bta, d.Btd
    A, D, DD, Dn, At, Dt = d.A, d.D, d.DD, d.Dn, d.At, d.Dt
    Nsh, Np, dN = d.Nsh, d.N, d.dN
    for n in range(4):
        s = 0.0
        for c in range(3):
            h = _h(Bn, el, n, u, c)
            v = Dn[el, n, c] + h
            ws[o_dn + 3 * n + c] = v
            s += 2.0 * Dn[el, n, c] * h + h * h
        ws[o_ezn + n] = 0.5 * s
        for c in range(3):  # Hn[n] = Bn[n] (x) d_n
            v = ws[o_dn + 3 * n + c]
            for k in range(16):
                ws[o_Hn + 48 * n + 3 * k + c] = Bn[el, n, k] * v
    for t in range(nt):
        s = 0.0
        for c in range(3):
            hv = _h(Bta, el, t, u, c)
            hw = _h(Btd, el, t, u, c)
            ws[o_at + 3 * t + c] = At[el, t, c] + hv
            ws[o_dt + 3 * t + c] = Dt[el, t, c] + hw
            s += At[el, t, c] * hw + hv * Dt[el, t, c] + hv * hw
        ws[o_st + t] = 0.5 * s
        for c in range(3):  # G[t] = Bta[t] (x) d_t + Btd[t] (x) a_t: the tied shear's variation x 2
            vd, va = ws[o_dt + 3 * t + c], ws[o_at + 3 * t + c]
            for k in range(16):
                ws[o_G + 48 * t + 3 * k + c] = Bta[el, t, k] * vd + Btd[el, t, k] * va
    hd = np.empty(3)
    ha = np.empty((2, 3))
    hdd = np.empty((2, 3))
    nb48 = o_tmp  # sum_n N_n Bn (x) d_n
    for p in range(npt):
        for c in range(3):
            x0 = 0.0
            for k in range(16):
                x0 += Bd[el, p, k] * u[el, k, c]
            hd[c] = x0
            ws[o_d + 3 * p + c] = D[el, p, c] + x0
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
            l2 += Np[p, n] * dn2
            ebar += Np[p, n] * ws[o_ezn + n]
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
        # rows of V0 (0, 1, 5) and V1 (2) stay zero from the allocation; the others are written whole
        for i in range(6):
            ws[D0 + i] = 0.0
            ws[D1 + i] = 0.0
        N0, N1, N2, N3 = Np[p, 0], Np[p, 1], Np[p, 2], Np[p, 3]
        for m in range(48):
            ws[nb48 + m] = (N0 * ws[o_Hn + m] + N1 * ws[o_Hn + 48 + m] + N2 * ws[o_Hn + 96 + m]
                            + N3 * ws[o_Hn + 144 + m])
        # 1. thickness strain tied at the nodes
        ws[D0 + 2] = ebar - ezz
        d0, d1, d2 = ws[o_d + 3 * p], ws[o_d + 3 * p + 1], ws[o_d + 3 * p + 2]
        for k in range(16):
            b = Bd[el, p, k]
            ws[V0 + 96 + 3 * k] = ws[nb48 + 3 * k] - b * d0
            ws[V0 + 96 + 3 * k + 1] = ws[nb48 + 3 * k + 1] - b * d1
            ws[V0 + 96 + 3 * k + 2] = ws[nb48 + 3 * k + 2] - b * d2
        # 3. transverse shear
        for al in range(2):
            I = 4 if al == 0 else 3
            tied = 0.0
            for t in range(nt):
                tied += Nsh[al, p, t] * ws[o_st + t]
            grad = 0.0
            for n in range(4):
                grad += dN[p, n, al] * ws[o_ezn + n]
            own = 0.0
            own_z = 0.0
            for c in range(3):
                own += A[el, p, al, c] * hd[c] + ha[al, c] * D[el, p, c] + ha[al, c] * hd[c]
                own_z += DD[el, p, al, c] * hd[c] + hdd[al, c] * D[el, p, c] + hdd[al, c] * hd[c]
            ws[D0 + I] = tied - 0.5 * own
            ws[D1 + I] = 0.5 * grad - 0.5 * own_z
            r0 = V0 + 48 * I
            r1 = V1 + 48 * I
            for m in range(48):
                ws[r0 + m] = 0.0
            for t in range(nt):  # 0.5 sum_t Nsh G[t]
                wt = 0.5 * Nsh[al, p, t]
                if wt != 0.0:
                    for m in range(48):
                        ws[r0 + m] += wt * ws[o_G + 48 * t + m]
            g0, g1, g2, g3 = 0.5 * dN[p, 0, al], 0.5 * dN[p, 1, al], 0.5 * dN[p, 2, al], 0.5 * dN[p, 3, al]
            for k in range(16):
                ba, bd, bdd = 0.5 * Ba[el, p, al, k], 0.5 * Bd[el, p, k], 0.5 * Bdd[el, p, al, k]
                for c in range(3):
                    m = 3 * k + c
                    dp = ws[o_d + 3 * p + c]
                    ws[r0 + m] -= ba * dp + bd * ws[o_a + 6 * p + 3 * al + c]
                    ws[r1 + m] = (g0 * ws[o_Hn + m] + g1 * ws[o_Hn + 48 + m] + g2 * ws[o_Hn + 96 + m]
                                  + g3 * ws[o_Hn + 144 + m] - bdd * dp - bd * ws[o_dd + 6 * p + 3 * al + c])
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
        cl, ct = rho / l2, rho / t2
        for k in range(16):
            b0, b1 = Ba[el, p, 0, k], Ba[el, p, 1, k]
            f0, f1 = Bdd[el, p, 0, k], Bdd[el, p, 1, k]
            bdk = Bd[el, p, k]
            for c in range(3):
                m = 3 * k + c
                dr = cl * ws[nb48 + m] - ct * bdk * ws[o_d + 3 * p + c]
                a0, a1 = ws[oa + c], ws[oa + 3 + c]
                e0, e1 = ws[odd + c], ws[odd + 3 + c]
                ws[V1 + m] = dr * k0 + r1 * (b0 * e0 + f0 * a0)
                ws[V1 + 48 + m] = dr * k1 + r1 * (b1 * e1 + f1 * a1)
                ws[V1 + 240 + m] = dr * k2 + r1 * 0.5 * (b0 * e1 + f1 * a0 + b1 * e0 + f0 * a1)


@inlined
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
    row = np.empty(48)  # d delta_A; its own array: in ws, each store into dE would reload it (4x slower)
    for A in range(6):
        for m in range(48):
            row[m] = ws[V0 + 48 * A + m] + z * ws[V1 + 48 * A + m]
        for I in range(6):
            cAI = c[el, q, A, I]
            if cAI != 0.0:  # c is sparse on flat elements along the axes
                for m in range(48):
                    dE[I, m] += cAI * row[m]


@inlined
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


@inlined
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


@inlined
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
    o_Hn = o_wt + 2 * nt + 8 + nt + 48 * nt  # Bn (x) d_n from element
    Ba, Bd, Bdd, Bn, Bta, Btd = d.Ba[el], d.Bd[el], d.Bdd[el], d.Bn[el], d.Bta[el], d.Btd[el]
    Tv = np.empty(48)
    Zv = np.empty(48)
    Xv = np.empty(48)
    Y = np.zeros((4, 48))
    M4 = np.zeros((4, 4))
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
        # the full part of the scaled bending strain: in L = dl2 (in the span of the nodal
        # vectors Hn), T = dt2 = 2 Bd (x) d and w (the bending variation):
        # cLL L L^T + cTT T T^T + cLT (L T^T + T L^T) + cLw (L w^T + w L^T) + cTw (T w^T + w T^T)
        oa, odd, od = o_a + 6 * p, o_dd + 6 * p, o_d + 3 * p
        hr, qr = 0.5 * rho, 0.25 * sigma * rho
        cl, ct = 0.5 * sigma * rho / (l2 * l2), 0.5 * sigma * rho / (t2 * t2)
        al_, be_ = 1.0 / l2, 1.0 / t2
        cLL, cTT, cLT = qr * al_ * al_ - cl, qr * be_ * be_ + ct, -qr * al_ * be_
        cLw, cTw = hr * al_, -hr * be_
        for k in range(16):
            b0, b1 = Ba[p, 0, k], Ba[p, 1, k]
            f0, f1 = Bdd[p, 0, k], Bdd[p, 1, k]
            bd2 = 2.0 * Bd[p, k]
            for c in range(3):
                m = 3 * k + c
                a0, a1 = ws[oa + c], ws[oa + 3 + c]
                e0, e1 = ws[odd + c], ws[odd + 3 + c]
                wm = (sb0 * (b0 * e0 + f0 * a0) + sb1 * (b1 * e1 + f1 * a1)
                      + sb2 * 0.5 * (b0 * e1 + f1 * a0 + b1 * e0 + f0 * a1))
                tm = bd2 * ws[od + c]
                Tv[m] = tm
                Zv[m] = 0.5 * cTT * tm + cTw * wm
                Xv[m] = cLT * tm + cLw * wm
        for n in range(4):
            Nn = 2.0 * d.N[p, n]
            for n2 in range(4):
                M4[n, n2] += cLL * Nn * 2.0 * d.N[p, n2]
            for m in range(48):
                Y[n, m] += Nn * Xv[m]
        for a in range(48):  # T Z^T + Z T^T
            ta, za = Tv[a], Zv[a]
            for b in range(a, 48):
                K[el, a, b] += ta * Zv[b] + za * Tv[b]
    # the L terms: sum_n (R_n Hn_n^T + Hn_n R_n^T), R_n = Y_n + 1/2 sum_n2 M4[n, n2] Hn_n2
    for n in range(4):
        for m in range(48):
            acc = Y[n, m]
            for n2 in range(4):
                acc += 0.5 * M4[n, n2] * ws[o_Hn + 48 * n2 + m]
            Y[n, m] = acc
    for a in range(48):
        h0, h1, h2, h3 = ws[o_Hn + a], ws[o_Hn + 48 + a], ws[o_Hn + 96 + a], ws[o_Hn + 144 + a]
        r0, r1_, r2, r3 = Y[0, a], Y[1, a], Y[2, a], Y[3, a]
        for b in range(a, 48):
            K[el, a, b] += (r0 * ws[o_Hn + b] + r1_ * ws[o_Hn + 48 + b] + r2 * ws[o_Hn + 96 + b]
                            + r3 * ws[o_Hn + 144 + b] + h0 * Y[0, b] + h1 * Y[1, b] + h2 * Y[2, b] + h3 * Y[3, b])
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
