"""Compiled material laws at one point, by kernel code (see :mod:`ancf.materials`, where the
NumPy reference and the equations are): the stress S (6), the tangent dS/dE (6, 6) and the
energy density at a Voigt Green strain E (6).

Row k of the point laws is read by index (Dt[k, I, J]), never as a view Dt[k]: a view is
reference counted, and that per point halves the speed of the tangent loop (measured)."""
import math

import numba as nb
import numpy as np

from ..elements.bound import DG_THRESHOLD
from ..materials import MOONEY_RIVLIN, NEO_HOOKE

_PAIRS = np.array([[0, 0], [1, 1], [2, 2], [1, 2], [0, 2], [0, 1]], dtype=np.int64)
#: scratch per element for the hyperelastic laws: C^-1 [0:9], B = I1 I - C [9:18], E [18:27],
#: M [27:36], a second stress [36:42]
SCRATCH = 42


@nb.njit(inline="always")
def _x_minus_log1p(x):
    if abs(x) < 1e-3:
        return x * x * (0.5 - x * (1 / 3 - x * (0.25 - x * (0.2 - x / 6))))
    return x - math.log1p(x)


@nb.njit(inline="always")
def _expm1_minus_x(x):
    if abs(x) < 1e-3:
        return x * x * (0.5 + x * (1 / 6 + x * (1 / 24 + x * (1 / 120 + x / 720))))
    return math.expm1(x) - x


@nb.njit(fastmath={"contract"})
def hyperelastic_point(code, p0, p1, p2, E, S, C, L, tangent=True):
    """psi, S and (``tangent``) dS/dE (into S, C) of a hyperelastic law (NEO_HOOKE: mu, lambda;
    MOONEY_RIVLIN: c10, c01, kappa) at strain E; L is scratch (SCRATCH). Non-finite for det C <= 0."""
    pairs = _PAIRS
    for I in range(6):  # tensor E at L[18 + 3 i + j]
        i, j = pairs[I, 0], pairs[I, 1]
        v = E[I] if i == j else 0.5 * E[I]
        L[18 + 3 * i + j] = v
        L[18 + 3 * j + i] = v
    trE = L[18] + L[22] + L[26]
    trE2 = 0.0
    for i in range(3):
        for j in range(3):
            trE2 += L[18 + 3 * i + j] * L[18 + 3 * j + i]
    I2E = 0.5 * (trE * trE - trE2)
    I3E = (L[18] * (L[22] * L[26] - L[23] * L[25]) - L[19] * (L[21] * L[26] - L[23] * L[24])
           + L[20] * (L[21] * L[25] - L[22] * L[24]))
    delta = 2.0 * trE + 4.0 * I2E + 8.0 * I3E  # det C - 1
    if not delta > -1.0:
        for I in range(6):
            S[I] = np.nan
        return np.nan
    lnJ = 0.5 * math.log1p(delta)
    J = math.exp(lnJ)
    t = 0.5 * _x_minus_log1p(delta) - 2.0 * I2E - 4.0 * I3E  # tr E - ln J
    detC = 1.0 + delta
    # C = I + 2E and its inverse by the adjugate (L[0:9]); B = I1 I - C (L[9:18])
    c00, c01, c02 = 1.0 + 2.0 * L[18], 2.0 * L[19], 2.0 * L[20]
    c11, c12, c22 = 1.0 + 2.0 * L[22], 2.0 * L[23], 1.0 + 2.0 * L[26]
    L[0] = (c11 * c22 - c12 * c12) / detC
    L[1] = L[3] = (c02 * c12 - c01 * c22) / detC
    L[2] = L[6] = (c01 * c12 - c02 * c11) / detC
    L[4] = (c00 * c22 - c02 * c02) / detC
    L[5] = L[7] = (c01 * c02 - c00 * c12) / detC
    L[8] = (c00 * c11 - c01 * c01) / detC
    I1 = 3.0 + 2.0 * trE
    I2 = 3.0 + 4.0 * trE + 4.0 * I2E
    for i in range(3):
        for j in range(3):
            L[9 + 3 * i + j] = (I1 if i == j else 0.0) - (1.0 if i == j else 0.0) - 2.0 * L[18 + 3 * i + j]
    # M with S = C^-1 M (M a polynomial in E, so it commutes with C), and the scalars of dS/dE
    if code == NEO_HOOKE:
        mu, lam = p0, p1
        psi = mu * t + 0.5 * lam * lnJ * lnJ
        for i in range(3):
            for j in range(3):
                L[27 + 3 * i + j] = 2.0 * mu * L[18 + 3 * i + j] + (lam * lnJ if i == j else 0.0)
        W2 = 0.0
        W1J = 0.0
        W2J = 0.0
        JWJ = lam * lnJ - mu
        J2WJJ = mu + lam * (1.0 - lnJ)
    else:  # MOONEY_RIVLIN
        c10, c01_, kap = p0, p1, p2
        b = -2.0 / 3.0 * lnJ
        Jm23 = math.exp(b)
        Jm43 = math.exp(2.0 * b)
        I1bar_3 = 3.0 * _expm1_minus_x(b) + 2.0 * trE * math.expm1(b) + 2.0 * t
        I2bar_3 = 3.0 * _expm1_minus_x(2.0 * b) + 4.0 * t + 4.0 * trE * math.expm1(2.0 * b) + 4.0 * I2E * Jm43
        Jm1 = math.expm1(lnJ)
        psi = c10 * I1bar_3 + c01_ * I2bar_3 + 0.5 * kap * Jm1 * Jm1
        for i in range(3):
            for j in range(3):
                eij = L[18 + 3 * i + j]
                dev = eij - (trE / 3.0 if i == j else 0.0)
                e2 = 0.0
                for k in range(3):
                    e2 += L[18 + 3 * i + k] * L[18 + 3 * k + j]
                A = trE * eij - e2 - (2.0 / 3.0 * I2E if i == j else 0.0)
                L[27 + 3 * i + j] = (4.0 * c10 * Jm23 * dev + 2.0 * c01_ * Jm43 * (2.0 * dev + 4.0 * A)
                                     + (kap * J * Jm1 if i == j else 0.0))
        W2 = c01_ * Jm43
        W1J = -2.0 / 3.0 * c10 * Jm23
        W2J = -4.0 / 3.0 * c01_ * Jm43
        JWJ = -2.0 / 3.0 * c10 * Jm23 * I1 - 4.0 / 3.0 * c01_ * Jm43 * I2 + kap * J * Jm1
        J2WJJ = 10.0 / 9.0 * c10 * Jm23 * I1 + 28.0 / 9.0 * c01_ * Jm43 * I2 + kap * J * J
    for I in range(6):
        i, j = pairs[I, 0], pairs[I, 1]
        acc = 0.0
        for k in range(3):
            acc += L[3 * i + k] * L[27 + 3 * k + j]
        S[I] = acc
    if not tangent:
        return psi
    g = J2WJJ + JWJ
    for I in range(6):
        a, b_ = pairs[I, 0], pairs[I, 1]
        dab = 1.0 if a == b_ else 0.0
        ciab = L[3 * a + b_]
        bab = L[9 + 3 * a + b_]
        for K in range(I, 6):
            c, d = pairs[K, 0], pairs[K, 1]
            dcd = 1.0 if c == d else 0.0
            cicd = L[3 * c + d]
            bcd = L[9 + 3 * c + d]
            ii = 0.5 * ((1.0 if a == c else 0.0) * (1.0 if b_ == d else 0.0)
                        + (1.0 if a == d else 0.0) * (1.0 if b_ == c else 0.0))
            iic = 0.5 * (L[3 * a + c] * L[3 * b_ + d] + L[3 * a + d] * L[3 * b_ + c])
            v = (4.0 * W2 * (dab * dcd - ii) + 2.0 * W1J * (dab * cicd + ciab * dcd)
                 + 2.0 * W2J * (bab * cicd + ciab * bcd) + g * ciab * cicd - 2.0 * JWJ * iic)
            C[I, K] = v
            C[K, I] = v
    return psi


@nb.njit(inline="always")
def law_point(code, Dt, P, k, E, S, C, L, tangent=True):
    """Stress at strain E into S and (``tangent``) the tangent into C (6, 6) for row k of the
    point laws; returns psi. Code 0 (linear): S = D E, C = D, psi = E . S / 2; others: from
    C = 2E + I."""
    if code != 0:
        return hyperelastic_point(code, P[k, 0], P[k, 1], P[k, 2], E, S, C, L, tangent)
    psi = 0.0
    for I in range(6):
        acc = 0.0
        for J in range(6):
            acc += Dt[k, I, J] * E[J]
        S[I] = acc
        psi += acc * E[I]
    if tangent:
        for I in range(6):
            for J in range(6):
                C[I, J] = Dt[k, I, J]
    return 0.5 * psi


@nb.njit(inline="always")
def discrete_gradient(code, Dt, P, k, Ea, Eb, S, C, L, Em):
    """Stress S_d with S_d . (E_b - E_a) = psi(E_b) - psi(E_a) into ``S`` (Em is scratch (6)): the
    stress of the mean strain, plus for a nonlinear law Gonzalez's correction (psi_b - psi_a -
    S_mid . dE) dE / |dE|^2 where |dE| > DG_THRESHOLD."""
    for I in range(6):
        Em[I] = 0.5 * (Ea[I] + Eb[I])
    law_point(code, Dt, P, k, Em, S, C, L, False)
    if code == 0:
        return
    n2 = 0.0
    sd = 0.0
    for I in range(6):
        dE = Eb[I] - Ea[I]
        n2 += dE * dE
        sd += S[I] * dE
    if n2 <= DG_THRESHOLD * DG_THRESHOLD:
        return
    for I in range(6):  # keep S_mid in Em while the end states use S's scratch in L
        L[36 + I] = S[I]
    psi_b = law_point(code, Dt, P, k, Eb, S, C, L, False)
    psi_a = law_point(code, Dt, P, k, Ea, S, C, L, False)
    corr = (psi_b - psi_a - sd) / n2
    for I in range(6):
        S[I] = L[36 + I] + corr * (Eb[I] - Ea[I])
