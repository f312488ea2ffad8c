"""Compiled stage of the assumed covariant transverse shear (``AssumedShear``, P48ans and
P48ans-eas): the covariant shears of the strain formed so far are replaced by the ones tied at
the edge points. Same algebra as the NumPy part in :mod:`ancf.elements.assumed` (tested equal)."""
from collections import namedtuple

import numba as nb
import numpy as np

from .green_numba import inlined
from .stages import register_stage

#: dS and d rbar/d xi at the quadrature points (e, q, 16, 3), (e, q, 3, 3) and at the tying
#: points (e, t, ...); interpolation N (2, q, t); Voigt coefficients c (e, 2, q, 6)
AssumedShearStage = namedtuple("AssumedShearStage", ["dSq", "J0q", "dSt", "J0t", "N", "c"])


# one flat workspace (offsets for nt tying points): tying values vt[t, a] at 2 t + a,
# variations dt[t, a, m] at 2 nt + 48 (2 t + a) + m, scratch h (3 x 3), the point's own shears
# vq (2) and variations dq (2, 48), the stresses conjugate to the tied shears Wt[a, t]
@inlined
def _offsets(nt):
    o_dt = 2 * nt
    o_h = o_dt + 96 * nt
    o_vq = o_h + 9
    o_dq = o_vq + 2
    o_wt = o_dq + 96
    return o_dt, o_h, o_vq, o_dq, o_wt, o_wt + 2 * nt


@inlined
def covariant_shear(u, dS, J0, el, p, ws, o_h, o_val, o_var, full):
    """Covariant transverse shears E_a-zeta (a = xi, eta) at point p of element el, without
    cancellation: values at ws[o_val + a], (``full``) variations at ws[o_var + 48 a + m]; h =
    du/dxi at o_h."""
    for c in range(3):
        for j in range(3):
            acc = 0.0
            for k in range(16):
                acc += u[el, k, c] * dS[el, p, k, j]
            ws[o_h + 3 * c + j] = acc
    for a in range(2):
        s = 0.0
        for cc in range(3):
            ha, hz = ws[o_h + 3 * cc + a], ws[o_h + 3 * cc + 2]
            s += J0[el, p, cc, a] * hz + ha * J0[el, p, cc, 2] + ha * hz
        ws[o_val + a] = 0.5 * s
        if not full:
            continue
        for k in range(16):
            for cc in range(3):
                ws[o_var + 48 * a + 3 * k + cc] = 0.5 * (dS[el, p, k, a] * (J0[el, p, cc, 2] + ws[o_h + 3 * cc + 2])
                                                        + dS[el, p, k, 2] * (J0[el, p, cc, a] + ws[o_h + 3 * cc + a]))


@inlined
def _workspace(d, nq):
    return np.zeros(_offsets(d.dSt.shape[1])[5])


@inlined
def _element(d, el, u, ws):
    nt = d.dSt.shape[1]
    o_dt, o_h, _, _, o_wt, end = _offsets(nt)
    for t in range(nt):
        covariant_shear(u, d.dSt, d.J0t, el, t, ws, o_h, 2 * t, o_dt + 96 * t, True)
    for i in range(o_wt, end):
        ws[i] = 0.0


@inlined
def _point(d, el, q, u, ws, E, dE, full):
    N, c = d.N, d.c
    nt = d.dSt.shape[1]
    o_dt, o_h, o_vq, o_dq, _, _ = _offsets(nt)
    covariant_shear(u, d.dSq, d.J0q, el, q, ws, o_h, o_vq, o_dq, full)
    for a in range(2):
        delta = -ws[o_vq + a]
        for t in range(nt):
            delta += N[a, q, t] * ws[2 * t + a]
        for I in range(6):
            E[I] += c[el, a, q, I] * delta
        if not full:
            continue
        for m in range(48):
            dd = -ws[o_dq + 48 * a + m]
            for t in range(nt):
                dd += N[a, q, t] * ws[o_dt + 48 * (2 * t + a) + m]
            for I in range(6):
                dE[I, m] += c[el, a, q, I] * dd


@inlined
def _force_point(d, el, q, S_w, ws, f):
    """The stresses conjugate to the tied shears gathered (Wt), and minus the point's own
    covariant shears' share, -s_a d(own E_a-zeta)/de, into f (h = du/dxi of q still at o_h)."""
    N, c, dSq, J0q = d.N, d.c, d.dSq, d.J0q
    nt = d.dSt.shape[1]
    o_h, o_wt = _offsets(nt)[1], _offsets(nt)[4]
    for a in range(2):
        sa = 0.0
        for I in range(6):
            sa += S_w[I] * c[el, a, q, I]
        for t in range(nt):
            ws[o_wt + a * nt + t] += N[a, q, t] * sa
        hs = 0.5 * sa
        for k in range(16):
            ba, bz = dSq[el, q, k, a], dSq[el, q, k, 2]
            for cc in range(3):
                f[el, 3 * k + cc] -= hs * (ba * (J0q[el, q, cc, 2] + ws[o_h + 3 * cc + 2])
                                           + bz * (J0q[el, q, cc, a] + ws[o_h + 3 * cc + a]))


@inlined
def _force_element(d, el, ws, f):
    """f += sum over the tying points of Wt[a, t] d(E_a-zeta at t)/de."""
    nt = d.dSt.shape[1]
    o_dt, o_wt = _offsets(nt)[0], _offsets(nt)[4]
    for a in range(2):
        for t in range(nt):
            wt = ws[o_wt + a * nt + t]
            if wt == 0.0:
                continue
            for m in range(48):
                f[el, m] += wt * ws[o_dt + 48 * (2 * t + a) + m]


@inlined
def _geometric_point(d, el, q, S_w, ws, Kg):
    N, c, dSq = d.N, d.c, d.dSq
    nt = d.dSt.shape[1]
    o_wt = _offsets(nt)[4]
    for a in range(2):
        sa = 0.0
        for I in range(6):
            sa += S_w[I] * c[el, a, q, I]
        for t in range(nt):
            ws[o_wt + a * nt + t] += N[a, q, t] * sa
        for k in range(16):
            for m in range(k, 16):
                Kg[k, m] -= 0.5 * sa * (dSq[el, q, k, a] * dSq[el, q, m, 2] + dSq[el, q, k, 2] * dSq[el, q, m, a])


@inlined
def _geometric_element(d, el, ws, Kg, K):
    dSt = d.dSt
    nt = dSt.shape[1]
    o_wt = _offsets(nt)[4]
    for a in range(2):
        for t in range(nt):
            wt = ws[o_wt + a * nt + t]
            if wt == 0.0:
                continue
            for k in range(16):
                for m in range(k, 16):
                    Kg[k, m] += 0.5 * wt * (dSt[el, t, k, a] * dSt[el, t, m, 2] + dSt[el, t, k, 2] * dSt[el, t, m, a])


register_stage(AssumedShearStage, lambda d, nq: _workspace(d, nq), lambda d, el, u, ws: _element(d, el, u, ws),
               lambda d, el, q, u, ws, E, dE, full: _point(d, el, q, u, ws, E, dE, full),
               lambda d, el, q, S_w, ws, f: _force_point(d, el, q, S_w, ws, f),
               lambda d, el, ws, f: _force_element(d, el, ws, f),
               lambda d, el, q, S_w, ws, Kg: _geometric_point(d, el, q, S_w, ws, Kg),
               lambda d, el, ws, Kg, K: _geometric_element(d, el, ws, Kg, K))
