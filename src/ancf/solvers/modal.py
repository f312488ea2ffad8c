"""Linearised eigen-analysis K phi = omega^2 M phi by sparse shift-invert Lanczos.

The shift sigma < 0 keeps K - sigma M positive definite even for a free model (6 rigid-body
modes with omega = 0), so the same factorisation back ends as the static solver apply and the
eigenvalues nearest to sigma are the lowest ones. Default: a block Lanczos of our own that
deflates the exactly known rigid-body modes and applies the factorisation to whole blocks
(PARDISO's substitutions cost ~5x less per vector in blocks of 24-40 than one at a time);
``method="arpack"``: scipy's eigsh, one substitution per Lanczos step.
"""
import time

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..constraints import Reduction, free_rigid_modes, rigid_body_modes
from ..errors import InputError, SolverError
from .checks import NonFiniteError, check_matrix
from .linear import factorize, kernel_threads_for, resolve_solver, single_threaded_mkl, threads_for
from .linear import threads as _threads

DENSE_LIMIT = 600  # free coordinates up to which a dense eigen-solver is used


def solve_modes(model, k=10, e=None, sigma=None, linear_solver=None, tol=0.0, method="block", threads=None,
                backend=None):
    """The ``k`` lowest elastic modes plus every rigid-body mode the constraints leave free.

    ``e``: configuration for a prestressed analysis (tangent K_t(e)); default e0 (K0).
    ``method``: "block" (block Lanczos on the shift-inverted pencil with the rigid-body modes
    deflated; one factorisation, substitutions in blocks) or "arpack" (scipy's eigsh).
    ``linear_solver``: "pardiso" / "superlu" (``backend``: the former spelling); ``threads``:
    threads of the kernels and the factorisation (default by size).
    Returns a :class:`ancf.results.ModalResult` with mass-normalised shapes (phi^T M phi = I).
    """
    if int(k) != k or k < 1:
        raise InputError(f"k = {k!r}: must be a positive integer number of modes")
    if model.material.rho <= 0:
        raise InputError("modal analysis needs a density: Material(..., rho > 0)")
    if method not in ("block", "arpack"):
        raise InputError(f"method = {method!r}: expected 'block' or 'arpack'")
    backend = resolve_solver(linear_solver or backend)
    with _threads(threads_for(len(model.free_dofs), threads), kernel_threads_for(threads)):
        try:
            return _solve_modes(model, k, e, sigma, backend, tol, method)
        except np.linalg.LinAlgError as exc:  # LAPACK's Cholesky of M, or a dense eigh
            raise SolverError(f"the modal eigenproblem failed ({exc}): the mass matrix is not positive definite or "
                              "the stiffness is out of range; check the densities (rho > 0 everywhere), the "
                              "thickness and the material parameters") from None


def _solve_modes(model, k, e, sigma, backend, tol, method):
    t0 = time.perf_counter()
    e = model.e0 if e is None else np.asarray(e, dtype=float)
    n_rigid = free_rigid_modes(e, model.fixed_dofs)
    free = model.free_dofs
    indptr, indices, _ = model.dofmap.pattern
    red = Reduction(indptr, indices, free, model.n_dof)
    K = check_matrix(red.matrix(model.stiffness_matrix(e)), "the stiffness matrix")
    M = check_matrix(red.matrix(model.mass_matrix()), "the mass matrix")
    n_want = int(k) + n_rigid
    if n_want > len(free):
        raise InputError(f"k = {k}: the model has only {len(free) - n_rigid} elastic modes "
                         f"({len(free)} free coordinates, {n_rigid} rigid-body modes)")
    from ..results import ModalResult
    Rb = _rigid_basis(model, e, free, n_rigid, M) if n_rigid else np.zeros((len(free), 0))
    if len(free) <= DENSE_LIMIT:  # small models: a dense generalized eigh
        lam, V = sla.eigh(K.toarray(), M.toarray(), subset_by_index=[0, n_want - 1])
    elif method == "block":  # elastic modes already M-orthogonal to Rb
        V = np.hstack([Rb, _ritz(K, M, _block_lanczos(K, M, int(k), Rb, sigma, backend, tol))])
    else:
        with single_threaded_mkl():
            lam, V = _shift_invert(K, M, n_want, sigma, backend, tol)
    generic = len(free) <= DENSE_LIMIT or method == "arpack"  # rigid modes mixed into V
    if generic:
        V = _ritz(K, M, V)
    if n_rigid and generic:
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
    if not (np.isfinite(lam).all() and np.isfinite(V).all()):
        raise SolverError("the modal eigenproblem gave non-finite modes: check the densities, the thickness and the "
                          "material parameters")
    shapes = np.zeros((model.n_dof, len(lam)))
    shapes[free] = V
    return ModalResult(model, lam, shapes, n_rigid, e, time.perf_counter() - t0)


def _shifted(K, M, sigma):
    """K - sigma M as sorted CSR; values only when both share one pattern (the usual case:
    then the index arrays are shared, not copied)."""
    if (K.format == M.format == "csr" and K.shape == M.shape and np.array_equal(K.indptr, M.indptr)
            and np.array_equal(K.indices, M.indices)):
        A = sp.csr_matrix((K.data - sigma * M.data, K.indices, K.indptr), shape=K.shape)
        if K.has_sorted_indices:
            return A
    else:
        A = (K - sigma * M).tocsr()
    A.sort_indices()
    return A


def _without_zeros(M):
    """A copy of CSR ``M`` with its stored zeros dropped, built from the kept entries only."""
    keep = M.data != 0
    indptr = np.concatenate([[0], np.cumsum(keep)])[M.indptr]  # kept entries before each row
    return sp.csr_matrix((M.data[keep], M.indices[keep], indptr), shape=M.shape)


def _shift_invert_setup(K, M, sigma, backend):
    """The shift (default: :func:`_default_shift`), the factorised K - sigma M (Cholesky while K
    is positive semi-definite, LDL^T otherwise: a prestressed tangent past a stability limit)
    and M without its stored zeros (the assembled 12 x 12 node blocks are two-thirds zeros)."""
    sigma = _default_shift(K, M) if sigma is None else sigma
    A = _shifted(K, M, sigma)
    what = "the shifted stiffness matrix K - sigma M"
    try:
        lu = factorize(A, backend, definite=True, what=what)
    except NonFiniteError:
        raise
    except SolverError:
        lu = factorize(A, backend, what=what)
    return sigma, lu, _without_zeros(M)


def _default_shift(K, M):
    """A shift well below omega_1^2 but far above round-off of the rigid-body pivots."""
    ratio = K.diagonal() / np.maximum(M.diagonal(), 1e-300)
    return -1e-9 * np.median(ratio)


def _block_lanczos(K, M, k, Rb, sigma=None, backend=None, tol=0.0, block=None, max_blocks=40):
    """The k lowest eigenpairs of K phi = lam M phi orthogonal (in M) to the columns of Rb.

    Block Krylov space of OP = (K - sigma M)^-1 M with full M-reorthogonalisation and
    Rayleigh-Ritz on OP; the substitutions run on whole blocks (one PARDISO call for ``block``
    right-hand sides is several times cheaper per vector than single ones). Converged when every
    wanted Ritz pair has ||OP y - y / (lam - sigma)||_M <= tol' / |lam - sigma| (tol' = max(tol,
    1e-10)); OP y comes for free from the next block's substitutions.
    Returns the Ritz vectors (n, k), M-orthonormal. Shape: Rb (n, r)."""
    n = K.shape[0]
    sigma, lu, M = _shift_invert_setup(K, M, sigma, backend)
    b = block or max(8, min(k + 4, 32))
    tol = max(tol, 1e-10)  # relative residual of OP y = y / (lam - sigma), M-norm

    MRb = M @ Rb

    def deflate(W):
        return W - Rb @ (MRb.T @ W) if Rb.shape[1] else W

    m_max = min(n, k + b * max_blocks)
    cap = [min(m_max, k + 10 * b)]
    Q, MQ, OPQ = (np.empty((n, cap[0]), order="F") for _ in range(3))  # column slices stay contiguous
    m = 0

    def orthonormal(W):
        """W deflated, M-orthogonal to Q[:, :m], M-orthonormal; and M W."""
        for _ in range(2):  # classical Gram-Schmidt, twice
            W = deflate(W)
            W = W - Q[:, :m] @ (MQ[:, :m].T @ W)
        MW = M @ W
        G = W.T @ MW
        lam, U = np.linalg.eigh(0.5 * (G + G.T))
        C = U[:, lam > 1e-12 * lam.max()] / np.sqrt(lam[lam > 1e-12 * lam.max()])
        return W @ C, MW @ C
    try:
        W = lu.solve(np.random.default_rng(12345).standard_normal((n, b)))  # in the range of OP
        res = np.array([np.inf])
        last, last_m, next_check = np.inf, 0, 0
        while m + b <= m_max:
            W, MW = orthonormal(W)
            p = W.shape[1]
            if p == 0:
                break
            if m + p > cap[0]:  # grow the basis storage
                cap[0] = min(m_max, 2 * cap[0])
                Q, MQ, OPQ = (np.asfortranarray(np.hstack([X[:, :m], np.empty((n, cap[0] - m))])) for X in (Q, MQ, OPQ))
            Q[:, m:m + p], MQ[:, m:m + p] = W, MW
            W = lu.solve(MW)  # OP applied to the newest block: the next block
            OPQ[:, m:m + p] = W
            m += p
            if m >= k + b and m >= next_check:
                T = MQ[:, :m].T @ OPQ[:, :m]  # Rayleigh-Ritz on OP (well conditioned, unlike Q^T K Q)
                nu, S = np.linalg.eigh(0.5 * (T + T.T))
                # largest |1 / (lam - sigma)|, as ARPACK's "LM": negative ones are modes below the
                # shift (a prestressed tangent past a stability limit), the lowest of all
                pick = np.argsort(-np.abs(nu), kind="stable")[:k]
                nu, S = nu[pick], S[:, pick]
                Y = Q[:, :m] @ S
                R = deflate(OPQ[:, :m] @ S) - Y * nu  # residual of the (deflated) shift-inverted problem
                res = np.sqrt(np.einsum("ij,ij->j", R, M @ R)) / np.abs(nu)
                if np.all(res <= tol):
                    return Y
                # residuals fall geometrically per block: skip checks that cannot succeed yet
                worst = res.max()
                if np.isfinite(last) and 0 < worst < last:  # convergence speeds up: stay cautious
                    rate = (worst / last) ** (p / (m - last_m))
                    next_check = m + p * max(1, int(0.6 * np.log(tol / worst) / np.log(rate)))
                last, last_m = worst, m
        raise SolverError(f"block Lanczos: {k} modes not converged in a {m}-vector Krylov space "
                          f"(largest relative residual {res.max():.1e}); try method='arpack'")
    finally:
        if hasattr(lu, "free"):
            lu.free()


def _shift_invert(K, M, n_want, sigma, backend, tol):
    sigma, lu, M = _shift_invert_setup(K, M, sigma, backend)
    op = spla.LinearOperator(K.shape, matvec=lu.solve, dtype=float)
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
