"""Optional PETSc back end: distributed assembly by element partition and KSP solves over MPI.

``mpirun -n P python3 -m ancf.cli.main run CASE.toml --backend petsc`` (or
``model.solve_static(..., assembly="petsc")``, ``model.integrate(..., assembly="petsc")``):
every rank evaluates the element kernel for its share of the elements only and adds it into a
distributed PETSc matrix and vector of the free coordinates; the linear systems are solved by
KSP (a direct MUMPS factorisation when PETSc has it, else CG with GAMG).
:class:`DistributedSystem` implements the solvers' system contract
(:mod:`ancf.solvers.system`), so the Newton iteration, the load stepping and the implicit time
integrators are the serial ones. Modes: SLEPc shift-invert on the distributed K0 and M
(``solve_modes(k, assembly="petsc")``). Import this module only explicitly: it needs petsc4py
and mpi4py, and slepc4py for modes (Debian: ``apt-get install python3-petsc4py python3-mpi4py
python3-slepc4py``, with PETSC_DIR / SLEPC_DIR exported). This module imports the solvers'
contract; the solvers never import it.
"""
import numpy as np

try:
    from mpi4py import MPI
    from petsc4py import PETSc
except ImportError as exc:  # pragma: no cover - depends on the installation
    raise ImportError("the PETSc back end needs petsc4py and mpi4py "
                      "(Debian: apt-get install python3-petsc4py python3-mpi4py)") from exc

from .assembly import DofMap, element_blocks, node_pairs
from .constraints import Reduction
from .errors import InputError, SolverError
from .solvers.checks import check_matrix, check_vector
from .solvers.system import Counters, System, Terms, prescribed_values


def rank():
    return MPI.COMM_WORLD.Get_rank()


def size():
    return MPI.COMM_WORLD.Get_size()


class DistributedSystem(System):
    """The free-coordinate system of a model, assembled in parallel by element partition.

    Each rank binds its own elements only (tables, variant data, materials), in blocks of
    ``ancf.assembly.BLOCK`` (kept when the rank has at most ``keep_tables`` elements, else rebuilt
    block by block at every assembly, so memory stays bounded for millions of coordinates), and
    the matrix rows of a contiguous share of the free coordinates, preallocated exactly.
    Vectors in and out of the contract's methods are full (n_dof or n_free) on every rank."""

    def __init__(self, model, solver="auto", rtol=1e-12, keep_tables=65536, free=None):
        """``solver``: "auto" (MUMPS Cholesky when PETSc has it, else CG + GAMG), "mumps", "gamg";
        ``rtol``: relative residual of the CG iteration; ``free``: the unknown coordinates
        (default the model's free ones)."""
        if solver not in ("auto", "mumps", "gamg"):
            raise InputError(f"petsc solver = {solver!r}: expected 'auto', 'mumps' or 'gamg'")
        comm = MPI.COMM_WORLD
        self.model = model
        self.counters = Counters()
        self._linearized = None
        self._fresh = False  # the matrix changed since the last solve: KSP refactorises
        self._M = self._K0 = self._mass_ksp = None
        mesh = model.mesh
        self.chunk = np.array_split(np.arange(mesh.n_elements), comm.Get_size())[comm.Get_rank()]
        self.blocks = element_blocks(self.chunk)
        self._tables = {} if len(self.chunk) <= keep_tables else None
        self._plans = {}  # block -> its CSR pattern and free-coordinate restriction (kept with the tables)
        free = model.free_dofs if free is None else np.asarray(free, dtype=np.int64)
        self.free = free
        self.index = -np.ones(model.n_dof, dtype=np.int32)  # global coordinate -> free index, -1 fixed
        self.index[free] = np.arange(len(free), dtype=np.int32)
        n = len(free)
        lo, hi = _ownership(n)
        self._layout = ((hi - lo, n), _preallocation(model, self.index, lo, hi, free))
        self.A = self.new_matrix()
        self.b, self.x = self.A.createVecs()
        self.ksp = PETSc.KSP().create(PETSc.COMM_WORLD)
        self.ksp.setOperators(self.A)
        pc = self.ksp.getPC()
        use_mumps = solver in ("auto", "mumps") and PETSc.Sys.hasExternalPackage("mumps")
        if use_mumps:
            self.ksp.setType("preonly")
            pc.setType("cholesky")
            pc.setFactorSolverType("mumps")
            self.solver = "mumps"
        else:
            self.ksp.setType("cg")
            pc.setType("gamg")
            self.ksp.setTolerances(rtol=rtol, atol=0.0, max_it=20000)
            self.solver = "cg+gamg"
            self._near_null_space(lo, hi)
        self.ksp.setFromOptions()

    def new_matrix(self):
        """An empty distributed matrix on the free coordinates, preallocated exactly."""
        rows, nnz = self._layout
        A = PETSc.Mat().createAIJ((rows, rows), nnz=nnz, comm=PETSc.COMM_WORLD)
        A.setOption(PETSc.Mat.Option.NEW_NONZERO_ALLOCATION_ERR, False)
        A.setUp()
        return A

    def _near_null_space(self, lo, hi):
        """The six rigid-body motions (on the free coordinates) as GAMG's near-null space: the
        coarse spaces then carry them, which a plate's stiffness barely resists."""
        from .constraints import rigid_body_modes
        R = rigid_body_modes(self.model.e0)[self.free]
        R, _ = np.linalg.qr(R)
        vecs = []
        for i in range(R.shape[1]):
            v = self.A.createVecRight()
            v.setArray(R[lo:hi, i])
            vecs.append(v)
        self.A.setNearNullSpace(PETSc.NullSpace().create(vectors=vecs, comm=PETSc.COMM_WORLD))

    def block_sets(self):
        """(block number, element indices, ElementSet) of this rank's elements: each rank binds
        its own elements (tables, variant data and the material at every point)."""
        model = self.model
        for i, idx in enumerate(self.blocks):
            if self._tables is not None and i in self._tables:
                s = self._tables[i]
            else:
                s = model.element_set_of(idx)
                if self._tables is not None:
                    self._tables[i] = s
            yield i, idx, s

    def add_block(self, A, i, idx, K_el=None, K16=None):
        """Add block i's element matrices (e, 48, 48), or K16 (e, 16, 16) acting as K16 (x) I_3:
        summed into the block's own fixed CSR pattern and inserted row by row in one call
        (instead of one call per element); fixed coordinates map to -1, which PETSc ignores."""
        plan = self._plans.get(i)
        if plan is None:
            dm = DofMap(self.model.mesh.subset(idx))
            indptr, indices, _ = dm.pattern
            rows = np.flatnonzero(np.diff(indptr))  # the block's rows only
            ip = np.append(indptr[rows], indptr[-1]).astype(PETSc.IntType)
            plan = (dm, ip, self.index[indices].astype(PETSc.IntType), self.index[rows].astype(PETSc.IntType))
            if self._tables is not None:
                self._plans[i] = plan
        dm, ip, cols, rows = plan
        K = dm.scatter_matrix(K_el) if K16 is None else dm.block_matrix(K16)
        A.setValuesIJV(ip, cols, K.data, addv=PETSc.InsertMode.ADD_VALUES, rowmap=rows)

    def _element_forces(self, e, tangent, scale=1.0, A=None):
        """This rank's elements: F_e summed over all ranks (full vector); with ``tangent`` the
        element tangents times ``scale`` added into A."""
        model = self.model
        e = np.asarray(e)
        F_local = np.zeros(model.n_dof)
        for i, idx, s in self.block_sets():
            dofs = model.dofmap.dofs[idx]
            f, K, _ = s.response(e[dofs].reshape(-1, 16, 3), tangent)
            if tangent:
                check_matrix(K, "the tangent stiffness matrix")  # no NaN reaches MUMPS or GAMG
                if scale != 1.0:
                    K *= scale
                self.add_block(A, i, idx, K)
            F_local += np.bincount(dofs.ravel(), weights=f.ravel(), minlength=model.n_dof)
            del K
        F = np.empty_like(F_local)
        MPI.COMM_WORLD.Allreduce(F_local, F, op=MPI.SUM)
        return F

    def forces(self, e):
        """Elastic forces F_e(e), evaluated by element partition, full on every rank. [N]"""
        self.counters.residuals += 1
        return self._element_forces(e, False)

    def algorithmic_forces(self, e_a, e_b):
        """Discrete gradient of the strain energy (full vector), by element partition. [N]"""
        model = self.model
        e_a, e_b = np.asarray(e_a), np.asarray(e_b)
        self.counters.residuals += 1
        F_local = np.zeros(model.n_dof)
        for _, idx, s in self.block_sets():
            dofs = model.dofmap.dofs[idx]
            f = s.algorithmic_forces(e_a[dofs].reshape(-1, 16, 3), e_b[dofs].reshape(-1, 16, 3))
            F_local += np.bincount(dofs.ravel(), weights=np.asarray(f).ravel(), minlength=model.n_dof)
        F = np.empty_like(F_local)
        MPI.COMM_WORLD.Allreduce(F_local, F, op=MPI.SUM)
        return F

    def _assembled(self, A):
        A.assemblyBegin()
        A.assemblyEnd()
        return A

    def linearize(self, e, terms=Terms(), border=None):
        """Full internal force vector F_e(e) (on every rank) and the distributed iteration matrix
        stiffness K_t(e) - load K_L(e) + mass M + initial K_0 on the free coordinates."""
        if isinstance(terms, (int, float)):  # the former signature linearize(e, lam)
            terms = Terms(load=float(terms))
        if border is not None:
            raise SolverError("the distributed system does not take extra unknowns (Lagrange multipliers) yet")
        model = self.model
        e = np.asarray(e)
        if terms.mass:
            self.mass_matrix()
        if terms.initial:
            self.initial_matrix()
        A = self.A
        A.zeroEntries()
        F = self._element_forces(e, True, terms.stiffness, A)
        if MPI.COMM_WORLD.Get_rank() == 0 and terms.load:
            Kl = model.load_stiffness(e, terms.load)
            if Kl is not None:
                Kl = Kl.tocoo()
                for r, c, v in zip(self.index[Kl.row], self.index[Kl.col], -Kl.data):
                    if r >= 0 and c >= 0:
                        A.setValue(int(r), int(c), v, addv=PETSc.InsertMode.ADD_VALUES)
        self._assembled(A)
        if terms.mass:
            A.axpy(terms.mass, self._M, structure=PETSc.Mat.Structure.SUBSET_NONZERO_PATTERN)
        if terms.initial:
            A.axpy(terms.initial, self._K0, structure=PETSc.Mat.Structure.SUBSET_NONZERO_PATTERN)
        self.counters.assemblies += 1
        self._linearized = (e.copy(), terms)
        self._fresh = True
        return F

    def mass_matrix(self):
        """The distributed mass matrix of the free coordinates, assembled once."""
        if self._M is None:
            self._M = _assemble_mass(self)
        return self._M

    def initial_matrix(self):
        """The distributed tangent at e0 on the free coordinates, assembled once."""
        if self._K0 is None:
            K0 = self.new_matrix()
            self._element_forces(self.model.e0, True, 1.0, K0)
            self._K0 = self._assembled(K0)
            self.counters.assemblies += 1
        return self._K0

    def _ksp_solve(self, ksp, rhs_free):
        lo, hi = self.b.getOwnershipRange()
        self.b.setArray(check_vector(np.asarray(rhs_free))[lo:hi])
        ksp.solve(self.b, self.x)
        if ksp.getConvergedReason() < 0:
            raise SolverError(f"PETSc KSP ({self.solver}) did not converge: reason {ksp.getConvergedReason()}")
        self.counters.solves += 1
        parts = MPI.COMM_WORLD.allgather(self.x.getArray().copy())
        return np.concatenate(parts)

    def solve(self, rhs_free):
        """x with S x = rhs (rhs given in full on every rank); x returned in full on every rank."""
        if self._fresh:  # a new matrix: KSP sets up (MUMPS factorises) again
            self.ksp.setOperators(self.A)
            self.counters.factorizations += 1
            self._fresh = False
        return self._ksp_solve(self.ksp, rhs_free)

    def solve_mass(self, rhs_free):
        """x with M_ff x = rhs (MUMPS Cholesky, or CG with Jacobi; set up once)."""
        if self._mass_ksp is None:
            ksp = PETSc.KSP().create(PETSc.COMM_WORLD)
            ksp.setOperators(self.mass_matrix())
            if self.solver == "mumps":
                ksp.setType("preonly")
                ksp.getPC().setType("cholesky")
                ksp.getPC().setFactorSolverType("mumps")
            else:
                ksp.setType("cg")
                ksp.getPC().setType("jacobi")
                ksp.setTolerances(rtol=1e-14, atol=0.0, max_it=10000)
            self._mass_ksp = ksp
            self.counters.factorizations += 1
        return self._ksp_solve(self._mass_ksp, rhs_free)

    def release(self):
        self._linearized = None

    def solve_linear(self):
        """u of K0 u = F with every fixed coordinate at its initial value. Shape: (n_dof,)."""
        model = self.model
        fixed, values = prescribed_values(model, 1.0)
        if np.any(values != model.e0[fixed]):
            raise SolverError("the PETSc assembly solves linear problems with fixed coordinates at their initial "
                              "values only; use the Newton solver (linear=False) for prescribed values")
        self.linearize(model.e0, Terms(load=0.0))
        u = np.zeros(model.n_dof)
        u[self.free] = self.solve(model.external_forces(model.e0)[self.free])
        return u


def _ownership(n):
    """Contiguous share [lo, hi) of n rows for this rank (PETSc's default split)."""
    size, r = MPI.COMM_WORLD.Get_size(), MPI.COMM_WORLD.Get_rank()
    lo = r * (n // size) + min(r, n % size)
    return lo, lo + n // size + (r < n % size)


def _preallocation(model, index, lo, hi, free):
    """Exact nonzeros per local row in the diagonal block (columns lo..hi) and outside it,
    from the node adjacency (every node couples to every coordinate of its neighbours)."""
    n_nodes = model.mesh.n_nodes
    pairs = node_pairs(model.mesh.elements, n_nodes)
    ni, nj = pairs // n_nodes, pairs % n_nodes
    idx = index.reshape(n_nodes, 12)
    n_free = (idx >= 0).sum(axis=1)
    n_local = ((idx >= lo) & (idx < hi)).sum(axis=1)
    d_node = np.bincount(ni, weights=n_local[nj], minlength=n_nodes).astype(np.int32)
    t_node = np.bincount(ni, weights=n_free[nj], minlength=n_nodes).astype(np.int32)
    rows = np.arange(lo, hi)
    node_of_row = free[rows] // 12
    d = d_node[node_of_row]
    return d, t_node[node_of_row] - d


def _assemble_mass(dist):
    """Distributed consistent mass matrix of the free coordinates (Eq. 17), element partition."""
    model = dist.model
    M = dist.new_matrix()
    for i, idx, s in dist.block_sets():
        if model.mass_order != model.order:  # the mass rule differs from the force rule
            s = model.element_set_of(idx, mass=True)
        dist.add_block(M, i, idx, K16=s.mass())
    M.assemblyBegin()
    M.assemblyEnd()
    return M


def solve_modes_petsc(model, k=10):
    """The k lowest elastic modes by SLEPc (Krylov-Schur, shift-invert with MUMPS) on the
    distributed K0 and M; rigid-body modes (free models) are deflated from the exact rigid
    motions and reported as in the serial solver. Every rank returns the same ModalResult."""
    try:
        from slepc4py import SLEPc
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise ImportError("PETSc modes need slepc4py (Debian: apt-get install python3-slepc4py)") from exc
    import time as _time

    from .constraints import free_rigid_modes
    from .results import ModalResult
    from .solvers.modal import _rigid_basis
    t0 = _time.perf_counter()
    dist = DistributedSystem(model)
    dist.linearize(model.e0, Terms(load=0.0))
    K = dist.A
    M = _assemble_mass(dist)
    free = dist.free
    n_rigid = free_rigid_modes(model.e0, model.fixed_dofs)
    eps = SLEPc.EPS().create(PETSc.COMM_WORLD)
    eps.setOperators(K, M)
    eps.setProblemType(SLEPc.EPS.ProblemType.GHEP)
    diag_k, diag_m = K.getDiagonal(), M.getDiagonal()
    ratio = diag_k.getArray() / np.maximum(diag_m.getArray(), 1e-300)
    allr = np.concatenate(MPI.COMM_WORLD.allgather(ratio))
    sigma = -1e-9 * np.median(allr)
    eps.setTarget(sigma)
    eps.setWhichEigenpairs(SLEPc.EPS.Which.TARGET_MAGNITUDE)
    st = eps.getST()
    st.setType("sinvert")
    ksp = st.getKSP()
    ksp.setType("preonly")
    pc = ksp.getPC()
    pc.setType("cholesky")
    if PETSc.Sys.hasExternalPackage("mumps"):
        pc.setFactorSolverType("mumps")
    ip, ind, _ = model.dofmap.pattern
    Mf = Reduction(ip, ind, free, model.n_dof).matrix(model.mass_matrix())  # for the normalisation
    rigid = None
    if n_rigid:
        rigid = _rigid_basis(model, model.e0, free, n_rigid, Mf)  # (n_free, n_rigid), M-orthonormal
        lo, hi = K.getOwnershipRange()
        space = []
        for i in range(n_rigid):
            v = K.createVecRight()
            v.setArray(rigid[lo:hi, i])
            space.append(v)
        eps.setDeflationSpace(space)
    eps.setDimensions(int(k))
    eps.setTolerances(1e-12, 500)
    eps.setFromOptions()
    eps.solve()
    nconv = eps.getConverged()
    if nconv < k:
        raise SolverError(f"SLEPc converged {nconv} of {k} modes")
    vr = K.createVecRight()
    lams, vecs = [], []
    for i in range(int(k)):
        lam = eps.getEigenpair(i, vr)
        lams.append(lam.real)
        vecs.append(np.concatenate(MPI.COMM_WORLD.allgather(vr.getArray().copy())))
    order = np.argsort(lams)
    lam = np.array(lams)[order]
    V = np.array(vecs).T[:, order]
    V /= np.sqrt(np.einsum("ij,ij->j", V, Mf @ V))  # phi^T M phi = 1
    if n_rigid:
        V = np.hstack([rigid, V])
        lam = np.concatenate([np.zeros(n_rigid), lam])
    shapes = np.zeros((model.n_dof, V.shape[1]))
    shapes[free] = V
    return ModalResult(model, lam, shapes, n_rigid, model.e0, _time.perf_counter() - t0)
