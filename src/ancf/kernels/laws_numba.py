"""Compiled material laws at one point, by kernel code (see :mod:`ancf.materials`): the stress
S (6), the tangent dS/dE (6, 6) and the energy density at a Voigt Green strain E (6).

Row k of the point laws is read by index (Dt[k, I, J]), never as a view Dt[k]: a view is
reference counted, and that per point halves the speed of the tangent loop (measured)."""
import numba as nb

#: scratch per element the laws may use
SCRATCH = 42


@nb.njit(inline="always")
def law_point(code, Dt, P, k, E, S, C, L):
    """Stress at strain E into S and the tangent into C (6, 6) for row k of the point laws;
    returns psi. Code 0 (linear): S = D E, C = D, psi = E . S / 2."""
    psi = 0.0
    for I in range(6):
        acc = 0.0
        for J in range(6):
            d = Dt[k, I, J]
            acc += d * E[J]
            C[I, J] = d
        S[I] = acc
        psi += acc * E[I]
    return 0.5 * psi


@nb.njit(inline="always")
def discrete_gradient(code, Dt, P, k, Ea, Eb, S, C, L, Em):
    """Stress S_d with S_d . (E_b - E_a) = psi(E_b) - psi(E_a) into ``S``: for a linear law the
    stress of the mean strain (Em is scratch)."""
    for I in range(6):
        Em[I] = 0.5 * (Ea[I] + Eb[I])
    law_point(code, Dt, P, k, Em, S, C, L)
