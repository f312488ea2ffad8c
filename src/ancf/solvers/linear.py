"""Sparse linear solves behind one interface: ``factorize(A).solve(b)``.

Linear solvers (``linear_solver=``): ``pardiso`` (Intel MKL PARDISO via pypardiso; symmetric
indefinite LDL^T with nested-dissection ordering, the fast default when installed) and
``superlu`` (SciPy's SuperLU with a fill-reducing minimum-degree ordering; always available).
A singular matrix raises :class:`SolverError` instead of returning garbage, and so does a
matrix or right-hand side with NaN or inf entries (:mod:`ancf.solvers.checks`), before it
reaches the solver. Both report the
inertia of the factorised matrix (``negative_pivots``: the number of negative eigenvalues, by
Sylvester's law), which shows limit and bifurcation points of a tangent.

Threads: :func:`threads_for` chooses the threads of PARDISO by problem size (one thread below
:data:`THREADS_MIN_UNKNOWNS` unknowns: on small systems the threads' synchronisation costs more
than they save), :func:`kernel_threads_for` those of the compiled element kernels (all cores,
each kernel falling back to one thread while its calls run faster there, as on a busy machine);
``threads=`` on the solvers, or the environment variable ``ANCF_THREADS``, sets both.
"""
import ctypes
import os
import threading

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import InputError, SolverError
from .checks import check_matrix, check_vector, singular

try:
    from ..kernels.csr_numba import upper_triangle
except ImportError:  # pragma: no cover - depends on the installation
    upper_triangle = None

try:  # optional, see README: MKL PARDISO is ~10x faster than SuperLU on plate matrices
    import pypardiso as _pypardiso
except ImportError:  # pragma: no cover - depends on the installation
    _pypardiso = None

#: systems with fewer unknowns run PARDISO and the element kernels on one thread
#: (``benchmarks/bench_solvers.py`` sweeps the thread count on three model sizes)
THREADS_MIN_UNKNOWNS = 20000


def available_solvers():
    """Names of the linear solvers that can run here, fastest first."""
    return (["pardiso"] if _pypardiso is not None else []) + ["superlu"]


def default_solver():
    return available_solvers()[0]


# the former names, kept for existing callers
available_backends = available_solvers
default_backend = default_solver


def threads_for(n_unknowns, threads=None):
    """PARDISO's threads for a system of ``n_unknowns``: :func:`explicit_threads` if set, else
    1 below :data:`THREADS_MIN_UNKNOWNS` unknowns and all available cores above."""
    n = explicit_threads(threads)
    if n is not None:
        return n
    return 1 if n_unknowns < THREADS_MIN_UNKNOWNS else max_threads()


def kernel_threads_for(threads=None):
    """The element kernels' threads: :func:`explicit_threads` if set, else "auto" (all cores,
    or one where a kernel's calls run faster on one: :class:`ancf.kernels.staged.adaptive`)."""
    n = explicit_threads(threads)
    return "auto" if n is None else n


def explicit_threads(threads=None):
    """The thread count set by the user: ``threads`` if given (a positive int), else that of an
    enclosing :class:`threads` context, else the environment's ``ANCF_THREADS``; else None."""
    if threads is None:
        threads = getattr(_context, "threads", None)
    if threads is None:
        env = os.environ.get("ANCF_THREADS", "").strip()
        if env:
            try:
                threads = int(env)
            except ValueError:
                raise InputError(f"ANCF_THREADS = {env!r}: expected a positive integer") from None
    if threads is not None:
        if int(threads) != threads or threads < 1:
            raise InputError(f"threads = {threads!r}: expected a positive integer")
        return int(threads)
    return None


def max_threads():
    """All threads the compiled kernels may use (numba's NUMBA_NUM_THREADS)."""
    try:
        import numba
        return int(numba.config.NUMBA_NUM_THREADS)
    except ImportError:  # pragma: no cover - depends on the installation
        return os.cpu_count() or 1


_context = threading.local()


class threads:
    """Context: MKL (PARDISO) of this thread on ``n`` threads and the compiled element kernels
    (numba) on ``kernels`` (default ``n``; "auto": all cores, each kernel on the count its
    timings favour, :func:`kernel_threads_for`), clipped to what is available, also for the
    factorisations created inside; restores the previous counts on exit. ``n = None``:
    changes nothing."""

    def __init__(self, n, kernels=None):
        self.n = None if n is None else max(1, min(int(n), max_threads()))
        self.auto = kernels == "auto"
        k = max_threads() if self.auto else (n if kernels is None else kernels)
        self.kernels = None if k is None else max(1, min(int(k), max_threads()))

    @classmethod
    def of(cls, system):
        """The threads of a system (``system.threads``; ``system.kernel_threads`` if it has them)."""
        return cls(system.threads, getattr(system, "kernel_threads", None))

    def __enter__(self):
        if self.n is None:  # nothing to set
            return self
        self._outer = getattr(_context, "threads", None)
        _context.threads = self.n
        self._numba = self._adaptive = None
        try:
            import numba

            from ..kernels.staged import adaptive
            self._numba = numba.get_num_threads()
            numba.set_num_threads(self.kernels)
            self._adaptive = adaptive(self.auto).__enter__()
        except ImportError:  # pragma: no cover - depends on the installation
            pass
        self._mkl = _mkl_local_threads(self.n)
        return self

    def __exit__(self, *exc):
        if self.n is None:
            return False
        _context.threads = self._outer
        if self._numba is not None:
            import numba
            numba.set_num_threads(self._numba)
            self._adaptive.__exit__(*exc)
        if self._mkl is not None:
            _mkl_local_threads(self._mkl)
        return False


def _mkl_set_local():
    """MKL's MKL_Set_Num_Threads_Local, once PARDISO has been loaded (else None)."""
    lib = os.environ.get("PYPARDISO_MKL_RT")
    if _pypardiso is None or not lib:
        return None
    global _MKL_SET
    if _MKL_SET is None:
        _MKL_SET = getattr(ctypes.CDLL(lib), "MKL_Set_Num_Threads_Local", False)
    return _MKL_SET or None


_MKL_SET = None


def _mkl_local_threads(n):
    """Set MKL's thread count of this thread to n (0: back to the global setting); returns
    the previous local setting, or None when MKL is not loaded."""
    f = _mkl_set_local()
    return f(int(n)) if f is not None else None


class Factorization:
    """A factorised sparse symmetric matrix; ``solve(b)`` for one or several right-hand sides.

    ``analysed``: True when this factorisation ran its own symbolic analysis (ordering), False
    when it took over an earlier one; ``negative_pivots``: number of negative eigenvalues of
    the matrix (its inertia, from the signs of the LDL^T pivots), or None where unknown."""

    solver = None
    analysed = True
    negative_pivots = None

    @property
    def backend(self):  # the former name
        return self.solver

    def solve(self, b):
        raise NotImplementedError

    def free(self):
        """Release the factors' memory (a no-op where the garbage collector does it)."""


class SuperLUFactorization(Factorization):
    solver = "superlu"

    def __init__(self, A, saddle=False, what="the stiffness matrix"):
        A = sp.csc_matrix(A)
        if A.shape[0] == 0:
            raise SolverError("empty system: every coordinate is fixed")
        try:
            if saddle:  # zero diagonal blocks: partial pivoting (the inertia is then unknown)
                self._lu = spla.splu(A, permc_spec="COLAMD")
            else:  # symmetric mode: diagonal pivots, so the fill-reducing ordering survives
                self._lu = spla.splu(A, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                                     options={"SymmetricMode": True})
        except RuntimeError as exc:  # "Factor is exactly singular"
            raise singular(what, f"SuperLU: {exc}") from None
        # symmetric permutation and diagonal pivots: P A P^T = L U with U = D L^T, so the signs
        # of U's diagonal are the inertia of A (Sylvester)
        self.negative_pivots = None if saddle else int(np.count_nonzero(self._lu.U.diagonal() < 0))

    def solve(self, b):
        return self._lu.solve(check_vector(np.asarray(b, dtype=float)))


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
    """PARDISO LDL^T (or Cholesky) of the upper triangle. With ``reuse`` (an earlier
    factorisation of a matrix with the same sparsity pattern, e.g. the previous Newton
    iteration) the ordering and symbolic analysis are kept and only the numerical
    factorisation runs (phase 22). ``threads``: MKL threads of every call on this handle
    (PARDISO must keep one thread count for the life of its factors)."""

    solver = "pardiso"

    def __init__(self, A, mtype=-2, spd=False, reuse=None, threads=None, saddle=False,
                 what="the stiffness matrix"):
        A = sp.csr_matrix(A)
        if A.shape[0] == 0:
            raise SolverError("empty system: every coordinate is fixed")
        U = _upper(A) if mtype in (2, -2) else A
        U.sort_indices()
        if not np.diff(U.indptr).all():
            raise singular(what, "a coordinate has no entry at all, an empty row")
        self._A = U
        self.threads = threads_for(U.shape[0], threads)
        if (isinstance(reuse, PardisoFactorization) and reuse._solver is not None and reuse._mtype == mtype
                and reuse.threads == self.threads and reuse._saddle == saddle and reuse._A.shape == U.shape
                and np.array_equal(reuse._A.indptr, U.indptr) and np.array_equal(reuse._A.indices, U.indices)):
            self._solver, reuse._solver = reuse._solver, None  # take over the symbolic analysis
            self._ia, self._ja = reuse._ia, reuse._ja
            phase = 22
            self.analysed = False
        else:
            self._solver = _new_pardiso(mtype, saddle)
            self._ia = U.indptr.astype(np.int32) + 1
            self._ja = U.indices.astype(np.int32) + 1
            phase = 12
            self.analysed = True
        self._mtype = mtype
        self._saddle = saddle
        err = self._call(phase, np.zeros(U.shape[0]))[1]
        if err != 0:
            self.free()
            raise singular(what, f"or indefinite: PARDISO error {err}")
        perturbed = self._solver.get_iparm(14)
        negative = self._solver.get_iparm(23)
        self.negative_pivots = int(negative) if mtype == -2 else 0
        if perturbed > 0 or (spd and negative > 0):
            self.free()
            raise singular(what, f"{perturbed} perturbed and {negative} negative pivot(s) in PARDISO's LDL^T "
                               "factorisation")

    @property
    def reused(self):  # the former name
        return not self.analysed

    def _arguments(self):
        """The ctypes arguments of every PARDISO call on this handle but phase, nrhs, b and x
        (built once: the arrays behind them live as long as the handle)."""
        s = self._solver
        i32 = ctypes.POINTER(ctypes.c_int32)
        f64 = ctypes.POINTER(ctypes.c_double)
        one = ctypes.byref(ctypes.c_int32(1))
        self._args = (s.pt.ctypes.data_as(ctypes.POINTER(s._pt_type[0])), one, one,
                      ctypes.byref(ctypes.c_int32(s.mtype)), ctypes.byref(ctypes.c_int32(self._A.shape[0])),
                      self._A.data.ctypes.data_as(f64), self._ia.ctypes.data_as(i32), self._ja.ctypes.data_as(i32),
                      s.perm.ctypes.data_as(i32), s.iparm.ctypes.data_as(i32), ctypes.byref(ctypes.c_int32(0)))
        self._args_of = s
        return self._args

    def _call(self, phase, b):
        b = np.asfortranarray(np.asarray(b, dtype=float))
        x = np.zeros_like(b)
        s = self._solver
        args = self._args if getattr(self, "_args_of", None) is s else self._arguments()
        pt, maxfct, mnum, mtype, n, a, ia, ja, perm, iparm, msglvl = args
        err = ctypes.c_int32(0)
        f64 = ctypes.POINTER(ctypes.c_double)
        previous = _mkl_local_threads(self.threads)
        try:
            s._mkl_pardiso(pt, maxfct, mnum, mtype, ctypes.byref(ctypes.c_int32(phase)), n, a, ia, ja, perm,
                           ctypes.byref(ctypes.c_int32(1 if b.ndim == 1 else b.shape[1])), iparm, msglvl,
                           b.ctypes.data_as(f64), x.ctypes.data_as(f64), ctypes.byref(err))
        finally:
            if previous is not None:
                _mkl_local_threads(previous)
        return x, err.value

    def solve(self, b):
        """Forward/back substitution with the stored factors (PARDISO phase 33)."""
        if self._solver is None:
            raise SolverError("this factorisation was released (taken over by a newer one)")
        x, err = self._call(33, check_vector(b))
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


class single_threaded_mkl(threads):
    """Context: MKL (PARDISO) and the compiled kernels on one thread in this thread. For many
    substitutions with one factorisation (Lanczos) this measured faster than two threads."""

    def __init__(self):
        super().__init__(1)


def _new_pardiso(mtype, saddle=False):
    """A PARDISO handle with explicit parameters (nested dissection, tiny pivot perturbation
    so that a singular matrix is reported rather than regularised; ``saddle``: symmetric
    weighted matching and scaling, which zero diagonal blocks of saddle-point systems need)."""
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
    if saddle:
        solver.set_iparm(11, 1)
        solver.set_iparm(13, 1)
    return solver


def resolve_solver(linear_solver=None, backend=None):
    """The linear solver's name from ``linear_solver`` or the former ``backend`` spelling
    ("pardiso" / "superlu"); None: the fastest installed."""
    name = linear_solver if linear_solver is not None else backend
    name = name or default_solver()
    if name not in ("pardiso", "superlu"):
        raise InputError(f"linear_solver = {name!r}: expected one of {', '.join(available_solvers())}")
    if name == "pardiso" and _pypardiso is None:
        raise SolverError("linear_solver 'pardiso' needs the pypardiso package: pip install pypardiso")
    return name


def factorize(A, linear_solver=None, spd=False, reuse=None, definite=False, threads=None, saddle=False,
              what="the stiffness matrix"):
    """Factorise a symmetric sparse matrix ``A`` with ``linear_solver`` (default: fastest
    installed).

    ``spd=True`` declares A positive definite, so that a zero or negative pivot (a singular
    matrix, e.g. unconstrained rigid-body motion) raises :class:`SolverError`. ``definite=True``:
    A is positive definite by construction (a mass matrix, K - sigma M with sigma < 0), so a
    Cholesky factorisation is used where the solver has one (PARDISO: ~25 % faster than its
    LDL^T); it raises :class:`SolverError` if A is not. ``reuse``: an earlier factorisation
    whose symbolic analysis may be taken over (same sparsity pattern). ``threads``: see
    :func:`threads_for`. ``saddle=True``: A has zero diagonal entries (constraint rows of a
    saddle-point system), which need pivoting beyond the diagonal. ``what``: the matrix's name in
    the errors (a non-finite entry, checked first: NonFiniteError; a singular matrix).
    """
    name = resolve_solver(linear_solver)
    check_matrix(A, what)
    if name == "pardiso":
        return PardisoFactorization(A, mtype=2 if definite else -2, spd=spd, reuse=reuse, threads=threads,
                                    saddle=saddle, what=what)
    return SuperLUFactorization(A, saddle=saddle, what=what)


def check_residual(A, x, b):
    """Raise SolverError unless ``x`` is finite and solves A x = b to a relative 1e-6."""
    if not np.all(np.isfinite(x)):
        raise SolverError("the linear solve produced non-finite values: the matrix is singular or the loads and "
                          "prescribed values are far too large")
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow: the solution is checked by the caller
        r = np.linalg.norm(A @ x - b)
        nb = np.linalg.norm(b)
    if nb > 0 and r > 1e-6 * nb:
        raise SolverError(f"linear solve inaccurate: relative residual {r / nb:.1e} (near-singular matrix)")
