"""Compiled strain stages: the protocol a strain part's compiled form implements, and the Green
strain stage every treatment starts from.

A stage is a namedtuple class of arrays (the part's tables), registered with
:func:`register_stage` and seven functions that numba compiles into the staged kernels
(:mod:`ancf.kernels.staged`) for each combination of stages, dispatched on the namedtuple type
at compile time and cached like any kernel:

- ``workspace(d, nq)``: the stage's per-element scratch, ONE float64 array that the stage
  indexes by offsets (scratch passed as a tuple of arrays, or as views, halves the speed of the
  whole kernel: numba then loses the arrays' no-alias information; measured);
- ``element(d, el, u, ws)``: element-level work before the points (tying-point strains, ...);
- ``point(d, el, q, u, ws, E, dE, full)``: the strain E (6) at point q and, when ``full``, its
  variation dE (6, 48) (the first stage sets them, later stages correct them in place);
- ``force_point(d, el, q, S_w, ws, f)``: forces alone (no dE formed): the stage's share of
  S_w . dE_q, added to f[el] (48) or gathered in ws for ``force_element``; called after ``point``
  of the same q with ``full`` False;
- ``force_element(d, el, ws, f)``: element-level force terms after the points;
- ``geometric_point(d, el, q, S_w, ws, Kg)``: add S_w : d^2E_q/de de to Kg (16, 16; upper
  triangle, acting as Kg (x) I_3), S_w the weighted stress at q;
- ``geometric_element(d, el, ws, Kg, K)``: element-level geometric terms after the points, into
  Kg, and (a strain not quadratic in e) full terms into the upper triangle of K[el] (48, 48).

``u`` is the displacement e_el - e0_el of every element (e, 16, 3). :func:`chain` lists the
stages of a treatment (at most MAX_STAGES, run in order); the integration stage, the material law and the condensation of
enhanced modes live in the staged kernels and know nothing of the stages.

numba's cache tracks only the file of the cached kernel: after editing a stage, touch
``kernels/staged.py`` (or clear its ``__pycache__``) so the kernels recompile.
"""
from collections import namedtuple

import numba as nb
import numpy as np
from numba.extending import overload


_STAGES = {}
_NAMES = ("workspace", "element", "point", "force_point", "force_element", "geometric_point", "geometric_element")


def register_stage(cls, workspace, element, point, force_point, force_element, geometric_point, geometric_element):
    """Register the seven compiled functions of the stage namedtuple class ``cls`` (plain
    functions numba can compile, with the signatures of the module docstring)."""
    _STAGES[cls] = dict(zip(_NAMES, (workspace, element, point, force_point, force_element, geometric_point,
                                     geometric_element)))


def _impl(d, name):
    cls = getattr(d, "instance_class", None)
    entry = _STAGES.get(cls)
    return None if entry is None else entry[name]


# Python stubs; numba resolves them per stage type through the overloads below.
def stage_workspace(d, nq):
    raise NotImplementedError("compiled stage functions run inside numba kernels only")


def stage_element(d, el, u, ws):
    raise NotImplementedError("compiled stage functions run inside numba kernels only")


def stage_point(d, el, q, u, ws, E, dE, full):
    raise NotImplementedError("compiled stage functions run inside numba kernels only")


def stage_force_point(d, el, q, S_w, ws, f):
    raise NotImplementedError("compiled stage functions run inside numba kernels only")


def stage_force_element(d, el, ws, f):
    raise NotImplementedError("compiled stage functions run inside numba kernels only")


def stage_geometric_point(d, el, q, S_w, ws, Kg):
    raise NotImplementedError("compiled stage functions run inside numba kernels only")


def stage_geometric_element(d, el, ws, Kg, K):
    raise NotImplementedError("compiled stage functions run inside numba kernels only")


@overload(stage_workspace, inline="always")
def _ov_workspace(d, nq):
    return _impl(d, "workspace")


@overload(stage_element, inline="always")
def _ov_element(d, el, u, ws):
    return _impl(d, "element")


@overload(stage_point, inline="always")
def _ov_point(d, el, q, u, ws, E, dE, full):
    return _impl(d, "point")


@overload(stage_force_point, inline="always")
def _ov_force_point(d, el, q, S_w, ws, f):
    return _impl(d, "force_point")


@overload(stage_force_element, inline="always")
def _ov_force_element(d, el, ws, f):
    return _impl(d, "force_element")


@overload(stage_geometric_point, inline="always")
def _ov_geometric_point(d, el, q, S_w, ws, Kg):
    return _impl(d, "geometric_point")


@overload(stage_geometric_element, inline="always")
def _ov_geometric_element(d, el, ws, Kg, K):
    return _impl(d, "geometric_element")


# -- composition ----------------------------------------------------------------------------------
#: stages per treatment the staged kernels take (flat arguments: numba's parallel loops cannot
#: take nested stage tuples); raise it, and the argument lists in staged.py, for longer chains
MAX_STAGES = 4

Skip = namedtuple("Skip", ["unused"])  # an empty stage slot


register_stage(Skip, lambda d, nq: d.unused, lambda d, el, u, ws: None,  # never written: no allocation
               lambda d, el, q, u, ws, E, dE, full: None, lambda d, el, q, S_w, ws, f: None,
               lambda d, el, ws, f: None, lambda d, el, q, S_w, ws, Kg: None, lambda d, el, ws, Kg, K: None)


def chain(stages):
    """The stages of a treatment in order, padded with Skip to MAX_STAGES (a tuple)."""
    stages = list(stages)
    if not 1 <= len(stages) <= MAX_STAGES:
        raise ValueError(f"a compiled strain treatment has 1 to {MAX_STAGES} stages, got {len(stages)}")
    return tuple(stages) + (Skip(np.zeros(1)),) * (MAX_STAGES - len(stages))


# -- the Green strain stage --------------------------------------------------------------------------
Green = namedtuple("Green", ["B", "R0"])  # dS/dX (e, q, 16, 3) and F at e0 (e, q, 3, 3)

_PAIRS = np.array([[0, 0], [1, 1], [2, 2], [1, 2], [0, 2], [0, 1]], dtype=np.int64)


@nb.njit(inline="always")
def _green_workspace(d, nq):
    return np.empty(75)  # H = du/dX [0:9], F [9:18], S tensor [18:27], dS/dX S [27:75]


@nb.njit(inline="always")
def _green_element(d, el, u, ws):
    return None


@nb.njit(inline="always")
def _green_point(d, el, q, u, ws, E, dE, full):
    """H = du/dX, F = R + H, the Voigt Green strain E (Eq. 12) from the displacement gradient
    and (``full``) its variation dE (6, 48), at point q of element el."""
    pairs = _PAIRS
    B, R0 = d.B, d.R0
    for c in range(3):
        for j in range(3):
            acc = 0.0
            for k in range(16):
                acc += u[el, k, c] * B[el, q, k, j]
            ws[3 * c + j] = acc
            ws[9 + 3 * c + j] = R0[el, q, c, j] + acc
    for I in range(6):
        i = pairs[I, 0]
        j = pairs[I, 1]
        a = 0.0
        for c in range(3):
            a += R0[el, q, c, i] * ws[3 * c + j] + ws[3 * c + i] * R0[el, q, c, j] + ws[3 * c + i] * ws[3 * c + j]
        E[I] = 0.5 * a if i == j else a
        if not full:
            continue
        for k in range(16):
            for c in range(3):
                if i == j:
                    dE[I, 3 * k + c] = B[el, q, k, i] * ws[9 + 3 * c + i]
                else:
                    dE[I, 3 * k + c] = B[el, q, k, i] * ws[9 + 3 * c + j] + B[el, q, k, j] * ws[9 + 3 * c + i]


@nb.njit(inline="always")
def _green_force_point(d, el, q, S_w, ws, f):
    """f[el, 3k + c] += sum_i B[k, i] (F S_w)[c, i] (S_w . dE without forming dE; F at ws[9:18]).
    P = F S in scalars: stores into f may alias the arrays as far as the compiler knows."""
    s00, s11, s22, s12, s02, s01 = S_w[0], S_w[1], S_w[2], S_w[3], S_w[4], S_w[5]
    B = d.B
    for c in range(3):
        F0, F1, F2 = ws[9 + 3 * c], ws[10 + 3 * c], ws[11 + 3 * c]
        P0 = F0 * s00 + F1 * s01 + F2 * s02
        P1 = F0 * s01 + F1 * s11 + F2 * s12
        P2 = F0 * s02 + F1 * s12 + F2 * s22
        for k in range(16):
            f[el, 3 * k + c] += B[el, q, k, 0] * P0 + B[el, q, k, 1] * P1 + B[el, q, k, 2] * P2


@nb.njit(inline="always")
def _green_geometric_point(d, el, q, S_w, ws, Kg):
    """dS/dX S dS/dX^T of point q (upper triangle)."""
    pairs = _PAIRS
    B = d.B
    for I in range(6):
        ws[18 + 3 * pairs[I, 0] + pairs[I, 1]] = S_w[I]
        ws[18 + 3 * pairs[I, 1] + pairs[I, 0]] = S_w[I]
    for k in range(16):
        for j in range(3):
            acc = 0.0
            for i in range(3):
                acc += B[el, q, k, i] * ws[18 + 3 * i + j]
            ws[27 + 3 * k + j] = acc
    for k in range(16):
        for m in range(k, 16):
            acc = 0.0
            for j in range(3):
                acc += ws[27 + 3 * k + j] * B[el, q, m, j]
            Kg[k, m] += acc


@nb.njit(inline="always")
def _green_geometric_element(d, el, ws, Kg, K):
    return None


register_stage(Green, lambda d, nq: _green_workspace(d, nq), lambda d, el, u, ws: _green_element(d, el, u, ws),
               lambda d, el, q, u, ws, E, dE, full: _green_point(d, el, q, u, ws, E, dE, full),
               lambda d, el, q, S_w, ws, f: _green_force_point(d, el, q, S_w, ws, f),
               lambda d, el, ws, f: None,
               lambda d, el, q, S_w, ws, Kg: _green_geometric_point(d, el, q, S_w, ws, Kg),
               lambda d, el, ws, Kg, K: _green_geometric_element(d, el, ws, Kg, K))
