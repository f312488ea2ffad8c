"""The 16 shape functions of the fully-parameterized plate element (Eq. 3-4).

Node ``n`` (0..3) sits at (xi_n, eta_n) = (-1,-1), (1,-1), (1,1), (-1,1), counter-clockwise.
Function ``k = 4 n + s`` multiplies slot ``s`` of node ``n`` (0 = r, 1 = r_x, 2 = r_y,
3 = r_z). With element lengths (l_x, l_y, l_z) these are exactly S_1 .. S_16 of Eq. 4
(the in-plane part is the 12-term Adini-Clough-Melosh cubic, the thickness part z times
the bilinear functions). Written compactly per node; ``tests/test_shape.py`` checks them
against Eq. 4 typed in as printed.
"""
import numpy as np

#: Parametric coordinates of the four nodes, counter-clockwise from (-1, -1).
NODE_XI = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])


def shape_functions(xi, eta, zeta, lengths=(2.0, 2.0, 2.0)):
    """Values S_k (Eq. 4) and derivatives dS_k/d(xi, eta, zeta). [1, m]

    ``xi, eta, zeta``: arrays of one shape (...). ``lengths`` = (l_x, l_y, l_z) in m; the
    default 2 gives the parametric functions (gradients taken per unit xi).
    Shape: returns S (..., 16) and dS (..., 16, 3).
    """
    s, t, z = (np.asarray(a, dtype=float)[..., None] for a in (xi, eta, zeta))  # (..., 1)
    sn, tn = NODE_XI[:, 0], NODE_XI[:, 1]  # (4,)
    lx, ly, lz = lengths
    a = 1.0 + sn * s  # (..., 4) bilinear factors
    b = 1.0 + tn * t
    c = s * s + t * t - sn * s - tn * t - 2.0
    p = (s - sn) * (s + sn) ** 2  # Hermite slope cubic in xi
    dp = (s + sn) ** 2 + 2.0 * (s - sn) * (s + sn)
    q = (t - tn) * (t + tn) ** 2
    dq = (t + tn) ** 2 + 2.0 * (t - tn) * (t + tn)
    zero = np.zeros_like(a * b)
    one = np.ones_like(zero)

    S = np.stack([
        -a * b * c / 8.0,
        lx / 16.0 * b * p,
        ly / 16.0 * a * q,
        lz / 8.0 * z * a * b,
    ], axis=-1)  # (..., 4 nodes, 4 slots)
    dS_dxi = np.stack([
        -(sn * b * c + a * b * (2.0 * s - sn)) / 8.0,
        lx / 16.0 * b * dp,
        ly / 16.0 * sn * q,
        lz / 8.0 * z * sn * b,
    ], axis=-1)
    dS_deta = np.stack([
        -(a * tn * c + a * b * (2.0 * t - tn)) / 8.0,
        lx / 16.0 * tn * p,
        ly / 16.0 * a * dq,
        lz / 8.0 * z * a * tn,
    ], axis=-1)
    dS_dzeta = np.stack([zero, zero, zero, lz / 8.0 * a * b * one], axis=-1)
    shape_ = S.shape[:-2] + (16,)
    dS = np.stack([dS_dxi, dS_deta, dS_dzeta], axis=-1)  # (..., 4, 4, 3)
    return S.reshape(shape_), dS.reshape(shape_ + (3,))
