"""Gauss-Legendre tensor-product rules on the element [-1, 1]^3."""
import numpy as np

from .errors import InputError


def gauss_legendre(n):
    """Points and weights of the n-point Gauss-Legendre rule on [-1, 1] (exact to degree 2n-1)."""
    if int(n) != n or n < 1:
        raise InputError(f"quadrature order n = {n!r}: must be a positive integer")
    return np.polynomial.legendre.leggauss(int(n))


def tensor_rule(order=(4, 4, 2)):
    """Tensor rule with ``order`` = (n_xi, n_eta, n_zeta) points.

    The default 4 x 4 x 2 integrates the mass matrix and the linear stiffness of a flat
    rectangular element exactly (cubic x cubic in-plane, linear x linear through the
    thickness). Shape: returns points (n_qp, 3) and weights (n_qp,), xi fastest.
    """
    order = tuple(order)
    if len(order) != 3:
        raise InputError(f"quadrature order {order!r}: give three numbers (n_xi, n_eta, n_zeta)")
    (x, wx), (y, wy), (z, wz) = (gauss_legendre(n) for n in order)
    Z, Y, X = np.meshgrid(z, y, x, indexing="ij")
    WZ, WY, WX = np.meshgrid(wz, wy, wx, indexing="ij")
    points = np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=-1)
    return points, (WX * WY * WZ).ravel()


def layered_rule(order=(4, 4, 2), breaks=(-1.0, 1.0)):
    """Tensor rule with n_zeta Gauss points inside each thickness interval [breaks[i],
    breaks[i+1]] (laminates: one interval per ply, so piecewise material data is integrated
    ply by ply). ``breaks`` = (-1, 1) gives exactly :func:`tensor_rule`. Shape: points
    (n_qp, 3), weights (n_qp,), xi fastest, then eta, then zeta bottom to top."""
    order = tuple(order)
    breaks = np.asarray(breaks, dtype=float)
    if len(order) != 3:
        raise ValueError(f"quadrature order {order!r}: give three numbers (n_xi, n_eta, n_zeta)")
    if breaks.ndim != 1 or len(breaks) < 2 or breaks[0] != -1.0 or breaks[-1] != 1.0 or np.any(np.diff(breaks) <= 0):
        raise ValueError(f"thickness breaks {breaks.tolist()}: expected increasing values from -1 to 1")
    (x, wx), (y, wy), (g, wg) = (gauss_legendre(n) for n in order)
    lo, hi = breaks[:-1, None], breaks[1:, None]
    z = ((lo + hi) / 2 + (hi - lo) / 2 * g).ravel()  # (-1, 1): exactly g
    wz = ((hi - lo) / 2 * wg).ravel()
    Z, Y, X = np.meshgrid(z, y, x, indexing="ij")
    WZ, WY, WX = np.meshgrid(wz, wy, wx, indexing="ij")
    return np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=-1), (WX * WY * WZ).ravel()
