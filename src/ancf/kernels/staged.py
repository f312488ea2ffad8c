"""Staged element kernels: the integration stage of :class:`ancf.elements.bound.ElementSet` in
numba, one pass per element.

The stages of a treatment are the flat arguments s0..s3 (:data:`ancf.kernels.stages.MAX_STAGES`,
unused ones :class:`~ancf.kernels.stages.Skip`): numba's parallel loop, whose body it compiles
with non-aliasing arrays (2x faster than the same code in a serial function, measured), cannot
take nested stage tuples. Per element: the strain stages (:mod:`ancf.kernels.stages`, specialised by numba for each
treatment's stage type) give E and dE at every point; the law of the point (kernel code, D in
the local frame, parameters; :mod:`ancf.kernels.laws_numba`) gives S and dS/dE; enhanced modes
Gamma (q, 6, n_a) are condensed by a local Newton iteration; the sums give F_e (Eq. 21), the
exact tangent (material + geometric parts, static condensation) and the energy. Forces alone
(and stresses, and the discrete gradient) form no dE: the stages' force functions add S . dE.
Same algebra as the NumPy stage in ``bound.py`` (tested equal). How the kernels are split for
compile time (one compiled element function per kernel kind): docs/formulation.md.
"""
import threading
import time
import warnings

import numba as nb
import numpy as np
from numba.core.errors import NumbaIRAssumptionWarning

from ..elements.bound import MAXIT, SINGULAR, TOL
from .green_numba import FMA, finish_tangent, solve_small
from .laws_numba import SCRATCH, discrete_gradient, law_point
from .notice import announce
from .stages import (Green, Skip, stage_element, stage_force_element, stage_force_point, stage_geometric_element,
                     stage_geometric_point, stage_point, stage_workspace)


# numba's pedantic SSA check flags the inlined stage functions while compiling; harmless
warnings.filterwarnings("ignore", category=NumbaIRAssumptionWarning)


# the stages of a treatment in order: s0..s3 with their workspaces w0..w3 (separate arrays)
@nb.njit(inline="always")
def _element(s0, s1, s2, s3, el, u, w0, w1, w2, w3):
    stage_element(s0, el, u, w0)
    stage_element(s1, el, u, w1)
    stage_element(s2, el, u, w2)
    stage_element(s3, el, u, w3)


@nb.njit(inline="always")
def _point(s0, s1, s2, s3, el, q, u, w0, w1, w2, w3, E, dE, full):
    stage_point(s0, el, q, u, w0, E, dE, full)
    stage_point(s1, el, q, u, w1, E, dE, full)
    stage_point(s2, el, q, u, w2, E, dE, full)
    stage_point(s3, el, q, u, w3, E, dE, full)


@nb.njit(inline="always")
def _force_point(s0, s1, s2, s3, el, q, S_w, w0, w1, w2, w3, f):
    stage_force_point(s0, el, q, S_w, w0, f)
    stage_force_point(s1, el, q, S_w, w1, f)
    stage_force_point(s2, el, q, S_w, w2, f)
    stage_force_point(s3, el, q, S_w, w3, f)


@nb.njit(inline="always")
def _force_element(s0, s1, s2, s3, el, w0, w1, w2, w3, f):
    stage_force_element(s0, el, w0, f)
    stage_force_element(s1, el, w1, f)
    stage_force_element(s2, el, w2, f)
    stage_force_element(s3, el, w3, f)


@nb.njit(inline="always")
def _geometric_point(s0, s1, s2, s3, el, q, S_w, w0, w1, w2, w3, Kg):
    stage_geometric_point(s0, el, q, S_w, w0, Kg)
    stage_geometric_point(s1, el, q, S_w, w1, Kg)
    stage_geometric_point(s2, el, q, S_w, w2, Kg)
    stage_geometric_point(s3, el, q, S_w, w3, Kg)


@nb.njit(inline="always")
def _geometric_element(s0, s1, s2, s3, el, w0, w1, w2, w3, Kg, K):
    stage_geometric_element(s0, el, w0, Kg, K)
    stage_geometric_element(s1, el, w1, Kg, K)
    stage_geometric_element(s2, el, w2, Kg, K)
    stage_geometric_element(s3, el, w3, Kg, K)


@nb.njit(inline="always")
def material_tangent(el, dE, C, w, K, CA):
    """K[el] += dE^T C dE w (upper triangle, plus the entries just below the diagonal of each
    odd row that finish_tangent overwrites); leaves CA = C dE w (6, 48). Two rows at a time with
    their dE columns in scalars: stores into K may alias dE as far as the compiler knows, and
    reloading them ran the enhanced kernel's tangent 2x slower (measured)."""
    for I in range(6):
        for m in range(48):
            acc = 0.0
            for J in range(6):
                acc += C[I, J] * dE[J, m]
            CA[I, m] = acc * w
    for a in range(0, 48, 2):
        x0, x1, x2, x3, x4, x5 = dE[0, a], dE[1, a], dE[2, a], dE[3, a], dE[4, a], dE[5, a]
        y0, y1, y2 = dE[0, a + 1], dE[1, a + 1], dE[2, a + 1]
        y3, y4, y5 = dE[3, a + 1], dE[4, a + 1], dE[5, a + 1]
        for b in range(a, 48):
            c0, c1, c2, c3, c4, c5 = CA[0, b], CA[1, b], CA[2, b], CA[3, b], CA[4, b], CA[5, b]
            K[el, a, b] += x0 * c0 + x1 * c1 + x2 * c2 + x3 * c3 + x4 * c4 + x5 * c5
            K[el, a + 1, b] += y0 * c0 + y1 * c1 + y2 * c2 + y3 * c3 + y4 * c4 + y5 * c5


@nb.njit(fastmath=FMA)
def condense(Eall, Gam, w, idx, code, Dt, P, alpha):
    """alpha with sum_q w_q Gamma_q^T S(E_q + Gamma_q alpha) = 0 by Newton from alpha = 0 (one
    step when every point's law is linear; else until |d alpha| <= TOL (|alpha| + max |E|)),
    halving a step that leads to non-finite stresses; Eall (q, 6) becomes the enhanced strain.
    Returns the number of steps, -1, or SINGULAR (K_aa exactly singular)."""
    nq, na = Gam.shape[0], Gam.shape[2]
    E0 = Eall.copy()
    emax = 0.0  # the strain scale of the element: alpha is a strain
    for q in range(nq):
        for I in range(6):
            emax = max(emax, abs(E0[q, I]))
    linear = True
    for q in range(nq):
        if code[idx[q]] != 0:
            linear = False
    S = np.empty(6)
    C = np.empty((6, 6))
    L = np.empty(SCRATCH)
    Ee = np.empty(6)
    step = np.zeros(na)
    alpha[:] = 0.0
    steps = -1
    for it in range(MAXIT + 1):
        r = np.zeros(na)
        Kaa = np.zeros((na, na))
        for q in range(nq):
            for I in range(6):
                acc = E0[q, I]
                for a in range(na):
                    acc += Gam[q, I, a] * alpha[a]
                Ee[I] = acc
            law_point(code[idx[q]], Dt, P, idx[q], Ee, S, C, L)
            for a in range(na):
                ra = 0.0
                for I in range(6):
                    ra += Gam[q, I, a] * S[I]
                r[a] += w[q] * ra
                for b in range(na):
                    acc = 0.0
                    for I in range(6):
                        g = Gam[q, I, a]
                        if g != 0.0:
                            for J in range(6):
                                acc += g * C[I, J] * Gam[q, J, b]
                    Kaa[a, b] += w[q] * acc
        if not (np.all(np.isfinite(r)) and np.all(np.isfinite(Kaa))):
            if it == 0:
                return -1
            for a in range(na):  # retreat half of the last step
                step[a] *= 0.5
                alpha[a] -= step[a]
            continue
        if it == MAXIT:
            break
        x, regular = solve_small(Kaa, r.reshape((na, 1)))
        if not regular:
            return SINGULAR
        d = -x[:, 0]
        dmax = 0.0
        amax = 0.0
        for a in range(na):
            alpha[a] += d[a]
            step[a] = d[a]
            dmax = max(dmax, abs(d[a]))
            amax = max(amax, abs(alpha[a]))
        if linear or dmax <= TOL * (amax + emax):
            steps = it + 1
            break
    if steps < 0:
        return -1
    for q in range(nq):
        for I in range(6):
            acc = E0[q, I]
            for a in range(na):
                acc += Gam[q, I, a] * alpha[a]
            Eall[q, I] = acc
    return steps


@nb.njit(inline="always")
def _integrate_point(el, q, E, dE, dV, index, code, Dt, P, tangent, f, K, W, S, C, CA, L):
    """Point q's share of F_e, W and the material tangent; leaves the weighted stress in S, the
    tangent dS/dE in C and C dE w in CA."""
    w = dV[el, q]
    k = index[el, q]
    psi = law_point(code[k], Dt, P, k, E, S, C, L, tangent)
    W[el] += psi * w
    for I in range(6):
        S[I] *= w
    for m in range(48):
        acc = 0.0
        for I in range(6):
            acc += S[I] * dE[I, m]
        f[el, m] += acc
    if tangent:
        material_tangent(el, dE, C, w, K, CA)


@nb.njit(parallel=True, fastmath=FMA, cache=True)
def _response(s0, s1, s2, s3, u, dV, index, code, Dt, P, tangent, f, K, W):
    """Forces and tangent without enhanced modes (a separate kernel: the enhanced path in the same
    loop halves the speed of this one, measured). Forces alone come from :func:`_stresses`; the
    flag ``tangent`` stays (always True): without it numba's code for this loop runs 2x slower
    (measured)."""
    ne, nq = dV.shape
    for ie in nb.prange(ne):
        el = ie  # stages inline with a parameter named el: keep the loop index apart
        w0 = stage_workspace(s0, nq)  # separate statements: a tuple of arrays halves the speed
        w1 = stage_workspace(s1, nq)
        w2 = stage_workspace(s2, nq)
        w3 = stage_workspace(s3, nq)
        _element(s0, s1, s2, s3, el, u, w0, w1, w2, w3)
        E = np.empty(6)
        dE = np.empty((6, 48))
        S = np.empty(6)
        C = np.empty((6, 6))  # fixed shapes: shapes chosen at run time halve the speed (measured)
        CA = np.empty((6, 48))
        L = np.empty(SCRATCH)
        Kg = np.zeros((16, 16))
        for q in range(nq):
            _point(s0, s1, s2, s3, el, q, u, w0, w1, w2, w3, E, dE, tangent)
            _integrate_point(el, q, E, dE, dV, index, code, Dt, P, tangent, f, K, W, S, C, CA, L)
            if tangent:
                _geometric_point(s0, s1, s2, s3, el, q, S, w0, w1, w2, w3, Kg)
        if tangent:
            _geometric_element(s0, s1, s2, s3, el, w0, w1, w2, w3, Kg, K)
            finish_tangent(K, Kg, el)


def _element_call(element):
    """An element function compiled once, as a call, for a kernel's parallel loop and its serial
    twin alike. Inlined into the parallel loop (numba's non-aliasing body) it was typed twice per
    kernel (the loop index is int64 outside the loop body, uint64 inside) and compiled again for
    the twin. The loops pass the index as int64, so both share one compile: with the stages
    compiled once (:func:`.green_numba.inlined`), P48ans-eas's six kernels compile in 96 s instead
    of 209 s (one run of benchmarks/bench_compile.py), at the same speed on one thread and
    1.02-1.10x on two (measured). :func:`_run` picks the twin."""
    return nb.njit(fastmath=FMA, cache=True)(element)


def _element_inline(element):
    """The same element function inlined by numba into a parallel loop, for the chains of Green
    stages alone (P48, P48ps), whose kernels compile quickly: there the non-aliasing loop body runs the
    forces on two threads 1.3x faster than the call (measured); :func:`_parallel` picks it."""
    return nb.njit(inline="always")(element)


@nb.njit(parallel=True, fastmath=FMA, cache=True)
def _response_enhanced(s0, s1, s2, s3, u, dV, index, code, Dt, P, Gam, tangent, f, K, W, status):
    """With enhanced modes Gamma (q, 6, n_a): all strains first, the parameters condensed, then
    the sums with the enhanced strain and the static condensation of the tangent."""
    for ie in nb.prange(dV.shape[0]):
        _enhanced_call(s0, s1, s2, s3, np.int64(ie), u, dV, index, code, Dt, P, Gam, tangent, f, K, W, status)


@nb.njit(fastmath=FMA, cache=True)
def _response_enhanced_serial(s0, s1, s2, s3, u, dV, index, code, Dt, P, Gam, tangent, f, K, W, status):
    """The same on one thread (:func:`_element_call`)."""
    for el in range(dV.shape[0]):
        _enhanced_call(s0, s1, s2, s3, el, u, dV, index, code, Dt, P, Gam, tangent, f, K, W, status)


def _enhanced_element(s0, s1, s2, s3, el, u, dV, index, code, Dt, P, Gam, tangent, f, K, W, status):
    """Element el of :func:`_response_enhanced`; ``tangent`` is always True (a flag, not the
    constant: numba's code for the stages inlined with a constant runs up to 2x slower,
    measured)."""
    nq = dV.shape[1]
    na = Gam.shape[2]
    w0 = stage_workspace(s0, nq)
    w1 = stage_workspace(s1, nq)
    w2 = stage_workspace(s2, nq)
    w3 = stage_workspace(s3, nq)
    _element(s0, s1, s2, s3, el, u, w0, w1, w2, w3)
    E = np.empty(6)
    dE = np.empty((6, 48))
    S = np.empty(6)
    C = np.empty((6, 6))
    CA = np.empty((6, 48))
    L = np.empty(SCRATCH)
    Kg = np.zeros((16, 16))
    Eall = np.empty((nq, 6))
    dEall = np.empty((nq, 6, 48))
    Kea = np.zeros((48, na))
    Kaa = np.zeros((na, na))
    for q in range(nq):
        _point(s0, s1, s2, s3, el, q, u, w0, w1, w2, w3, E, dE, tangent)
        for I in range(6):
            Eall[q, I] = E[I]
            for m in range(48):
                dEall[q, I, m] = dE[I, m]
    status[el] = condense(Eall, Gam, dV[el], index[el], code, Dt, P, np.zeros(na))
    if status[el] < 0:
        return  # marked NaN by the caller
    for q in range(nq):
        for I in range(6):
            E[I] = Eall[q, I]
            for m in range(48):
                dE[I, m] = dEall[q, I, m]
        _integrate_point(el, q, E, dE, dV, index, code, Dt, P, tangent, f, K, W, S, C, CA, L)
        _geometric_point(s0, s1, s2, s3, el, q, S, w0, w1, w2, w3, Kg)
        w = dV[el, q]
        for m in range(48):
            for a in range(na):
                acc = 0.0
                for I in range(6):
                    acc += CA[I, m] * Gam[q, I, a]
                Kea[m, a] += acc
        for a in range(na):
            for b in range(na):
                acc = 0.0
                for I in range(6):
                    for J in range(6):
                        acc += Gam[q, I, a] * C[I, J] * Gam[q, J, b]
                Kaa[a, b] += acc * w
    _geometric_element(s0, s1, s2, s3, el, w0, w1, w2, w3, Kg, K)
    X, regular = solve_small(Kaa, Kea.T.copy())  # static condensation: K - K_ea K_aa^-1 K_ae
    if not regular:
        status[el] = SINGULAR
        return
    for a in range(48):
        for b in range(a, 48):
            acc = 0.0
            for i in range(na):
                acc += Kea[a, i] * X[i, b]
            K[el, a, b] -= acc
    finish_tangent(K, Kg, el)


_enhanced_call = _element_call(_enhanced_element)


@nb.njit(parallel=True, fastmath=FMA, cache=True)
def _stresses(s0, s1, s2, s3, u, dV, index, code, Dt, P, Gam, alpha_in, given, forces, E_out, S_out, alpha_out, f, W,
              status):
    """Strains and stresses at every point and, with ``forces``, F_e and the energy (forces alone:
    no dE is formed, the stages' force functions add S . dE)."""
    for ie in nb.prange(dV.shape[0]):
        _stresses_call(s0, s1, s2, s3, np.int64(ie), u, dV, index, code, Dt, P, Gam, alpha_in, given, forces, E_out,
                       S_out, alpha_out, f, W, status)


@nb.njit(fastmath=FMA, cache=True)
def _stresses_serial(s0, s1, s2, s3, u, dV, index, code, Dt, P, Gam, alpha_in, given, forces, E_out, S_out, alpha_out,
                     f, W, status):
    """The same on one thread (:func:`_element_call`)."""
    for el in range(dV.shape[0]):
        _stresses_call(s0, s1, s2, s3, el, u, dV, index, code, Dt, P, Gam, alpha_in, given, forces, E_out, S_out,
                       alpha_out, f, W, status)


def _stresses_element(s0, s1, s2, s3, el, u, dV, index, code, Dt, P, Gam, alpha_in, given, forces, E_out, S_out,
                      alpha_out, f, W, status):
    nq = dV.shape[1]
    na = Gam.shape[2]
    w0 = stage_workspace(s0, nq)  # separate statements: a tuple of arrays halves the speed
    w1 = stage_workspace(s1, nq)
    w2 = stage_workspace(s2, nq)
    w3 = stage_workspace(s3, nq)
    _element(s0, s1, s2, s3, el, u, w0, w1, w2, w3)
    E = np.empty(6)
    dE = np.empty((1, 1))  # never formed here
    S = np.empty(6)
    C = np.empty((6, 6))
    L = np.empty(SCRATCH)
    Eall = np.empty((nq, 6))
    # one pass without enhanced modes; with them the strains first, then the condensed parameters
    # and the laws (one call site of each stage function: each site is compiled on its own)
    for p in range(1 if na == 0 else 2):
        if p == 1:
            if given:
                for q in range(nq):
                    for I in range(6):
                        for a in range(na):
                            Eall[q, I] += Gam[q, I, a] * alpha_in[el, a]
            else:
                alpha = np.zeros(na)
                status[el] = condense(Eall, Gam, dV[el], index[el], code, Dt, P, alpha)
                if status[el] < 0:
                    return
                for a in range(na):
                    alpha_out[el, a] = alpha[a]
        for q in range(nq):
            if p == 0 or forces:  # again in the second pass: the force functions read q's point state
                _point(s0, s1, s2, s3, el, q, u, w0, w1, w2, w3, E, dE, False)
            if p == 0 and na > 0:
                for I in range(6):
                    Eall[q, I] = E[I]
                continue
            if p == 1:
                for I in range(6):
                    E[I] = Eall[q, I]
            _stress_point(s0, s1, s2, s3, el, q, E, dV, index, code, Dt, P, forces, E_out, S_out, f, W, S, C, L,
                          w0, w1, w2, w3)
    if forces:
        _force_element(s0, s1, s2, s3, el, w0, w1, w2, w3, f)


@nb.njit(inline="always")
def _stress_point(s0, s1, s2, s3, el, q, E, dV, index, code, Dt, P, forces, E_out, S_out, f, W, S, C, L,
                  w0, w1, w2, w3):
    """The law at point q: E, S out and, with ``forces``, the point's share of W and F_e."""
    k = index[el, q]
    psi = law_point(code[k], Dt, P, k, E, S, C, L, False)
    for I in range(6):
        E_out[el, q, I] = E[I]
        S_out[el, q, I] = S[I]
    if forces:
        w = dV[el, q]
        W[el] += psi * w
        for I in range(6):
            S[I] *= w
        _force_point(s0, s1, s2, s3, el, q, S, w0, w1, w2, w3, f)


_stresses_call = _element_call(_stresses_element)
_stresses_inline = _element_inline(_stresses_element)


@nb.njit(parallel=True, fastmath=FMA, cache=True)
def _stresses_light(s0, s1, s2, s3, u, dV, index, code, Dt, P, Gam, alpha_in, given, forces, E_out, S_out, alpha_out,
                    f, W, status):
    """:func:`_stresses` with the element inlined (:func:`_element_inline`)."""
    for ie in nb.prange(dV.shape[0]):
        el = ie  # the stages inline with a parameter named el: keep the loop index apart
        _stresses_inline(s0, s1, s2, s3, el, u, dV, index, code, Dt, P, Gam, alpha_in, given, forces, E_out, S_out,
                         alpha_out, f, W, status)


@nb.njit(fastmath=FMA)
def _state_strains(s0, s1, s2, s3, el, u, w0, w1, w2, w3, Eall, dE):
    """The strains (q, 6) of element el at displacement u (a call: one compile for both states)."""
    E = np.empty(6)
    _element(s0, s1, s2, s3, el, u, w0, w1, w2, w3)
    for q in range(Eall.shape[0]):
        _point(s0, s1, s2, s3, el, q, u, w0, w1, w2, w3, E, dE, False)
        for I in range(6):
            Eall[q, I] = E[I]


@nb.njit(parallel=True, fastmath=FMA, cache=True)
def _algorithmic(s0, s1, s2, s3, ua, ub, um, dV, index, code, Dt, P, Gam, f, status):
    """The discrete gradient's forces (Model.algorithmic_forces)."""
    for ie in nb.prange(dV.shape[0]):
        _algorithmic_call(s0, s1, s2, s3, np.int64(ie), ua, ub, um, dV, index, code, Dt, P, Gam, f, status)


@nb.njit(fastmath=FMA, cache=True)
def _algorithmic_serial(s0, s1, s2, s3, ua, ub, um, dV, index, code, Dt, P, Gam, f, status):
    """The same on one thread (:func:`_element_call`)."""
    for el in range(dV.shape[0]):
        _algorithmic_call(s0, s1, s2, s3, el, ua, ub, um, dV, index, code, Dt, P, Gam, f, status)


def _algorithmic_element(s0, s1, s2, s3, el, ua, ub, um, dV, index, code, Dt, P, Gam, f, status):
    nq = dV.shape[1]
    na = Gam.shape[2]
    w0 = stage_workspace(s0, nq)  # separate statements: a tuple of arrays halves the speed
    w1 = stage_workspace(s1, nq)
    w2 = stage_workspace(s2, nq)
    w3 = stage_workspace(s3, nq)
    Ea = np.empty((nq, 6))
    Eb = np.empty((nq, 6))
    E = np.empty(6)
    Em = np.empty(6)
    E1 = np.empty(6)
    E2 = np.empty(6)
    dE = np.empty((6, 48))
    S = np.empty(6)
    C = np.empty((6, 6))
    L = np.empty(SCRATCH)
    _state_strains(s0, s1, s2, s3, el, ua, w0, w1, w2, w3, Ea, dE)
    _state_strains(s0, s1, s2, s3, el, ub, w0, w1, w2, w3, Eb, dE)
    if na > 0:
        alpha = np.zeros(na)
        sa = condense(Ea, Gam, dV[el], index[el], code, Dt, P, alpha)
        sb = condense(Eb, Gam, dV[el], index[el], code, Dt, P, alpha)
        status[el] = min(sa, sb)
        if status[el] < 0:
            return
    _element(s0, s1, s2, s3, el, um, w0, w1, w2, w3)
    for q in range(nq):
        _point(s0, s1, s2, s3, el, q, um, w0, w1, w2, w3, E, dE, False)
        for I in range(6):
            E1[I] = Ea[q, I]
            E2[I] = Eb[q, I]
        k = index[el, q]
        discrete_gradient(code[k], Dt, P, k, E1, E2, S, C, L, Em)
        w = dV[el, q]
        for I in range(6):
            S[I] *= w
        _force_point(s0, s1, s2, s3, el, q, S, w0, w1, w2, w3, f)  # f += S . dE(um)
    _force_element(s0, s1, s2, s3, el, w0, w1, w2, w3, f)


_algorithmic_call = _element_call(_algorithmic_element)
_algorithmic_inline = _element_inline(_algorithmic_element)


@nb.njit(parallel=True, fastmath=FMA, cache=True)
def _algorithmic_light(s0, s1, s2, s3, ua, ub, um, dV, index, code, Dt, P, Gam, f, status):
    """:func:`_algorithmic` with the element inlined (:func:`_element_inline`)."""
    for ie in nb.prange(dV.shape[0]):
        el = ie
        _algorithmic_inline(s0, s1, s2, s3, el, ua, ub, um, dV, index, code, Dt, P, Gam, f, status)


def _laws(laws):
    return laws.index, laws.code, laws.D, laws.params


def _light(sd):
    """Whether a treatment's stages are Green strain stages alone (the rest empty)."""
    return all(isinstance(d, (Green, Skip)) for d in sd)


def _parallel(sd, call, light):
    """The parallel form of a kernel: with the element inlined for the light chains."""
    return light if _light(sd) else call


#: compile times of the kernels from a cold cache on a 2-core machine [s] (for the notice)
COMPILE_SECONDS = {_response: 15.0, _response_enhanced: 45.0, _response_enhanced_serial: 45.0,
                   _stresses: 20.0, _stresses_light: 20.0, _stresses_serial: 20.0,
                   _algorithmic: 20.0, _algorithmic_light: 15.0, _algorithmic_serial: 20.0}


class _Timing:
    """Seconds per call of one kernel on one element count, by thread count (a running mean),
    and when to try the count that is not the faster one again."""

    FIRST_GAP, MAX_GAP = 4, 128

    def __init__(self):
        self.seconds = {}
        self.calls = 0
        self.gap = self.FIRST_GAP
        self.probe_at = self.FIRST_GAP

    def pick(self, n):
        """The thread count of the next call, 1 or n: each once, then the faster one, the other
        again after 4, 8, ... 128 calls (so a machine that becomes busy, or quiet, is noticed)."""
        if n not in self.seconds:
            return n
        if 1 not in self.seconds:
            return 1
        best = self._faster(n)
        self.calls += 1
        if self.calls >= self.probe_at:
            self.gap = min(2 * self.gap, self.MAX_GAP)
            self.probe_at = self.calls + self.gap
            return n if best == 1 else 1
        return best

    def _faster(self, n):
        """1 or n, whichever has the smaller mean (both measured); None before that."""
        if len(self.seconds) < 2:
            return None
        return 1 if self.seconds[1] <= self.seconds[n] else n

    def record(self, count, n, seconds):
        before = self._faster(n)
        old = self.seconds.get(count)
        self.seconds[count] = seconds if old is None else 0.5 * (old + seconds)
        if before is not None and before != self._faster(n):
            self.gap = self.FIRST_GAP  # the faster count changed: look again soon
            self.probe_at = self.calls + self.gap


_timings = {}
_auto = threading.local()


class adaptive:
    """Context: the kernels called inside choose their thread count, one thread or numba's
    current count, by the time their calls take (:class:`_Timing`, per kernel and element
    count). The results do not depend on it: every element is computed by the same code on any
    thread count (bit for bit, tested). ``on=False``: the count set in numba is used as is."""

    def __init__(self, on=True):
        self.on = bool(on)

    def __enter__(self):
        self._outer = getattr(_auto, "on", False)
        _auto.on = self.on
        return self

    def __exit__(self, *exc):
        _auto.on = self._outer
        return False


def _run(parallel, serial, what, label, args, ne):
    """Call a kernel, saying first in one line when the call compiles (:mod:`.notice`). On one
    thread the serial twin runs (``serial``, if there is one); inside :class:`adaptive` the
    parallel form runs on the thread count its timings favour."""
    n = nb.get_num_threads()
    name = f"the {label + ' ' if label else ''}{what} kernel"
    if n == 1 or not getattr(_auto, "on", False):
        kernel = serial if n == 1 and serial is not None else parallel
        announce(kernel, args, name, COMPILE_SECONDS[kernel])
        kernel(*args)
        return
    timing = _timings.setdefault((parallel, ne), _Timing())
    count = timing.pick(n)
    compiles = announce(parallel, args, name, COMPILE_SECONDS[parallel])
    if count != n:
        nb.set_num_threads(count)
    try:
        t0 = time.perf_counter()
        parallel(*args)
        seconds = time.perf_counter() - t0
    finally:
        if count != n:
            nb.set_num_threads(n)
    if not compiles:
        timing.record(count, n, seconds)


def response(sd, tables, laws, Gam, e_el, tangent=True, label=""):
    """F_e (e, 16, 3), tangent (e, 48, 48) or None, energy (e,) and the condensation status (e,);
    ``label``: the variant's name (for the compile notice). Forces alone come from the stresses
    kernel, which forms no dE."""
    ne = e_el.shape[0]
    if not tangent:
        _, _, _, f, W, status = _evaluate(sd, tables, laws, Gam, e_el, None, True, label)
        return f.reshape(ne, 16, 3), None, W, status
    u = np.ascontiguousarray(e_el - tables.e0_el)
    f = np.zeros((ne, 48))
    K = np.zeros((ne, 48, 48))
    W = np.zeros(ne)
    status = np.zeros(ne, dtype=np.int64)
    what = "element (forces and tangent)"
    if Gam.shape[2]:
        _run(_response_enhanced, _response_enhanced_serial, what, label,
             (*sd, u, tables.dV, *_laws(laws), Gam, True, f, K, W, status), ne)
    else:
        _run(_response, None, what, label, (*sd, u, tables.dV, *_laws(laws), True, f, K, W), ne)
    return f.reshape(ne, 16, 3), K, W, status


def _evaluate(sd, tables, laws, Gam, e_el, alpha, forces, label):
    ne, nq = tables.dV.shape
    na = Gam.shape[2]
    u = np.ascontiguousarray(e_el - tables.e0_el)
    E, S = np.zeros((ne, nq, 6)), np.zeros((ne, nq, 6))
    alpha_out = np.zeros((ne, na))
    given = alpha is not None
    alpha_in = np.ascontiguousarray(alpha, dtype=float) if given else alpha_out
    f = np.zeros((ne if forces else 1, 48))
    W = np.zeros(ne if forces else 1)
    status = np.zeros(ne, dtype=np.int64)
    _run(_parallel(sd, _stresses, _stresses_light), _stresses_serial, "stresses and forces", label,
         (*sd, u, tables.dV, *_laws(laws), Gam, alpha_in, given, forces, E, S, alpha_out, f, W, status), ne)
    return E, S, alpha_out, f, W, status


def stresses(sd, tables, laws, Gam, e_el, alpha=None, label=""):
    """E, S (e, q, 6) at the set's points, the condensed parameters (e, n_a) and the status; with
    ``alpha`` given (output points) the enhanced strain uses it instead of condensing here."""
    E, S, alpha_out, _, _, status = _evaluate(sd, tables, laws, Gam, e_el, alpha, False, label)
    return E, S, alpha_out, status


def algorithmic(sd, tables, laws, Gam, ea_el, eb_el, label=""):
    """Discrete-gradient elastic force per element (e, 16, 3) and the condensation status."""
    ne = ea_el.shape[0]
    ua = np.ascontiguousarray(ea_el - tables.e0_el)
    ub = np.ascontiguousarray(eb_el - tables.e0_el)
    f = np.zeros((ne, 48))
    status = np.zeros(ne, dtype=np.int64)
    _run(_parallel(sd, _algorithmic, _algorithmic_light), _algorithmic_serial, "discrete-gradient forces", label,
         (*sd, ua, ub, np.ascontiguousarray(0.5 * (ua + ub)), tables.dV, *_laws(laws), Gam, f, status), ne)
    return f.reshape(ne, 16, 3), status
