"""The model: mesh + material + element variant + constraints + loads (Eq. 17, 19, 21-22)."""
import numpy as np
import scipy.sparse as sp

from . import loads as _loads
from .assembly import BLOCK, DofMap, element_blocks
from .constraints import NAMES, coordinate_offsets, node_dofs, symmetry_coordinates
from .elements import ElementSet, get_element
from .errors import ConstraintError, InputError, LoadError
from .materials import MaterialMap
from .mesh import Mesh, model_bytes
from .mesh import check_memory as check_memory_of


def _rule(name, order):
    """A Gauss rule (n_xi, n_eta, n_zeta) of positive integers, or InputError naming it."""
    try:
        rule = tuple(int(n) for n in order)
        ok = len(rule) == 3 and all(r == n and r >= 1 for r, n in zip(rule, order))
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise InputError(f"{name} = {order!r}: expected three positive integers (n_xi, n_eta, n_zeta)")
    return rule


#: a prescribed coordinate may move at most this many plate sizes (gradients: this much)
MAX_PRESCRIBED_CHANGE = 1e6


class Model:
    """A plate model ready to solve.

    ``mesh``: :class:`ancf.mesh.Mesh`; ``material``: a law (``ancf.Material``, ...), one law per
    element, or ``ancf.Regions``; ``element``: the name of a registered variant ("P48",
    "P48ps", ...). ``order`` is the Gauss rule (n_xi, n_eta, n_zeta) for the elastic forces and
    the tangent (n_zeta inside each ply of a laminate), ``mass_order`` the one for the mass
    matrix and body loads (default: the same 4 x 4 x 2, exact for a flat rectangle).
    A model whose serial solution needs more memory than the machine has (estimated by
    :func:`ancf.mesh.model_bytes`) raises MeshError before anything large is built;
    ``check_memory=False`` skips the check (e.g. for the PETSc back end, where each process
    holds only its share).
    """

    def __init__(self, mesh, material, element="P48", order=(4, 4, 2), mass_order=None, check_memory=True):
        if not isinstance(mesh, Mesh):
            raise InputError(f"mesh: expected an ancf.Mesh (from ancf.rectangle, ancf.quad_mesh, ...), "
                             f"got {type(mesh).__name__}")
        self.mesh = mesh
        self.materials = MaterialMap.of(material, mesh)
        self.element = get_element(element)
        self.order = _rule("order", order)
        self.mass_order = self.order if mass_order is None else _rule("mass_order", mass_order)
        if check_memory:
            n_points = max(int(np.prod(self.order)), int(np.prod(self.mass_order)))
            check_memory_of(model_bytes(mesh.n_nodes, mesh.n_elements, n_points),
                            f"a model of {mesh.n_elements} elements ({mesh.n_dof} coordinates)")
        self._set = self._mass_set = None  # built when first needed
        self.dofmap = DofMap(mesh)
        for law in self.materials.laws:
            self.element.law(law)  # a law the variant cannot use fails here, before any solve
        if mesh.n_elements <= BLOCK:  # small models: bind the elements now (checks geometry, plies)
            self._set = ElementSet(self.element, mesh, self.materials, self.order)
        self.e0 = mesh.e0.reshape(-1).copy()
        self._fixed = {}  # global index -> prescribed value
        self._F_const = np.zeros(mesh.n_dof)
        self.gravity_force = np.zeros(mesh.n_dof)  # the part of _F_const due to gravity (potential)
        self._dependent_loads = []
        self._load_log = []
        self._M = None
        self.g = np.zeros(3)  # the acceleration of add_gravity [m/s^2] (it also acts on rigid bodies)
        self.multibody = None  # rigid bodies, joints, springs: ancf.multibody.Multibody, made by add_body & co.

    # -- the bound elements (large: built on first use; the PETSc back end binds only its share)
    @property
    def material(self):
        """The material law of every element, or the :class:`ancf.materials.MaterialMap` when
        elements differ (its ``rho`` is the smallest density used)."""
        return self.materials.laws[self.materials.index[0]] if self.materials.uniform else self.materials

    @property
    def element_set(self):
        """:class:`ancf.elements.ElementSet` of every element with the force/tangent rule."""
        if self._set is None:
            self._set = ElementSet(self.element, self.mesh, self.materials, self.order)
        return self._set

    @property
    def mass_set(self):
        """The element set of the mass/body-load rule (the same object when the rules agree)."""
        if self.mass_order == self.order:
            return self.element_set
        if self._mass_set is None:
            self._mass_set = ElementSet(self.element, self.mesh, self.materials, self.mass_order)
        return self._mass_set

    def element_set_of(self, idx, mass=False):
        """A new element set of the elements ``idx`` (force rule, or the mass rule)."""
        idx = np.asarray(idx)
        return ElementSet(self.element, self.mesh.subset(idx), self.materials.subset(idx),
                          self.mass_order if mass else self.order)

    @property
    def tables(self):
        """:class:`ancf.basis.Tables` of the force/tangent rule for every element."""
        return self.element_set.tables

    @property
    def mass_tables(self):
        """Tables of the mass/body-load rule (the same object when the rules agree)."""
        return self.mass_set.tables

    @property
    def D(self):
        """The 6 x 6 Voigt matrix of a model whose every point has the same linear law (S = D E,
        local frame) [Pa]; else an InputError (see ``element_set.laws``)."""
        D = self.element_set.laws.single
        if D is None:
            raise InputError("model.D: the law differs between points (several materials, plies or a nonlinear "
                             "law); use model.element_set.laws.reference_stiffness()")
        return D

    def mass_set_blocks(self):
        """(element indices, ElementSet) of the mass/body-load rule in blocks of <= BLOCK elements;
        the whole model's set when it exists already (so large models never hold them all)."""
        built = self._set if self.mass_order == self.order else self._mass_set
        if built is not None or self.mesh.n_elements <= BLOCK:
            yield np.arange(self.mesh.n_elements), self.mass_set
            return
        for idx in element_blocks(np.arange(self.mesh.n_elements)):
            yield idx, self.element_set_of(idx, mass=True)

    def mass_table_blocks(self):
        """(element indices, Tables) of the mass/body-load rule in blocks of <= BLOCK elements."""
        for idx, s in self.mass_set_blocks():
            yield idx, s.tables

    # -- description ---------------------------------------------------------------
    @property
    def n_dof(self):
        return self.mesh.n_dof

    def __repr__(self):
        return (f"Model({self.element.name}, {self.mesh.n_elements} elements, {self.n_dof} coordinates "
                f"({len(self._fixed)} fixed), {self.material!r}, loads: {', '.join(self._load_log) or 'none'})")

    # -- constraints ---------------------------------------------------------------
    def fix(self, nodes, names="all", values=None):
        """Fix coordinates ``names`` (e.g. ["r3", "ry3"], or groups "r", "rz", "all") of
        ``nodes`` at their initial values, or at ``values`` (one per node and name, or a scalar
        broadcast): prescribed coordinates, reached gradually over the load steps."""
        dofs = node_dofs(nodes, names, self.mesh.n_nodes)
        if values is None:
            vals = self.e0[dofs]
        else:
            vals = np.broadcast_to(np.asarray(values, dtype=float), (len(np.atleast_1d(nodes)),
                                   len(coordinate_offsets(names)))).ravel()
            if not np.all(np.isfinite(vals)):
                raise ConstraintError("fix: prescribed values must be finite")
            change = float(np.abs(vals - self.e0[dofs]).max(initial=0.0))
            limit = MAX_PRESCRIBED_CHANGE * max(float(np.ptp(self.mesh.nodes, axis=0).max()), 1.0)
            if change > limit:
                raise ConstraintError(f"fix: a prescribed value {change:.3g} away from its initial value is more "
                                      f"than {MAX_PRESCRIBED_CHANGE:.0e} times the plate's size (or, for a "
                                      "gradient, than 1e6): check the values")
        self._prescribe(dofs, vals)
        return self

    def _prescribe(self, dofs, vals):
        """Coordinates ``dofs`` fixed at ``vals``; refused when one is already fixed elsewhere."""
        for d, v in zip(np.asarray(dofs).tolist(), np.asarray(vals, dtype=float).tolist()):
            old = self._fixed.get(d)
            if old is not None and old != v:
                raise ConstraintError(f"coordinate {d} ({NAMES[d % 12]} of node {d // 12}) is fixed twice "
                                      f"with different values ({old} and {v})")
        for d, v in zip(np.asarray(dofs).tolist(), np.asarray(vals, dtype=float).tolist()):
            self._fixed[d] = v

    def fix_symmetry(self, nodes, normal):
        """A symmetry plane through ``nodes`` with ``normal`` along x, y or z: fixes the
        coordinates the mirror image keeps (the position across the plane; of each gradient
        along the normal its two other components, of each gradient in the plane its component
        across it), whatever the nodal frames, at their initial values
        (:func:`ancf.constraints.symmetry_coordinates`, which refuses oblique cases)."""
        dofs = symmetry_coordinates(self.e0.reshape(-1, 12), nodes, normal)
        self._prescribe(dofs, self.e0[dofs])
        return self

    @property
    def fixed_dofs(self):
        return np.array(sorted(self._fixed), dtype=np.int64)

    @property
    def fixed_values(self):
        return np.array([self._fixed[d] for d in sorted(self._fixed)], dtype=float)

    @property
    def free_dofs(self):
        mask = np.ones(self.n_dof, dtype=bool)
        mask[self.fixed_dofs] = False
        return np.flatnonzero(mask)

    # -- loads ---------------------------------------------------------------------
    def add_body_force(self, b):
        """Uniform body force b [N/m^3] (Eq. 19)."""
        self._F_const += _loads.body_force(self, b)
        self._load_log.append("body force")
        return self

    def add_gravity(self, g=(0.0, 0.0, -9.81)):
        """Gravity: body force rho g [N/m^3] with the density of every point (plies, regions), g
        in m/s^2: F = int rho S^T g dV."""
        g = _loads._vector3("gravity g", g)
        self.g = self.g + g
        Fg = np.zeros(self.n_dof)
        for idx, s in self.mass_set_blocks():
            t = s.tables
            f = np.einsum("eqk,eq,c->ekc", t.S, t.dV * s.laws.rho, g)
            Fg += np.bincount(self.dofmap.dofs[idx].ravel(), weights=f.ravel(), minlength=self.n_dof)
        self._F_const += Fg
        self.gravity_force += Fg
        self._load_log.append("gravity")
        return self

    def add_pressure(self, q):
        """Dead uniform pressure q [N/m^2] on the mid-surface along the reference normal."""
        self._F_const += _loads.pressure(self, q)
        self._load_log.append("pressure")
        return self

    def add_edge_load(self, nodes, force_per_length):
        """Dead line load [N/m] along the element edges between the selected ``nodes``."""
        self._F_const += _loads.edge_load(self, nodes, force_per_length)
        self._load_log.append("edge load")
        return self

    def add_point_force(self, node, force):
        """Point force [N] at a node."""
        self._F_const += _loads.point_force(self, node, force)
        self._load_log.append("point force")
        return self

    def add_end_moment(self, nodes, M, axis):
        """Conservative end moment M [N m] about ``axis`` on the section through ``nodes``."""
        self._dependent_loads.append(_loads.EndMoment(self, nodes, M, axis))
        self._load_log.append("end moment")
        return self

    def add_load_vector(self, F):
        """A constant generalized force vector (n_dof,) [N]."""
        F = np.asarray(F, dtype=float)
        if F.shape != (self.n_dof,) or not np.all(np.isfinite(F)):
            raise LoadError(f"load vector: expected {self.n_dof} finite numbers")
        self._F_const += F
        self._load_log.append("load vector")
        return self

    @property
    def constant_load(self):
        return self._F_const

    @property
    def dependent_loads(self):
        return self._dependent_loads

    def external_forces(self, e=None, factor=1.0):
        """F_ext at configuration e (constant loads plus configuration-dependent ones). [N]"""
        e = self.e0 if e is None else e
        F = self._F_const.copy()
        for load in self._dependent_loads:
            F += load.force(e)
        return factor * F

    def load_stiffness(self, e, factor=1.0):
        """d F_ext / de (CSR) of the configuration-dependent loads, or None."""
        if not self._dependent_loads:
            return None
        parts = [load.stiffness(e) for load in self._dependent_loads]
        rows, cols, vals = (np.concatenate(p) for p in zip(*parts))
        return sp.csr_matrix((factor * vals, (rows, cols)), shape=(self.n_dof, self.n_dof))

    # -- element quantities ----------------------------------------------------------
    def _check_e(self, e):
        e = self.e0 if e is None else np.asarray(e, dtype=float)
        if e.shape != (self.n_dof,):
            raise InputError(f"e: expected shape ({self.n_dof},), got {e.shape}")
        return e

    def internal(self, e=None, tangent=True):
        """Elastic forces F_e(e) [N], tangent K_t = dF_e/de (CSR) [N/m] and strain energy [J]."""
        e = self._check_e(e)
        f, K, W = self.element_set.response(self.dofmap.gather(e), tangent)
        F = self.dofmap.scatter_vector(f)
        return F, (self.dofmap.scatter_matrix(K) if tangent else None), float(W.sum())

    def algorithmic_forces(self, e_a, e_b):
        """Discrete gradient of the strain energy between e_a and e_b:
        F = int (dE/de at the midpoint)^T S_d dV with S_d . (E_b - E_a) = psi(E_b) - psi(E_a) at
        every point, so that F . (e_b - e_a) = W(e_b) - W(e_a) for strains quadratic in e (Green
        strain and interpolations of it) and any law; with condensed enhanced strains exactly for
        linear laws (energy-momentum time stepping; docs/materials.md). [N]"""
        f = self.element_set.algorithmic_forces(self.dofmap.gather(e_a), self.dofmap.gather(e_b))
        return self.dofmap.scatter_vector(f)

    def viscous_forces(self, e, v, eta):
        """Kelvin-Voigt material damping S_v = eta D_0 dE/dt (D_0 the reference stiffness of each
        point): int dE^T S_v dV. [N]"""
        f = self.element_set.viscous_forces(self.dofmap.gather(e), self.dofmap.gather(v))
        return eta * self.dofmap.scatter_vector(f)

    def elastic_forces(self, e=None):
        """F_e(e) = int S : dE/de dV (Eq. 21). Shape: (n_dof,) [N]."""
        return self.internal(e, tangent=False)[0]

    def stiffness_matrix(self, e=None):
        """Exact tangent stiffness K_t = dF_e/de at e (default e0) as CSR. [N/m]"""
        return self.internal(e, tangent=True)[1]

    def strain_energy(self, e=None):
        """W_int = int psi(E) dV. [J]"""
        return self.internal(e, tangent=False)[2]

    def mass_matrix(self):
        """Constant consistent mass matrix M = int rho S_m^T S_m dV (Eq. 17), CSR. [kg]"""
        if self._M is None:
            self._M = self.dofmap.block_matrix(self.mass_set.mass())
        return self._M

    def strains_and_stresses(self, e=None, linear=False):
        """Green strain E and 2nd Piola-Kirchhoff stress S at the quadrature points (``linear``:
        the linearised E_lin = dE/de|_e0 . (e - e0) and S = D_0 E_lin of a linear analysis). (e, q, 6)"""
        e = self._check_e(e)
        return self.element_set.stresses(self.dofmap.gather(e), linear=linear)

    # -- solvers -------------------------------------------------------------------
    def system(self, assembly="serial", linear_solver=None, threads=None, free=None, petsc=None):
        """The :class:`~ancf.solvers.system.System` every solver assembles and solves with.

        ``assembly``: "serial" (one process, CSR matrices) or "petsc" (distributed by element
        partition under mpirun, :class:`ancf.petsc.DistributedSystem`); ``linear_solver``:
        "pardiso" / "superlu" (serial; default the fastest installed); ``threads``: threads of
        the element kernels and the factorisation (serial; default by problem size);
        ``free``: the unknown coordinates (default the free ones); ``petsc``: options of the
        distributed system, e.g. {"solver": "gamg", "rtol": 1e-8}."""
        if assembly == "petsc":
            if linear_solver is not None:
                raise InputError(f"linear_solver = {linear_solver!r}: the PETSc assembly solves with PETSc "
                                 "(choose with petsc={'solver': 'mumps' | 'gamg'})")
            from .petsc import DistributedSystem  # optional: imported only when asked for
            return DistributedSystem(self, free=free, **(petsc or {}))
        if assembly not in (None, "serial"):
            raise InputError(f"assembly = {assembly!r}: expected 'serial' or 'petsc'")
        if petsc:
            raise InputError("petsc options given without assembly='petsc'")
        from .solvers.system import SerialSystem
        return SerialSystem(self, free=free, linear_solver=linear_solver, threads=threads)

    def solve_static(self, steps=1, linear=False, *, assembly="serial", linear_solver=None, threads=None,
                     petsc=None, backend=None, **options):
        """Nonlinear static equilibrium F_e(e) = F_ext by Newton-Raphson with ``steps`` load
        steps (``linear=True``: K0 u = F); see :func:`ancf.solvers.static.solve_static` for the
        options (tolerances, ``newton``, ``progress``, ``callback``, ``raise_on_failure``).
        ``assembly``, ``linear_solver``, ``threads``, ``petsc``: see :meth:`system`;
        ``backend``: the former spelling of both ("pardiso", "superlu" or "petsc"), deprecated.
        Returns a :class:`ancf.results.StaticResult`."""
        from .solvers.static import solve_static
        assembly, linear_solver = split_backend(backend, assembly, linear_solver)
        if self.multibody:
            return self._mechanism_solver("static", assembly, petsc)(
                self.mechanism(), steps=steps, linear=linear, linear_solver=linear_solver, threads=threads, **options)
        system = options.pop("system", None) or self.system(assembly, linear_solver, threads, petsc=petsc)
        return solve_static(self, steps=steps, linear=linear, system=system, **options)

    def solve_path(self, control="arc-length", *, assembly="serial", linear_solver=None, threads=None,
                   petsc=None, **options):
        """Trace the equilibrium path F_e(e) = lambda F_ext(e) through limit points (snap-through,
        snap-back): ``control`` "arc-length" (Crisfield's cylindrical or spherical constraint),
        "displacement" (``node``, ``coordinate`` and a target ``displacement``) or "load"; stops
        at a target ``load_factor`` (default 1) or ``displacement``. See
        :func:`ancf.solvers.path.solve_path` for the options. Returns a
        :class:`ancf.results.PathResult` (load factors, states, negative pivots per state,
        counters, ``plot()``)."""
        from .solvers.path import solve_path
        system = options.pop("system", None) or self.system(assembly, linear_solver, threads, petsc=petsc)
        return solve_path(self, control=control, system=system, **options)

    def solve_buckling(self, k=4, e=None, *, linear_solver=None, threads=None, **options):
        """Linearised buckling (K_0 + lambda K_sigma) phi = 0 about the reference or a
        prestressed state ``e`` (an array, or a static or path result): the ``k`` lowest
        positive load factors, ascending, and their mode shapes. See
        :mod:`ancf.solvers.buckling` for the K_sigma used. Returns a
        :class:`ancf.results.BucklingResult`."""
        from .solvers.buckling import solve_buckling
        return solve_buckling(self, k=k, e=e, linear_solver=linear_solver, threads=threads, **options)

    def solve_modes(self, k=10, e=None, *, assembly="serial", linear_solver=None, backend=None, **options):
        """The k lowest elastic modes (plus free rigid-body modes) of K phi = omega^2 M phi,
        optionally about a prestressed configuration e (serial assembly only); "petsc"
        assembly: SLEPc on the distributed matrices. Returns :class:`ancf.results.ModalResult`."""
        assembly, linear_solver = split_backend(backend, assembly, linear_solver)
        if self.multibody:
            return self._mechanism_solver("modal", assembly)(self.mechanism(), k=k, e=e, linear_solver=linear_solver,
                                                              **options)
        if assembly == "petsc":  # SLEPc on the distributed matrices (mpirun), optional
            from .errors import SolverError
            if e is not None:
                raise SolverError("the PETSc assembly computes modes about the initial configuration only")
            if options:
                raise InputError(f"options {sorted(options)} do not apply to the PETSc modes")
            from .petsc import solve_modes_petsc
            return solve_modes_petsc(self, k)
        if assembly not in (None, "serial"):
            raise InputError(f"assembly = {assembly!r}: expected 'serial' or 'petsc'")
        from .solvers.modal import solve_modes
        return solve_modes(self, k=k, e=e, linear_solver=linear_solver, **options)

    def integrate(self, t_end, dt, method="generalized-alpha", *, assembly="serial", linear_solver=None,
                  threads=None, petsc=None, backend=None, **options):
        """Time integration of M e'' + F_e(e) = F_ext (Eq. 22); see
        :func:`ancf.solvers.dynamic.integrate` for the options and
        :mod:`ancf.solvers.integrators` for the methods (classes). ``assembly``,
        ``linear_solver``, ``threads``, ``petsc``: see :meth:`system` (``backend``: the former
        spelling). Returns a :class:`ancf.results.TimeHistory`."""
        from .solvers.dynamic import integrate
        assembly, linear_solver = split_backend(backend, assembly, linear_solver)
        if self.multibody:
            return self._mechanism_solver("dynamic", assembly, petsc)(
                self.mechanism(), t_end, dt, method=method, linear_solver=linear_solver, threads=threads, **options)
        system = options.pop("system", None)
        if system is None and assembly == "petsc":
            from .solvers.integrators import Dynamics
            free = Dynamics(self, prescribed=options.get("prescribed")).free
            system = self.system("petsc", free=free, petsc=petsc)
        return integrate(self, t_end, dt, method=method, linear_solver=linear_solver, threads=threads,
                         system=system, **options)

    # -- rigid bodies, joints, drivers, springs (ancf.multibody) ---------------------------------
    def _multibody_spec(self):
        if self.multibody is None:
            from .multibody.mechanism import Multibody
            self.multibody = Multibody(self)
        return self.multibody

    def add_body(self, body):
        """Add an :class:`ancf.RigidBody` (natural coordinates; gravity of :meth:`add_gravity`
        acts on it). Returns the body."""
        return self._multibody_spec().add_body(body)

    def add_joint(self, kind, a, b, point=None, axis=None, name=None):
        """A joint ``kind`` ("fixed", "spherical", "revolute", "prismatic", "cylindrical",
        "universal") between ``a`` and ``b``: each ``ancf.GROUND``, a rigid body of this model or
        a plate node index; at ``point`` (default the plate node's position, else the body's
        centre of mass) with ``axis`` (hinge / slide direction; universal: the two cross axes).
        Returns the :class:`ancf.multibody.joints.Joint` (for drivers and reactions)."""
        return self._multibody_spec().add_joint(kind, a, b, point, axis, name)

    def add_driver(self, joint, angle=None, angular_velocity=None, translation=None):
        """Drive ``joint``: its angle [rad] (revolute, cylindrical), angular velocity [rad/s]
        or translation [m] (prismatic, cylindrical) as a function of time t [s]. Returns the joint."""
        return self._multibody_spec().add_driver(joint, angle, angular_velocity, translation)

    def add_spring(self, kind, a, b, stiffness, damping=0.0, point_a=None, point_b=None, length=None, axis=None,
                   angle=0.0, name=None):
        """A spring-damper ("translational": k [N/m], c [N s/m] between two points, rest
        ``length`` default the initial distance; "rotational": k [N m/rad], c [N m s/rad] about
        ``axis``, rest ``angle``) between ``a`` and ``b`` (ground, body or plate node).
        Returns the :class:`ancf.multibody.springs.Spring`."""
        return self._multibody_spec().add_spring(kind, a, b, stiffness, damping, point_a, point_b, length, axis,
                                                 angle, name)

    def add_fold(self, nodes_a, nodes_b, kind="fixed"):
        """Joints ``kind`` (default "fixed": a rigid fold) between the coincident nodes of two
        selections (the edges of two plate parts, see :func:`ancf.join_meshes`). Returns the joints."""
        from .multibody.parts import coincident_pairs
        return [self.add_joint(kind, i, j) for i, j in coincident_pairs(self.mesh, nodes_a, nodes_b)]

    def mechanism(self):
        """The :class:`ancf.multibody.mechanism.Mechanism` of the bodies, joints and springs on
        q = [plate coordinates, 12 per body] (built afresh: it reflects the model as it is)."""
        from .multibody.mechanism import Mechanism
        if not self.multibody:
            raise InputError("the model has no rigid bodies, joints or springs")
        return Mechanism(self)

    def _mechanism_solver(self, kind, assembly, petsc=None):
        if assembly not in (None, "serial") or petsc:
            from .errors import SolverError
            raise SolverError("models with rigid bodies, joints or springs run on the serial assembly only")
        if kind == "static":
            from .multibody.static import solve_static
            return solve_static
        if kind == "modal":
            from .multibody.modal import solve_modes
            return solve_modes
        from .multibody.dynamic import integrate
        return integrate


def split_backend(backend, assembly="serial", linear_solver=None):
    """Map the former ``backend`` ("pardiso", "superlu": a linear solver; "petsc": the
    distributed assembly) onto (assembly, linear_solver); deprecated, kept working."""
    if backend is None:
        return assembly or "serial", linear_solver
    import warnings
    warnings.warn("backend= is deprecated: use linear_solver='pardiso' | 'superlu' or assembly='petsc'",
                  DeprecationWarning, stacklevel=3)
    if backend == "petsc":
        if assembly not in (None, "serial", "petsc"):
            raise InputError(f"backend = 'petsc' contradicts assembly = {assembly!r}")
        return "petsc", linear_solver
    if backend in ("pardiso", "superlu"):
        if linear_solver not in (None, backend):
            raise InputError(f"backend = {backend!r} contradicts linear_solver = {linear_solver!r}")
        return assembly or "serial", backend
    raise InputError(f"backend = {backend!r}: expected 'pardiso', 'superlu' (linear solvers) or 'petsc' "
                     "(distributed assembly)")
