"""Linearised eigen-analysis K phi = omega^2 M phi by sparse shift-invert (Lanczos, ARPACK).

The shift sigma < 0 keeps K - sigma M positive definite even for a free model (6 rigid-body
modes with omega = 0), so the same factorisation back ends as the static solver apply and the
eigenvalues nearest to sigma are the lowest ones.
"""
import time

import numpy as np
import scipy.linalg as sla
import scipy.sparse.linalg as spla

from ..constraints import Reduction, free_rigid_modes, rigid_body_modes
from ..errors import SolverError
from .linear import factorize, single_threaded_mkl

DENSE_LIMIT = 600  # free coordinates up to which a dense eigen-solver is used


def solve_modes(model, k=10, e=None, sigma=None, backend=None, tol=0.0):
    """The ``k`` lowest elastic modes plus every rigid-body mode the constraints leave free.

    ``e``: configuration for a prestressed analysis (tangent K_t(e)); default e0 (K0).
    Returns a :class:`ancf.results.ModalResult` with mass-normalised shapes (phi^T M phi = I).
    """
    if int(k) != k or k < 1:
        raise ValueError(f"k = {k!r}: must be a positive integer number of modes")
    if model.material.rho <= 0:
        raise ValueError("modal analysis needs a density: Material(..., rho > 0)")
    if backend == "petsc":  # SLEPc on the distributed matrices (mpirun), optional
        if e is not None:
            raise SolverError("the PETSc back end computes modes about the initial configuration only")
        from ..petsc import solve_modes_petsc
        return solve_modes_petsc(model, k)
    t0 = time.perf_counter()
    e = model.e0 if e is None else np.asarray(e, dtype=float)
    n_rigid = free_rigid_modes(e, model.fixed_dofs)
    free = model.free_dofs
    indptr, indices, _ = model.dofmap.pattern
    red = Reduction(indptr, indices, free, model.n_dof)
    K = red.matrix(model.stiffness_matrix(e))
    M = red.matrix(model.mass_matrix())
    n_want = int(k) + n_rigid
    if n_want > len(free):
        raise ValueError(f"k = {k}: the model has only {len(free) - n_rigid} elastic modes "
                         f"({len(free)} free coordinates, {n_rigid} rigid-body modes)")
    from ..results import ModalResult
    if len(free) <= DENSE_LIMIT:  # small models: a dense generalized eigh
        lam, V = sla.eigh(K.toarray(), M.toarray(), subset_by_index=[0, n_want - 1])
    else:
        with single_threaded_mkl():
            lam, V = _shift_invert(K, M, n_want, sigma, backend, tol)
    V = _ritz(K, M, V)
    if n_rigid:
        Rb = _rigid_basis(model, e, free, n_rigid, M)
        V_el = V[:, n_rigid:] - Rb @ (Rb.T @ (M @ V[:, n_rigid:]))  # M-orthogonal to rigid motion
        V_el = _ritz(K, M, V_el)
        V = np.hstack([Rb, V_el])
    lam = np.einsum("ij,ij->j", V, K @ V)
    if n_rigid and e is model.e0:
        # rigid-body modes: the strain energy of the linearised strains, free of the round-off
        # (eps |K|) that the quadratic form phi^T K phi carries
        from ..postprocess import modal_strain_energy
        full = np.zeros((model.n_dof, n_rigid))
        full[free] = V[:, :n_rigid]
        lam[:n_rigid] = 2.0 * modal_strain_energy(model, full)
    shapes = np.zeros((model.n_dof, len(lam)))
    shapes[free] = V
    return ModalResult(model, lam, shapes, n_rigid, e, time.perf_counter() - t0)


def _shift_invert(K, M, n_want, sigma, backend, tol):
    if sigma is None:
        # a shift well below omega_1^2 but far above round-off of the rigid-body pivots
        ratio = K.diagonal() / np.maximum(M.diagonal(), 1e-300)
        sigma = -1e-9 * np.median(ratio)
    A = (K - sigma * M).tocsr()
    A.sort_indices()
    lu = factorize(A, backend)
    M = M.copy()
    M.eliminate_zeros()  # the assembled 12 x 12 node blocks of M are two-thirds zeros
    op = spla.LinearOperator(A.shape, matvec=lu.solve, dtype=float)
    ncv = min(K.shape[0], max(2 * n_want + 1, n_want + 20))
    try:
        return spla.eigsh(K, k=n_want, M=M, sigma=sigma, which="LM", OPinv=op, ncv=ncv, tol=tol)
    except spla.ArpackNoConvergence as exc:
        raise SolverError(f"eigen-solver did not converge ({exc})") from None
    finally:
        if hasattr(lu, "free"):
            lu.free()  # release PARDISO's memory while still single-threaded


def _ritz(K, M, V):
    """Rayleigh-Ritz on span(V): exactly M-orthonormal, K-diagonal vectors, ascending."""
    G = V.T @ (M @ V)
    Lc = np.linalg.cholesky(0.5 * (G + G.T))
    W = sla.solve_triangular(Lc, V.T, lower=True).T
    Kr = W.T @ (K @ W)
    _, Q = np.linalg.eigh(0.5 * (Kr + Kr.T))
    return W @ Q


def _rigid_basis(model, e, free, n_rigid, M):
    """M-orthonormal basis of the rigid-body motions that the constraints leave free."""
    R = rigid_body_modes(e)
    fixed = model.fixed_dofs
    N = sla.null_space(R[fixed] / np.linalg.norm(R, axis=0), rcond=1e-8) if len(fixed) else np.eye(6)
    Rb = (R / np.linalg.norm(R, axis=0))[free] @ N[:, :n_rigid]
    G = Rb.T @ (M @ Rb)
    Lc = np.linalg.cholesky(0.5 * (G + G.T))
    return sla.solve_triangular(Lc, Rb.T, lower=True).T
