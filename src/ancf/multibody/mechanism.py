"""A plate model with rigid bodies, joints, drivers and springs, on one coordinate vector.

:class:`Multibody` is what :class:`ancf.Model` carries once ``add_body``, ``add_joint``,
``add_driver`` or ``add_spring`` is called (the plate-only model carries nothing and runs
as before). :class:`Mechanism` is built from it when a solver starts: the coordinates
q = [e (the plate, Eq. 2), q_1, ..., q_nb (12 natural coordinates per body)], the constant
block-diagonal mass matrix, the loads, the springs and the :class:`ConstraintSet` of the
body normalisations and the joints. It offers the model interface the solvers use
(``n_dof``, ``e0``, ``mass_matrix``, ``gravity_force``, ``internal``, ...), so the
integrators of :mod:`ancf.solvers.integrators` run on it unchanged apart from the
constraint hooks (:mod:`ancf.multibody.integrators`).
"""
import numpy as np
import scipy.sparse as sp

from ..errors import ConstraintError, InputError
from .bodies import GROUND, RigidBody, vector3
from .constraints import ConstraintSet
from .forms import Side, describe
from .joints import Driver, Joint, body_block, check_driver, joint_block
from .springs import BoundSpring, Spring


class Multibody:
    """The bodies, joints (with their drivers) and springs added to a plate model."""

    def __init__(self, model):
        self.model = model
        self.bodies, self.joints, self.springs = [], [], []

    def __bool__(self):
        return bool(self.bodies or self.joints or self.springs)

    # -- building ----------------------------------------------------------------------------
    def add_body(self, body):
        if not isinstance(body, RigidBody):
            raise InputError(f"add_body: expected an ancf.RigidBody, got {type(body).__name__}")
        if any(b is body for b in self.bodies):
            raise InputError(f"add_body: {body!r} is in the model already")
        self.bodies.append(body)
        return body

    def check_side(self, obj, what):
        """Accept GROUND, a body of this model or a plate node index; else a clear error."""
        if obj is GROUND:
            return obj
        if isinstance(obj, RigidBody):
            if not any(b is obj for b in self.bodies):
                raise ConstraintError(f"{what}: {obj!r} is not in the model; add it first with model.add_body(body)")
            return obj
        if isinstance(obj, (int, np.integer)) and not isinstance(obj, bool):
            n = self.model.mesh.n_nodes
            if not 0 <= int(obj) < n:
                raise ConstraintError(f"{what}: plate node {int(obj)} does not exist (0..{n - 1})")
            return int(obj)
        raise ConstraintError(f"{what}: {obj!r} is not a joint side; expected ancf.GROUND, an ancf.RigidBody or a "
                              "plate node index")

    def default_point(self, a, b, what):
        for side in (a, b):
            if isinstance(side, int):
                return self.model.e0[12 * side:12 * side + 3].copy()
        for side in (b, a):
            if isinstance(side, RigidBody):
                return side.position.copy()
        raise ConstraintError(f"{what}: give point= (both sides are the ground)")

    def add_joint(self, kind, a, b, point=None, axis=None, name=None):
        what = f"{kind} joint #{len(self.joints)}"
        a, b = self.check_side(a, what), self.check_side(b, what)
        if a is b or (isinstance(a, int) and isinstance(b, int) and a == b):
            raise ConstraintError(f"{what}: a joint needs two different sides, got {describe(a)} twice")
        joint = Joint(kind, a, b, point, axis, name)
        if joint.point is None:
            joint.point = self.default_point(a, b, what)
        joint.index = len(self.joints)
        self.joints.append(joint)
        return joint

    def add_driver(self, joint, angle=None, angular_velocity=None, translation=None):
        if not any(j is joint for j in self.joints):
            raise ConstraintError(f"add_driver: {joint!r} is not a joint of this model (use the object add_joint "
                                  "returned)")
        given = {k: v for k, v in (("angle", angle), ("angular_velocity", angular_velocity),
                                   ("translation", translation)) if v is not None}
        if len(given) != 1:
            raise InputError("add_driver: give exactly one of angle=, angular_velocity=, translation= (a function "
                             f"of time t), got {sorted(given) or 'none'}")
        (kind, f), = given.items()
        check_driver(joint, kind)
        joint.driver = Driver(kind, f, label=f"{joint!r}: {kind} driver")
        return joint

    def add_spring(self, kind, a, b, stiffness, damping=0.0, point_a=None, point_b=None, length=None, axis=None,
                   angle=0.0, name=None):
        what = f"{kind} spring #{len(self.springs)}"
        a, b = self.check_side(a, what), self.check_side(b, what)
        if a is b or (isinstance(a, int) and isinstance(b, int) and a == b):
            raise ConstraintError(f"{what}: a spring needs two different sides")
        spring = Spring(kind, a, b, stiffness, damping, point_a, point_b, length, axis, angle, name)
        for side, attr in ((a, "point_a"), (b, "point_b")):
            if getattr(spring, attr) is None:
                if side is GROUND:
                    if kind == "translational":
                        raise ConstraintError(f"{what}: give {attr}= for the ground side")
                    setattr(spring, attr, np.zeros(3))
                else:
                    setattr(spring, attr, self.default_point(side, side, what))
            else:
                setattr(spring, attr, vector3(f"{what} {attr}", getattr(spring, attr)))
        spring.index = len(self.springs)
        self.springs.append(spring)
        return spring


class Mechanism:
    """The whole model on q = [e, bodies] (see the module docstring). ``model``: the
    :class:`ancf.Model` whose ``multibody`` holds the bodies, joints and springs."""

    def __init__(self, model):
        spec = model.multibody
        self.plate = model
        self.spec = spec
        self.n_plate = n_p = model.n_dof
        self.bodies = list(spec.bodies)
        self.joints = list(spec.joints)
        self.springs = list(spec.springs)
        nb = len(self.bodies)
        self.n_dof = n_p + 12 * nb
        self.body_offsets = [n_p + 12 * i for i in range(nb)]
        self.e0 = np.concatenate([model.e0] + [b.q0 for b in self.bodies])
        self.v0 = np.concatenate([np.zeros(n_p)] + [b.v0 for b in self.bodies])
        self.material = model.material
        self.mesh = model.mesh
        self.g = np.asarray(getattr(model, "g", np.zeros(3)), dtype=float)
        self._sides = {}
        blocks = [body_block(b, self.side(b)) for b in self.bodies]
        for j in self.joints:
            blocks.append(joint_block(j, self.side(j.a), self.side(j.b), j.point)[0])
        self.constraints = ConstraintSet(blocks, self.n_dof)
        self.bound_springs = [BoundSpring(s, self.side(s.a), self.side(s.b), s.point_a, s.point_b)
                              for s in self.springs]
        self._M = None
        self._build_loads()

    def __repr__(self):
        return (f"Mechanism({self.n_plate} plate coordinates, {len(self.bodies)} bodies, {len(self.joints)} joints, "
                f"{len(self.springs)} springs, {self.constraints.m} constraint equations)")

    # -- sides -------------------------------------------------------------------------------
    def body_index(self, body):
        for i, b in enumerate(self.bodies):
            if b is body:
                return i
        raise KeyError(body)

    def side(self, obj):
        if obj is GROUND:
            return Side("ground", "GROUND")
        key = ("body", id(obj)) if isinstance(obj, RigidBody) else ("node", int(obj))
        hit = self._sides.get(key)
        if hit is None:
            if isinstance(obj, RigidBody):
                i = self.body_index(obj)
                hit = Side("body", describe(obj, i), self.body_offsets[i], obj.position, obj.orientation, obj)
            else:
                n = int(obj)
                e0 = self.plate.e0[12 * n:12 * n + 12]
                A0 = e0[3:].reshape(3, 3).T  # columns r_x, r_y, r_z
                if abs(np.linalg.det(A0)) < 1e-12 * max(np.abs(A0).max(), 1e-300) ** 3:
                    raise ConstraintError(f"plate node {n}: its initial gradients r_x, r_y, r_z are linearly "
                                          "dependent, so no joint frame can be attached")
                hit = Side("node", f"node {n}", 12 * n, e0[:3], A0, n)
            self._sides[key] = hit
        return hit

    def body_coordinates(self, body, q):
        o = self.body_offsets[self.body_index(body)]
        return q[..., o:o + 12]

    # -- matrices and loads ------------------------------------------------------------------------
    def mass_matrix(self):
        """diag(M_plate, M_body_1, ...), CSR. [kg]"""
        if self._M is None:
            blocks = [self.plate.mass_matrix()] + [sp.csr_matrix(b.mass_block()) for b in self.bodies]
            self._M = sp.block_diag(blocks, format="csr")
        return self._M

    def _build_loads(self):
        n_p = self.n_plate
        grav = np.zeros(self.n_dof)
        grav[:n_p] = self.plate.gravity_force
        const = np.zeros(self.n_dof)
        const[:n_p] = self.plate.constant_load
        self._timed = []  # (offset, s, f(t)) forces and (offset, f(t)) torques given as functions
        self._torques = []  # (offset, torque) constant torques (configuration-dependent generalized forces)
        for b, o in zip(self.bodies, self.body_offsets):
            grav[o:o + 3] += b.mass * self.g
            const[o:o + 3] += b.mass * self.g
            for f, s in b.forces:
                if callable(f):
                    self._timed.append(("force", o, s, f))
                else:
                    const[o:o + 12] += np.concatenate([f, s[0] * f, s[1] * f, s[2] * f])
            for tq in b.torques:
                if callable(tq):
                    self._timed.append(("torque", o, None, tq))
                else:
                    self._torques.append((o, tq))
        self.gravity_force = grav
        self._F_const = const  # the plate's constant loads (its gravity included) and the bodies'
        self._dependent = list(self.plate.dependent_loads) + ([_Torques(self._torques)] if self._torques else [])

    @property
    def constant_load(self):
        return self._F_const

    @property
    def dependent_loads(self):
        return self._dependent

    def timed_forces(self, t, q):
        """Generalized forces of the body loads given as functions of time. [N]"""
        F = np.zeros(self.n_dof)
        for kind, o, s, f in self._timed:
            v = vector3(f"body {kind} at t = {t:g}", f(t))
            if kind == "force":
                F[o:o + 12] += np.concatenate([v, s[0] * v, s[1] * v, s[2] * v])
            else:
                F[o:o + 12] += _torque_force(v, q[o:o + 12])
        return F

    def external_forces(self, q=None, factor=1.0, t=0.0):
        """F_ext at q (constant, configuration-dependent and timed loads) times ``factor``. [N]"""
        q = self.e0 if q is None else q
        F = self._F_const.copy()
        for load in self._dependent:
            F += load.force(q)
        if self._timed:
            F += self.timed_forces(t, q)
        return factor * F

    @property
    def fixed_dofs(self):
        return self.plate.fixed_dofs

    @property
    def fixed_values(self):
        return self.plate.fixed_values

    @property
    def free_dofs(self):
        mask = np.ones(self.n_dof, dtype=bool)
        mask[self.fixed_dofs] = False
        return np.flatnonzero(mask)

    # -- internal forces: the plate and the springs ------------------------------------------------
    def spring_forces(self, q):
        F = np.zeros(self.n_dof)
        for s in self.bound_springs:
            F[s.idx] += s.force(q[s.idx])
        return F

    def spring_energy(self, q):
        return float(sum(s.energy(q[s.idx]) for s in self.bound_springs))

    def spring_triplets(self, q, which="stiffness"):
        """(rows, cols, values) of the springs' stiffness (or ``which="damping"`` matrices)."""
        rows, cols, vals = [], [], []
        for s in self.bound_springs:
            K = s.stiffness(q[s.idx]) if which == "stiffness" else s.damping_matrix(q[s.idx])
            rows.append(np.repeat(s.idx, len(s.idx)))
            cols.append(np.tile(s.idx, len(s.idx)))
            vals.append(K.ravel())
        if not rows:
            return (np.zeros(0, dtype=np.int64),) * 2 + (np.zeros(0),)
        return np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)

    def spring_damping_forces(self, q, v):
        F = np.zeros(self.n_dof)
        for s in self.bound_springs:
            if s.c:
                F[s.idx] += s.damping_force(q[s.idx], v[s.idx])
        return F

    @property
    def damped_springs(self):
        return any(s.c for s in self.bound_springs)

    def _embed(self, K_plate, extra=None):
        """The plate's matrix on all coordinates q, plus ``extra`` triplets (rows, cols, values)."""
        n = self.n_dof
        K = K_plate.tocoo()
        rows, cols, vals = [K.row], [K.col], [K.data]
        if extra is not None:
            rows.append(extra[0])
            cols.append(extra[1])
            vals.append(extra[2])
        return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))

    def internal(self, q=None, tangent=True):
        """Internal forces (plate elastic + springs) [N], their tangent (CSR, all coordinates)
        and the stored energy [J]."""
        q = self.e0 if q is None else np.asarray(q, dtype=float)
        n_p = self.n_plate
        F_p, K_p, W = self.plate.internal(q[:n_p], tangent=tangent)
        F = self.spring_forces(q)
        F[:n_p] += F_p
        K = self._embed(K_p, self.spring_triplets(q)) if tangent else None
        return F, K, W + self.spring_energy(q)

    def elastic_forces(self, q=None):
        return self.internal(q, tangent=False)[0]

    def stiffness_matrix(self, q=None):
        return self.internal(q, tangent=True)[1]

    def strain_energy(self, q=None):
        """Strain energy of the plate plus the springs' potential. [J]"""
        q = self.e0 if q is None else q
        return self.plate.strain_energy(q[:self.n_plate]) + self.spring_energy(q)

    def algorithmic_forces(self, q_a, q_b):
        """The discrete gradient of the stored energy between q_a and q_b (plate: Simo-Tarnow's
        stress at the mean strain; springs: see :mod:`ancf.multibody.springs`). [N]"""
        n_p = self.n_plate
        F = np.zeros(self.n_dof)
        F[:n_p] = self.plate.algorithmic_forces(q_a[:n_p], q_b[:n_p])
        for s in self.bound_springs:
            F[s.idx] += s.discrete_force(q_a[s.idx], q_b[s.idx])
        return F

    def viscous_forces(self, q, v, eta):
        F = np.zeros(self.n_dof)
        F[:self.n_plate] = self.plate.viscous_forces(q[:self.n_plate], v[:self.n_plate], eta)
        return F

    # -- joint reactions ----------------------------------------------------------------------------
    def reactions(self, q, lam, t=0.0):
        """{joint: (force, torque)}: the force [N] and torque [N m] (about the joint point, global
        components) that side a exerts on side b through each joint, from the multipliers
        ``lam`` (the constraint forces are -G^T lambda)."""
        out = {}
        G_loc = self.constraints.local_jacobians(q, t)
        for j in self.joints:
            blk, sl = self.constraints.owner_rows(j)
            Gl = G_loc[self.constraints.blocks.index(blk)]
            Q = -(Gl.T @ lam[sl])  # generalized force on the joint's local coordinates
            side_b, side_a = self.side(j.b), self.side(j.a)
            on, sign = (side_b, 1.0) if not side_b.ground else (side_a, -1.0)
            col = 0 if (on is side_a or side_a.ground) else 12
            Qs = Q[col:col + 12]
            qs = q[on.indices]
            P = _point(qs, on, j.point)
            F = Qs[:3]
            T = np.cross(qs[:3] - P, F) + sum(np.cross(qs[3 + 3 * i:6 + 3 * i], Qs[3 + 3 * i:6 + 3 * i]) for i in range(3))
            out[j] = (sign * F, sign * T)
        return out

    def joint_points(self, q):
        """Current positions of the joints' points on side b (side a for the ground). [m]"""
        pts = []
        for j in self.joints:
            side = self.side(j.b) if not self.side(j.b).ground else self.side(j.a)
            pts.append(j.point.copy() if side.ground else _point(q[side.indices], side, j.point))
        return np.array(pts).reshape(-1, 3)


def _point(qs, side, P):
    s = np.linalg.solve(side.A0, P - side.r0)
    return qs[:3] + s[0] * qs[3:6] + s[1] * qs[6:9] + s[2] * qs[9:12]


def _torque_force(torque, q12):
    """Generalized force of a torque T on a body's [r, a_1, a_2, a_3]: 1/2 T x a_i on a_i
    (its virtual work equals T . delta theta for an orthonormal frame)."""
    out = np.zeros(12)
    for i in range(3):
        out[3 + 3 * i:6 + 3 * i] = 0.5 * np.cross(torque, q12[3 + 3 * i:6 + 3 * i])
    return out


class _Torques:
    """Constant global torques on bodies as a configuration-dependent load (no load stiffness:
    its derivative is skew-symmetric; Newton converges on the residual)."""

    def __init__(self, torques):
        self.torques = torques

    def force(self, q):
        F = np.zeros(len(q))
        for o, tq in self.torques:
            F[o:o + 12] += _torque_force(tq, q[o:o + 12])
        return F

    def stiffness(self, q):
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0)

    def commit(self, q):
        pass
