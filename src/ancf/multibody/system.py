"""The system contract (:mod:`ancf.solvers.system`) for a mechanism: the plate's free
coordinates plus every body coordinate, bordered by the constraint multipliers.

``linearize(q, terms, border, extra)`` assembles S = [plate part of ``terms`` (the plate's
:class:`~ancf.solvers.system.SerialSystem` on its free coordinates), m M_bodies,
k K_springs] + ``extra`` (the multiplier-weighted constraint Hessian and the dampers, which
the caller weights), then borders it with the constraint Jacobian: [[S, B^T], [B, D]],
factorised as a symmetric saddle point with the symbolic analysis kept (the pattern never
changes).
"""
import numpy as np
import scipy.sparse as sp

from ..errors import SolverError
from ..solvers.checks import check_matrix, check_vector
from ..solvers.linear import Factorization, factorize
from ..solvers.system import SerialSystem, System, Terms

#: saddle-point matrices up to this size are factorised densely (LAPACK dsytrf / dsytrs): for the
#: small systems of most mechanisms a call costs a fraction of a sparse solver's fixed overhead
#: (above it the threaded BLAS of the factorisation competes with the machine's other work)
DENSE_MAX = 200


class Triplets:
    """A sparse matrix as COO triplets (row, col, data) and its shape, without scipy's checks."""

    __slots__ = ("row", "col", "data", "shape")

    def __init__(self, row, col, data, shape):
        self.row, self.col, self.data, self.shape = row, col, data, shape


def triplets(M):
    if isinstance(M, Triplets):
        return M
    C = sp.coo_matrix(M)
    return Triplets(C.row, C.col, C.data, C.shape)


class DenseLDL(Factorization):
    """Bunch-Kaufman LDL^T of a small symmetric (indefinite) matrix by LAPACK; reports its
    inertia and refuses a (numerically) singular matrix like the sparse solvers."""

    solver = "dense"
    analysed = False  # no ordering to analyse

    def __init__(self, A):
        from scipy.linalg import lapack
        A = check_matrix(A.toarray() if sp.issparse(A) else np.asarray(A, dtype=float), "the iteration matrix")
        self._ldu, self._ipiv, info = lapack.dsytrf(A, lower=0, lwork=64 * max(A.shape[0], 1))
        if info < 0:
            raise SolverError(f"dense LDL^T: illegal argument {-info}")
        d = self._pivots()
        scale = max(float(np.abs(np.diag(A)).max()), float(np.abs(A).max()), 1e-300)
        if info > 0 or np.abs(d).min() <= 1e-14 * scale:
            raise SolverError(f"the iteration matrix is singular (dense LDL^T: smallest pivot {np.abs(d).min():.3g} "
                              f"against {scale:.3g}): a direction without stiffness or mass (too few constraints "
                              "or joints, a mechanism) or material values out of range")
        self.negative_pivots = int(np.count_nonzero(d < 0))

    def _pivots(self):
        """Eigenvalues of the 1 x 1 and 2 x 2 blocks of D (upper storage, Fortran pivots)."""
        ldu, ipiv = self._ldu, self._ipiv
        out, k = [], ldu.shape[0] - 1
        while k >= 0:
            if ipiv[k] > 0:
                out.append(ldu[k, k])
                k -= 1
            else:  # a 2 x 2 block: its two eigenvalues
                a, b, c = ldu[k - 1, k - 1], ldu[k - 1, k], ldu[k, k]
                mean, rad = 0.5 * (a + c), np.hypot(0.5 * (a - c), b)
                out.extend((mean - rad, mean + rad))
                k -= 2
        return np.array(out)

    def solve(self, b):
        from scipy.linalg import lapack
        x, info = lapack.dsytrs(self._ldu, self._ipiv, check_vector(np.asarray(b, dtype=float)), lower=0)
        if info != 0:
            raise SolverError(f"dense LDL^T solve failed (info {info})")
        return x


class MechanismSystem(System):
    """The free unknowns of a :class:`~ancf.multibody.mechanism.Mechanism` (``free``: q indices,
    default every coordinate not fixed) on one process; ``linear_solver``, ``threads`` as for
    :class:`~ancf.solvers.system.SerialSystem`."""

    def __init__(self, mechanism, free=None, linear_solver=None, threads=None):
        self.model = mech = mechanism
        self.free = mech.free_dofs if free is None else np.asarray(free, dtype=np.int64)
        n_p = mech.n_plate
        self.plate_free = self.free[self.free < n_p]
        self.body_free = self.free[self.free >= n_p]
        if len(self.body_free) != mech.n_dof - n_p:
            raise SolverError("every rigid-body coordinate must be an unknown")
        self.plate = SerialSystem(mech.plate, free=self.plate_free, linear_solver=linear_solver,
                                  threads=threads if threads is not None else None)
        self.counters = self.plate.counters
        self.threads = self.plate.threads
        self.kernel_threads = self.plate.kernel_threads
        self.linear_solver = self.plate.linear_solver
        self.colmap = np.full(mech.n_dof, -1, dtype=np.int64)
        self.colmap[self.free] = np.arange(len(self.free))
        nb = len(self.body_free)
        Mb = mech.mass_matrix()[n_p:, n_p:].tocoo()
        self._Mb = (Mb.row + len(self.plate_free), Mb.col + len(self.plate_free), Mb.data)
        self._nb = nb
        self._S = None
        self._lu = self._lu_old = self._mass_lu = None
        self._saddle = False
        self._superlu = False  # PARDISO failed on this pattern once: SuperLU from then on
        self._pattern = None  # the assembled pattern and the map of the parts' entries into it
        self._plate_rows = self._plate_ptr = None
        self._diag = np.arange(len(self.free))
        self._linearized = None

    @property
    def n(self):
        return len(self.free)

    @property
    def prefetch(self):
        return self.plate.prefetch

    @prefetch.setter
    def prefetch(self, value):
        self.plate.prefetch = value

    # -- forces -------------------------------------------------------------------------------
    def forces(self, q):
        """Internal forces on all coordinates: the plate's elastic forces and the springs'. [N]"""
        mech = self.model
        F = mech.spring_forces(q) if mech.bound_springs else np.zeros(mech.n_dof)
        F[:mech.n_plate] += self.plate.forces(q[:mech.n_plate])
        return F

    def algorithmic_forces(self, q_a, q_b):
        self.counters.residuals += 1
        return self.model.algorithmic_forces(q_a, q_b)

    def viscous_forces(self, q, v, eta):
        return self.model.viscous_forces(q, v, eta)

    # -- the iteration matrix -------------------------------------------------------------------
    def restrict(self, rows, cols, vals):
        """COO triplets on q indices -> on the unknowns (entries on fixed coordinates dropped)."""
        r, c = self.colmap[rows], self.colmap[cols]
        keep = (r >= 0) & (c >= 0)
        return r[keep], c[keep], vals[keep]

    def _parts(self, q, terms, extra):
        """The COO parts of S on the unknowns, each (rows, cols, values), and the forces."""
        mech = self.model
        n_p = mech.n_plate
        S_p, F_p = self.plate.matrix(q[:n_p], terms)
        if self._plate_rows is None or len(self._plate_rows) != S_p.nnz or self._plate_ptr is not S_p.indptr:
            self._plate_rows = np.repeat(np.arange(S_p.shape[0]), np.diff(S_p.indptr))
            self._plate_ptr = S_p.indptr
        diag = self._diag
        parts = [(self._plate_rows, S_p.indices, S_p.data), (self._Mb[0], self._Mb[1], terms.mass * self._Mb[2]),
                 (diag, diag, np.zeros(self.n))]  # the whole diagonal stored (PARDISO needs it)
        if mech.bound_springs:
            r, c, v = self.restrict(*mech.spring_triplets(q))
            parts.append((r, c, terms.stiffness * v))
        for X in ([] if extra is None else extra if isinstance(extra, list) else [extra]):
            X = triplets(X)
            parts.append((X.row, X.col, X.data))
        F = mech.spring_forces(q) if mech.bound_springs else np.zeros(mech.n_dof)
        F[:n_p] += F_p
        return parts, F

    def _assemble(self, parts, size):
        """CSR (size x size) of the summed parts; the pattern (and the map of every part's entry
        to its place in it) is kept while the parts keep their entries, so a new matrix costs
        one bincount."""
        rows = [p[0] for p in parts]
        cols = [p[1] for p in parts]
        vals = np.concatenate([p[2] for p in parts])
        c = self._pattern
        if c is not None and c[0] == size and c[1] == tuple(len(r) for r in rows) and all(
                np.array_equal(a, b) for a, b in zip(c[2], rows)) and all(np.array_equal(a, b) for a, b in zip(c[3], cols)):
            _, _, _, _, inverse, indptr, indices = c
        else:
            r, cc = np.concatenate(rows).astype(np.int64), np.concatenate(cols).astype(np.int64)
            keys, inverse = np.unique(r * size + cc, return_inverse=True)
            ur = keys // size
            indices = (keys % size).astype(np.int32)
            indptr = np.concatenate([[0], np.cumsum(np.bincount(ur, minlength=size))]).astype(np.int32)
            self._pattern = (size, tuple(len(x) for x in rows), [x.copy() for x in rows], [x.copy() for x in cols],
                             inverse, indptr, indices)
        data = np.bincount(inverse, weights=vals, minlength=len(indices))
        S = sp.csr_matrix((data, indices, indptr), shape=(size, size))
        S.has_sorted_indices = True
        return S

    def matrix(self, q, terms=Terms(), extra=None):
        """S on the unknowns (CSR) and the internal forces at q; ``extra``: a sparse matrix or
        :class:`Triplets` (or a list of them) on the unknowns, added to S."""
        parts, F = self._parts(q, terms, extra)
        return self._assemble(parts, self.n), F

    def linearize(self, q, terms=Terms(), border=None, extra=None):
        """F and the iteration matrix [[S + extra, B^T], [B, D]] (see the module docstring);
        ``border.B`` may be a sparse matrix or :class:`Triplets`."""
        parts, F = self._parts(q, terms, extra)
        size = self.n
        if border is not None:
            n, m = self.n, border.n
            B = triplets(border.B)
            dm = np.arange(n, n + m)
            parts += [(B.row + n, B.col, B.data), (B.col, B.row + n, B.data), (dm, dm, np.zeros(m))]
            if border.D is not None:
                D = triplets(border.D)
                parts.append((D.row + n, D.col + n, D.data))
            size = n + m
        self._S = self._assemble(parts, size)
        self._saddle = border is not None
        if self._lu is not None:
            self._lu_old = self._lu
        self._lu = None
        self._linearized = (np.array(q, dtype=float), terms)
        return F

    def factorize(self):
        if self._S is None:
            raise SolverError("no iteration matrix: call linearize first")
        if self._S.shape[0] <= DENSE_MAX:  # small: LAPACK's LDL^T has far less overhead per call
            lu = DenseLDL(self._S)
        elif self._superlu:
            lu = factorize(self._S, "superlu", saddle=self._saddle)
        else:
            try:
                lu = factorize(self._S, self.linear_solver, reuse=self._lu_old, threads=self.threads,
                               saddle=self._saddle)
            except SolverError:
                if self.linear_solver != "pardiso" or not self._saddle:
                    raise
                lu = factorize(self._S, "superlu", saddle=True)  # see factorize_saddle
                self._superlu = True
        self._lu, self._lu_old = lu, None
        self.counters.factorizations += 1
        self.counters.analyses += int(lu.analysed)
        return lu

    def solve(self, rhs):
        lu = self._lu if self._lu is not None else self.factorize()
        self.counters.solves += 1
        return lu.solve(rhs)

    def solve_mass(self, rhs):
        """M x = rhs on the unknowns (a body with a planar mass distribution has a singular
        block: use the constrained solve of the integrators instead)."""
        if self._mass_lu is None:
            mech = self.model
            M = with_diagonal(mech.mass_matrix()[self.free][:, self.free])
            self._mass_lu = factorize(M, self.linear_solver, threads=self.threads, what="the mass matrix")
            self.counters.factorizations += 1
            self.counters.analyses += 1
        self.counters.solves += 1
        return self._mass_lu.solve(rhs)

    def release(self):
        self._linearized = None
        self._S = None
        if self._lu is not None:
            self._lu_old = self._lu
        self._lu = None

    @property
    def negative_pivots(self):
        return None if self._lu is None else self._lu.negative_pivots

    @property
    def has_factorization(self):
        return self._lu is not None


def with_diagonal(A):
    """CSR ``A`` with every diagonal entry stored (zeros included): PARDISO reads a symmetric
    matrix's structure from its upper triangle and needs the whole diagonal in it."""
    A = sp.coo_matrix(A)
    n = A.shape[0]
    out = sp.csr_matrix((np.concatenate([A.data, np.zeros(n)]),
                         (np.concatenate([A.row, np.arange(n)]), np.concatenate([A.col, np.arange(n)]))), shape=A.shape)
    out.sort_indices()
    return out


def saddle_matrix(A, G):
    """[[A, G^T], [G, 0]] (CSR, the whole diagonal stored)."""
    m = G.shape[0]
    Z = sp.csr_matrix((m, m))
    return with_diagonal(sp.bmat([[sp.csr_matrix(A), sp.csr_matrix(G).T], [sp.csr_matrix(G), Z]], format="csr"))


def factorize_saddle(A, linear_solver=None, threads=None):
    """Factorise a saddle-point matrix; where PARDISO's static pivoting perturbs a pivot (it
    can, for bodies with a planar mass distribution: zero mass on one axis vector, held only
    by constraint rows), SuperLU's partial pivoting (slower, robust) takes over; a matrix that
    is singular for both raises :class:`SolverError`."""
    try:
        return factorize(A, linear_solver, saddle=True, threads=threads)
    except SolverError:
        from ..solvers.linear import resolve_solver
        if resolve_solver(linear_solver) != "pardiso":
            raise
        return factorize(A, "superlu", saddle=True)
