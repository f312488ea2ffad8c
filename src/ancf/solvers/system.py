"""The system contract: a model's equations on its free unknowns, linearised about a state.

Every solver (static Newton, time integrators, later path following and buckling) talks to
the model through a :class:`System`: the serial one here (CSR matrices, a direct
factorisation) and the distributed one of :mod:`ancf.petsc` (element partition over MPI,
KSP solves) implement the same methods:

- ``forces(e)``: the elastic forces F_e(e) (n_dof,) [N] (with ``prefetch`` set, the tangent at
  e is evaluated in the same kernel call and kept for a ``linearize(e)`` that follows);
- ``linearize(e, terms, border=None)``: F_e(e), and the iteration matrix
  S = k K_t(e) - l K_L(e) + m M + k0 K_0 on the free coordinates (:class:`Terms` holds
  k, l, m, k0; K_t the elastic tangent, K_L the load stiffness of configuration-dependent
  loads, M the mass, K_0 the tangent at e0), optionally bordered by extra unknowns
  (``border``: Lagrange multipliers, see :class:`Border`);
- ``solve(rhs)``: S x = rhs, factorising S on the first solve after ``linearize`` with the
  symbolic analysis (ordering) of the previous factorisation reused;
- ``solve_mass(rhs)``: M_ff x = rhs (explicit time integration), M factorised once;
- ``linearized``: (e, terms) of the held iteration matrix, which a checkpoint stores so that a
  resumed run rebuilds exactly the same factorisation;
- ``counters``: :class:`Counters` of force evaluations, matrix assemblies, factorisations,
  symbolic analyses, solves, Newton iterations, steps and step cuts.

The Newton iteration (:mod:`ancf.solvers.newton`) and the problems it solves (static
equilibrium, one implicit time step) only combine these calls; nothing here imports the
distributed back end.
"""
from dataclasses import asdict, dataclass, fields

import numpy as np
import scipy.sparse as sp

from ..constraints import Reduction
from ..errors import InputError, SolverError
from .checks import check_state
from .linear import factorize, kernel_threads_for, resolve_solver, threads_for


@dataclass
class Counters:
    """Work done by a solver (each result carries a copy)."""

    residuals: int = 0  # force (residual) evaluations without a tangent
    assemblies: int = 0  # iteration-matrix assemblies (the tangent, with its forces)
    factorizations: int = 0  # numerical factorisations
    analyses: int = 0  # symbolic analyses (orderings); every other factorisation reuses one
    solves: int = 0  # substitutions with a factorisation (or Krylov solves)
    iterations: int = 0  # Newton corrections
    steps: int = 0  # accepted load or time steps
    cutbacks: int = 0  # step halvings after a failed step

    def as_dict(self):
        return asdict(self)

    def copy(self):
        return Counters(**asdict(self))

    def __sub__(self, other):
        return Counters(**{f.name: getattr(self, f.name) - getattr(other, f.name) for f in fields(self)})

    def __str__(self):
        return ", ".join(f"{v} {k}" for k, v in asdict(self).items() if v)


@dataclass(frozen=True)
class Terms:
    """Coefficients of the iteration matrix S = stiffness K_t(e) - load K_L(e) + mass M
    + initial K_0: statics (1, lambda, 0, 0); a generalized-alpha step
    ((1 - a_f) beta h^2 + Kelvin-Voigt, (1 - a_f) beta h^2, (1 - a_m) + Rayleigh, Rayleigh)."""

    stiffness: float = 1.0
    load: float = 1.0
    mass: float = 0.0
    initial: float = 0.0

    def as_array(self):
        return np.array([self.stiffness, self.load, self.mass, self.initial], dtype=float)

    @classmethod
    def from_array(cls, a):
        return cls(*(float(x) for x in np.asarray(a, dtype=float)))


@dataclass
class Border:
    """Extra unknowns y (e.g. Lagrange multipliers) and equations appended to the free
    coordinates: the iteration matrix becomes [[S, B^T], [B, D]] (symmetric, indefinite for
    constraints) and ``solve`` takes and returns vectors [x_free, y].

    ``B``: (n_extra, n_free) sparse, the linearised extra equations with respect to the free
    coordinates (a constraint Jacobian, scaled as the caller's residual is); ``D``: (n_extra,
    n_extra) sparse or None (zero). Keep the pattern of B fixed to keep the symbolic analysis."""

    B: object
    D: object = None

    @property
    def n(self):
        return self.B.shape[0]


class System:
    """The contract; see the module docstring. Subclasses: :class:`SerialSystem`,
    :class:`ancf.petsc.DistributedSystem`."""

    model = None
    free = None
    counters = None
    threads = None  # threads of the element kernels and the factorisation (None: as they are)
    #: ``forces(e)`` evaluates the tangent at e together with the forces, for a ``linearize(e)``
    #: expected next (Newton sets it where the next iteration needs a tangent; a system that
    #: cannot profit ignores it)
    prefetch = False

    # -- what every system provides ----------------------------------------------------
    def forces(self, e):
        """Elastic forces F_e(e) (n_dof,) on every process. [N]"""
        raise NotImplementedError

    def linearize(self, e, terms=Terms(), border=None):
        """F_e(e), and the iteration matrix of ``terms`` at e, held for the next solves."""
        raise NotImplementedError

    def solve(self, rhs):
        """x with S x = rhs on the free unknowns (full vectors on every process)."""
        raise NotImplementedError

    def solve_mass(self, rhs):
        """x with M_ff x = rhs (M factorised once, Cholesky where the solver has it)."""
        raise NotImplementedError

    @property
    def linearized(self):
        """(e, terms) of the held iteration matrix, or None."""
        return self._linearized

    _linearized = None

    def release(self):
        """Forget the held iteration matrix and its factorisation."""
        self._linearized = None

    @property
    def negative_pivots(self):
        """Negative eigenvalues of the last factorised iteration matrix, or None if unknown."""
        return None

    # -- model quantities every system evaluates the same way ---------------------------
    def algorithmic_forces(self, e_a, e_b):
        """Discrete gradient of the strain energy between e_a and e_b (full vector). [N]"""
        self.counters.residuals += 1
        return self.model.algorithmic_forces(e_a, e_b)

    def viscous_forces(self, e, v, eta):
        """Kelvin-Voigt material damping forces (full vector). [N]"""
        return self.model.viscous_forces(e, v, eta)


class SerialSystem(System):
    """The free-coordinate system of a model on one process: CSR matrices on the model's fixed
    pattern, PARDISO or SuperLU factorisations with the symbolic analysis reused.

    ``free``: the unknown coordinates (default the model's free ones; a time integration adds
    the prescribed ones to the fixed); ``linear_solver``: "pardiso" / "superlu" (default the
    fastest installed); ``threads``: threads of the factorisation and the element kernels
    (default: the factorisation's by size, :func:`ancf.solvers.linear.threads_for`; the
    kernels' by their timings, :func:`ancf.solvers.linear.kernel_threads_for`)."""

    def __init__(self, model, free=None, linear_solver=None, threads=None):
        self.model = model
        self.linear_solver = resolve_solver(linear_solver)
        self.free = model.free_dofs if free is None else np.asarray(free, dtype=np.int64)
        self.threads = threads_for(len(self.free), threads)
        self.kernel_threads = kernel_threads_for(threads)
        self.counters = Counters()
        indptr, indices, _ = model.dofmap.pattern
        self._keys = None  # sorted global keys row n + col of the pattern (load stiffness positions)
        self.red = Reduction(indptr, indices, self.free, model.n_dof)
        self._S = None  # held iteration matrix (free x free, or bordered)
        self._saddle = False  # bordered: zero diagonal entries
        self._lu = None  # its factorisation, once made
        self._lu_old = None  # the last factorisation, whose symbolic analysis the next one reuses
        self._mass_lu = None
        self._K0 = None
        self._linearized = None
        self._state = None  # (e, F_e, K_t or None) of the last evaluated state
        self.prefetch = False  # forces(e) evaluates the tangent too (set by Newton "full")

    # -- matrices ------------------------------------------------------------------------
    @property
    def M(self):
        """The model's mass matrix (all coordinates, CSR on the assembled pattern). [kg]"""
        return self.model.mass_matrix()

    @property
    def K0(self):
        """The tangent at e0 (all coordinates), assembled once. [N/m]"""
        if self._K0 is None:
            self._K0 = self.model.stiffness_matrix()
            self.counters.assemblies += 1
        return self._K0

    def _load_positions(self, rows, cols):
        """Positions in the pattern's data of the entries (rows, cols), or None if any lies
        outside the pattern."""
        indptr, indices, _ = self.model.dofmap.pattern
        n = self.model.n_dof
        if self._keys is None:
            r = np.repeat(np.arange(n, dtype=np.int64), np.diff(indptr))
            self._keys = r * n + indices
        key = np.asarray(rows, dtype=np.int64) * n + np.asarray(cols, dtype=np.int64)
        pos = np.searchsorted(self._keys, key)
        ok = (pos < len(self._keys))
        ok[ok] &= self._keys[pos[ok]] == key[ok]
        return pos if ok.all() else None

    def _internal(self, e, tangent):
        """F_e(e) and (with ``tangent``) K_t(e), each state evaluated once: the last state's
        forces and tangent are kept, so a residual and the tangent at the same e (a Newton
        iterate, the start of the next load step) cost one kernel call."""
        c = self._state
        if c is not None and (c[2] is not None or not tangent) and np.array_equal(c[0], e):
            return c[1].copy(), c[2]
        F, K, _ = self.model.internal(e, tangent=tangent)
        if tangent:
            self.counters.assemblies += 1
        else:
            self.counters.residuals += 1
        self._state = (np.array(e, dtype=float), F.copy(), K)
        return F, K

    def matrix(self, e, terms=Terms()):
        """The iteration matrix of ``terms`` at e on the free coordinates (CSR), and F_e(e)."""
        model = self.model
        F, K = self._internal(e, True)
        data = K.data * terms.stiffness if terms.stiffness != 1.0 else K.data.copy()
        if terms.mass:
            data += terms.mass * self.M.data
        if terms.initial:
            data += terms.initial * self.K0.data
        S = sp.csr_matrix((data, K.indices, K.indptr), shape=K.shape)
        if terms.load and model.dependent_loads:
            Kl = model.load_stiffness(e, terms.load).tocoo()
            pos = self._load_positions(Kl.row, Kl.col)
            if pos is not None:  # the usual case: inside the pattern, which stays fixed
                np.subtract.at(data, pos, Kl.data)
            else:
                S = (S - Kl).tocsr()
                S.sort_indices()
                return S[self.free][:, self.free], F
        return self.red.matrix(S), F

    # -- the contract ----------------------------------------------------------------------
    def forces(self, e):
        return self._internal(e, self.prefetch)[0]

    def linearize(self, e, terms=Terms(), border=None):
        S, F = self.matrix(e, terms)
        if border is not None:
            m = border.n
            D = sp.csr_matrix((np.zeros(m), (np.arange(m), np.arange(m))), shape=(m, m))  # stored diagonal
            if border.D is not None:
                D = D + sp.csr_matrix(border.D)
            B = sp.csr_matrix(border.B)
            S = sp.bmat([[S, B.T], [B, D]], format="csr")
            S.sort_indices()
        self._S = S
        self._saddle = border is not None
        self._release_lu()
        self._linearized = (np.array(e, dtype=float), terms)
        return F

    def _release_lu(self):
        if self._lu is not None:
            self._lu_old = self._lu  # kept for its symbolic analysis
        self._lu = None

    def factorize(self):
        """Factorise the held iteration matrix (done by the first ``solve`` otherwise)."""
        if self._S is None:
            raise SolverError("no iteration matrix: call linearize first")
        lu = factorize(self._S, self.linear_solver, reuse=self._lu_old, threads=self.threads, saddle=self._saddle,
                       what=self._what())
        self._lu, self._lu_old = lu, None
        self.counters.factorizations += 1
        self.counters.analyses += int(lu.analysed)
        return lu

    def _what(self):
        """The held iteration matrix's name in errors."""
        terms = self._linearized[1] if self._linearized is not None else Terms()
        what = "the iteration matrix (tangent stiffness and mass)" if terms.mass else "the tangent stiffness matrix"
        return what + (" with its constraint rows" if self._saddle else "")

    @property
    def has_factorization(self):
        return self._lu is not None

    def solve(self, rhs):
        lu = self._lu if self._lu is not None else self.factorize()
        self.counters.solves += 1
        return lu.solve(rhs)

    def solve_mass(self, rhs):
        if self._mass_lu is None:
            self._mass_lu = factorize(self.red.matrix(self.M), self.linear_solver, definite=True,
                                      threads=self.threads, what="the mass matrix")
            self.counters.factorizations += 1
            self.counters.analyses += 1
        self.counters.solves += 1
        return self._mass_lu.solve(rhs)

    def release(self):
        self._linearized = None
        self._S = None
        self._release_lu()

    @property
    def negative_pivots(self):
        return None if self._lu is None else self._lu.negative_pivots

    def solve_linear(self):
        """u of K0 u = F (prescribed coordinates at their values). Shape: (n_dof,)."""
        from .linear import check_residual
        model = self.model
        fixed, values = prescribed_values(model, 1.0)
        u = np.zeros(model.n_dof)
        u[fixed] = values - model.e0[fixed]
        F, K, _ = model.internal(model.e0, tangent=True)
        self.counters.assemblies += 1
        rhs = model.external_forces(model.e0) - K @ u - F
        Kf = self.red.matrix(K)
        lu = factorize(Kf, self.linear_solver, spd=True, threads=self.threads)
        self.counters.factorizations += 1
        self.counters.analyses += 1
        self.counters.solves += 1
        u[self.free] = lu.solve(rhs[self.free])
        check_state(model, u, "the linear solution", stresses=False)  # an overflow: name the loads
        check_residual(Kf, u[self.free], rhs[self.free])
        return u


def prescribed_values(model, lam):
    """The fixed coordinates and their values at load factor ``lam`` (moved linearly from e0)."""
    fixed = model.fixed_dofs
    return fixed, model.e0[fixed] + lam * (model.fixed_values - model.e0[fixed])


def check_positive_int(name, value):
    if int(value) != value or value < 1:
        raise InputError(f"{name} = {value!r}: must be a positive integer")
    return int(value)
