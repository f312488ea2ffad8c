"""Sparse linear solves behind one interface: ``factorize(A).solve(b)``.

Back ends: ``pardiso`` (Intel MKL PARDISO via pypardiso; symmetric indefinite LDL^T with
nested-dissection ordering, the fast default when installed) and ``superlu`` (SciPy's
SuperLU with a fill-reducing minimum-degree ordering; always available). A singular matrix
raises :class:`SolverError` instead of returning garbage.
"""
import os

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import SolverError

try:
    from ..kernels.csr_numba import upper_triangle
except ImportError:  # pragma: no cover - depends on the installation
    upper_triangle = None

try:  # optional, see README: MKL PARDISO is ~10x faster than SuperLU on plate matrices
    import pypardiso as _pypardiso
except ImportError:  # pragma: no cover - depends on the installation
    _pypardiso = None


def available_backends():
    """Names of the linear-solver back ends that can run here."""
    return (["pardiso"] if _pypardiso is not None else []) + ["superlu"]


def default_backend():
    return available_backends()[0]


class Factorization:
    """A factorised sparse matrix; ``solve(b)`` for one or several right-hand sides."""

    backend = None

    def solve(self, b):
        raise NotImplementedError


class SuperLUFactorization(Factorization):
    backend = "superlu"

    def __init__(self, A):
        try:
            # symmetric mode: diagonal pivots, so the fill-reducing ordering survives
            self._lu = spla.splu(sp.csc_matrix(A), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                                 options={"SymmetricMode": True})
        except RuntimeError as exc:  # "Factor is exactly singular"
            raise SolverError(f"singular matrix ({exc})") from None

    def solve(self, b):
        return self._lu.solve(np.asarray(b, dtype=float))


def _upper(A):
    """Upper triangle of CSR ``A`` (diagonal included): compiled from the rows when available
    (scipy's triu goes through COO and a re-sort, 2-4x slower here)."""
    if upper_triangle is None:
        return sp.triu(A, format="csr")
    if not A.has_sorted_indices:
        A = A.sorted_indices()
    ptr, ind, data = upper_triangle(A.indptr, A.indices, A.data)
    return sp.csr_matrix((data, ind, ptr), shape=A.shape)


class PardisoFactorization(Factorization):
    """PARDISO LDL^T of the upper triangle. With ``reuse`` (an earlier factorisation of a
    matrix with the same sparsity pattern, e.g. the previous Newton iteration) the ordering
    and symbolic analysis are kept and only the numerical factorisation runs (phase 22)."""

    backend = "pardiso"

    def __init__(self, A, mtype=-2, spd=False, reuse=None):
        A = sp.csr_matrix(A)
        if A.shape[0] == 0:
            raise SolverError("empty system: every coordinate is fixed")
        U = _upper(A) if mtype in (2, -2) else A
        U.sort_indices()
        if not np.diff(U.indptr).all():
            raise SolverError("singular matrix: a coordinate has no stiffness at all (empty row)")
        self._A = U
        self.reused = False
        if (isinstance(reuse, PardisoFactorization) and reuse._solver is not None and reuse._mtype == mtype
                and reuse._A.shape == U.shape and np.array_equal(reuse._A.indptr, U.indptr)
                and np.array_equal(reuse._A.indices, U.indices)):
            self._solver, reuse._solver = reuse._solver, None  # take over the symbolic analysis
            self._ia, self._ja = reuse._ia, reuse._ja
            phase = 22
            self.reused = True
        else:
            self._solver = _new_pardiso(mtype)
            self._ia = U.indptr.astype(np.int32) + 1
            self._ja = U.indices.astype(np.int32) + 1
            phase = 12
        self._mtype = mtype
        err = self._call(phase, np.zeros(U.shape[0]))[1]
        if err != 0:
            self.free()
            raise SolverError(f"singular or indefinite matrix (PARDISO error {err})")
        perturbed = self._solver.get_iparm(14)
        negative = self._solver.get_iparm(23)
        if perturbed > 0 or (spd and negative > 0):
            self.free()
            raise SolverError(f"singular matrix: {perturbed} perturbed and {negative} negative pivot(s) "
                              "in PARDISO's LDL^T factorisation")

    def _call(self, phase, b):
        import ctypes
        b = np.asfortranarray(np.asarray(b, dtype=float))
        x = np.zeros_like(b)
        s = self._solver
        err = ctypes.c_int32(0)
        i32 = ctypes.POINTER(ctypes.c_int32)
        f64 = ctypes.POINTER(ctypes.c_double)
        s._mkl_pardiso(s.pt.ctypes.data_as(ctypes.POINTER(s._pt_type[0])), ctypes.byref(ctypes.c_int32(1)),
                       ctypes.byref(ctypes.c_int32(1)), ctypes.byref(ctypes.c_int32(s.mtype)),
                       ctypes.byref(ctypes.c_int32(phase)), ctypes.byref(ctypes.c_int32(self._A.shape[0])),
                       self._A.data.ctypes.data_as(f64), self._ia.ctypes.data_as(i32), self._ja.ctypes.data_as(i32),
                       s.perm.ctypes.data_as(i32), ctypes.byref(ctypes.c_int32(1 if b.ndim == 1 else b.shape[1])),
                       s.iparm.ctypes.data_as(i32), ctypes.byref(ctypes.c_int32(0)), b.ctypes.data_as(f64),
                       x.ctypes.data_as(f64), ctypes.byref(err))
        return x, err.value

    def solve(self, b):
        """Forward/back substitution with the stored factors (PARDISO phase 33)."""
        if self._solver is None:
            raise SolverError("this factorisation was released (taken over by a newer one)")
        x, err = self._call(33, b)
        if err != 0:
            raise SolverError(f"PARDISO solve failed (error {err})")
        return np.ascontiguousarray(x)

    def free(self):
        solver, self._solver = getattr(self, "_solver", None), None
        if solver is not None:
            try:
                solver.free_memory(everything=True)
            except Exception:  # pragma: no cover - best effort at interpreter exit
                pass

    def __del__(self):
        self.free()


class single_threaded_mkl:
    """Context: MKL (PARDISO) on one thread in this thread. For many substitutions with one
    factorisation (Lanczos) this measured faster than two threads; the whole life of the
    factorisation must lie inside, since PARDISO must not change its thread count mid-way."""

    def __enter__(self):
        self._set = None
        lib = os.environ.get("PYPARDISO_MKL_RT")
        if _pypardiso is not None and lib:
            import ctypes
            self._set = getattr(ctypes.CDLL(lib), "MKL_Set_Num_Threads_Local", None)
        self._previous = self._set(1) if self._set is not None else None
        return self

    def __exit__(self, *exc):
        if self._set is not None:
            self._set(self._previous)
        return False


def _new_pardiso(mtype):
    """A PARDISO handle with explicit parameters (nested dissection, tiny pivot perturbation
    so that a singular matrix is reported rather than regularised)."""
    if "PYPARDISO_MKL_RT" not in os.environ:
        # pypardiso's own search globs all of site-packages (~0.3 s); the MKL wheel puts the
        # library in <prefix>/lib, so look there first
        import glob
        import sys
        found = sorted(glob.glob(os.path.join(sys.prefix, "lib", "libmkl_rt.so*")), key=len)
        if found:
            os.environ["PYPARDISO_MKL_RT"] = found[0]
    solver = _pypardiso.PyPardisoSolver(mtype=mtype)
    os.environ.setdefault("PYPARDISO_MKL_RT", solver.libmkl._name)  # remember what it found
    for i, v in ((1, 1), (2, 2), (8, 0), (10, 13), (11, 0), (13, 0), (21, 1)):
        solver.set_iparm(i, v)  # 1-based: user iparm, METIS, auto refinement, eps 1e-13, no scaling
    return solver


def factorize(A, backend=None, spd=False, reuse=None, definite=False):
    """Factorise a symmetric sparse matrix ``A`` with ``backend`` (default: fastest installed).

    ``spd=True`` declares A positive definite, so that a zero or negative pivot (a singular
    matrix, e.g. unconstrained rigid-body motion) raises :class:`SolverError`. ``definite=True``:
    A is positive definite by construction (a mass matrix, K - sigma M with sigma < 0), so a
    Cholesky factorisation is used where the back end has one (PARDISO: ~25 % faster than its
    LDL^T); it raises :class:`SolverError` if A is not. ``reuse``: an earlier factorisation
    whose symbolic analysis may be taken over (same sparsity pattern).
    """
    backend = backend or default_backend()
    if backend == "pardiso":
        if _pypardiso is None:
            raise SolverError("backend 'pardiso' needs the pypardiso package: pip install pypardiso")
        return PardisoFactorization(A, mtype=2 if definite else -2, spd=spd, reuse=reuse)
    if backend == "superlu":
        return SuperLUFactorization(A)
    raise SolverError(f"linear solver backend {backend!r}: expected one of {', '.join(available_backends())}")


def solve(A, b, backend=None, check=True, spd=False):
    """x with A x = b; with ``check`` the relative residual must stay below 1e-6."""
    x = factorize(A, backend, spd=spd).solve(b)
    if check:
        check_residual(A, x, b)
    return x


def check_residual(A, x, b):
    if not np.all(np.isfinite(x)):
        raise SolverError("linear solve produced non-finite values (singular matrix)")
    r = np.linalg.norm(A @ x - b)
    nb = np.linalg.norm(b)
    if nb > 0 and r > 1e-6 * nb:
        raise SolverError(f"linear solve inaccurate: relative residual {r / nb:.1e} (near-singular matrix)")
