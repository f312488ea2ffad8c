"""Rigid bodies in natural coordinates, and the ground.

A rigid body's coordinates are q = [r, a_1, a_2, a_3] (12 numbers): the position r of its
centre of mass and the three axes a_i of its body frame (the columns of the rotation matrix
A), kept orthonormal by six quadratic constraints a_i . a_j = delta_ij. A material point at
body-frame position s sits at p = r + s_1 a_1 + s_2 a_2 + s_3 a_3, linear in q, so

- the kinetic energy T = 1/2 m |r'|^2 + 1/2 sum_ij J_ij a_i' . a_j' has the *constant* mass
  matrix M = diag(m I_3, J (x) I_3) with J = tr(I)/2 1 - I (the second moments
  int rho s_i s_j dV about the centre of mass, I the inertia tensor): no velocity-dependent
  inertia terms, the same structure as the ANCF plate's constant mass matrix;
- every joint equation between bodies, plate nodes ([r, r_x, r_y, r_z], the same layout) and
  the ground is linear or quadratic in q, so its Jacobian is linear and its Hessian constant.

Units: kg, kg m^2, m, rad, s.
"""
import numpy as np

from ..errors import InputError


class _Ground:
    """The fixed reference (``ancf.GROUND``): one side of a joint or spring that does not move."""

    _instance = None

    def __new__(cls):
        if cls._instance is None:
            cls._instance = super().__new__(cls)
        return cls._instance

    def __repr__(self):
        return "GROUND"

    def __reduce__(self):
        return (_Ground, ())


GROUND = _Ground()


def _array(name, value, what):
    """``value`` as a float array, or an InputError naming ``name`` and what was expected."""
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name} = {value!r}: expected {what}") from None


def vector3(name, value):
    v = _array(name, value, "three finite numbers")
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise InputError(f"{name} = {value!r}: expected three finite numbers")
    return v


def rotation_matrix(name, value, tol=1e-9):
    """A 3 x 3 proper rotation (orthonormal, det +1) or an InputError naming ``name``."""
    A = _array(name, value, "a 3 x 3 rotation matrix")
    if A.shape != (3, 3) or not np.all(np.isfinite(A)):
        raise InputError(f"{name}: expected a 3 x 3 rotation matrix, got shape {A.shape}")
    err = np.abs(A.T @ A - np.eye(3)).max()
    if err > tol or np.linalg.det(A) < 0:
        raise InputError(f"{name}: not a rotation matrix (|A^T A - I| = {err:.2e}, det = {np.linalg.det(A):.6g}); "
                         "give orthonormal columns (the body axes in global coordinates) with det = +1")
    return A


def axis_angle(axis, angle):
    """Rotation matrix of ``angle`` [rad] about ``axis`` (Rodrigues)."""
    n = vector3("axis", axis)
    n = n / np.linalg.norm(n)
    K = np.array([[0, -n[2], n[1]], [n[2], 0, -n[0]], [-n[1], n[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


class RigidBody:
    """A rigid body: ``mass`` [kg], ``inertia`` [kg m^2] about the centre of mass in the body
    frame (3 x 3 symmetric, or its 3 principal values), ``position`` of the centre of mass [m]
    and ``orientation`` (rotation matrix whose columns are the body axes in global
    coordinates; default the global axes). ``velocity`` [m/s] and ``angular_velocity``
    [rad/s] (global) start a dynamic analysis; ``size`` (3 edge lengths [m], default the
    uniform box of the same inertia) only draws it; ``name`` labels it in results.

    Loads: ``add_force(force, point=None)`` (a force fixed in direction at a point of the body,
    default the centre of mass; ``force`` three numbers or a function of time), and
    ``add_torque(torque)`` (a torque with a fixed global direction, constant or f(t)); the
    model's ``add_gravity`` acts on every body."""

    def __init__(self, mass, inertia, position, orientation=None, *, velocity=None, angular_velocity=None,
                 size=None, name=None):
        m = _array("rigid body mass", mass, "a positive number of kg")
        if m.shape != () or not (np.isfinite(m) and m > 0):
            raise InputError(f"rigid body mass = {mass!r}: must be a positive number of kg")
        mass = float(m)
        I = _array("rigid body inertia", inertia, "a 3 x 3 matrix or 3 principal values [kg m^2]")
        if I.shape == (3,):
            I = np.diag(I)
        if I.shape != (3, 3) or not np.all(np.isfinite(I)):
            raise InputError(f"rigid body inertia = {inertia!r}: expected a 3 x 3 matrix or 3 principal values [kg m^2]")
        if np.abs(I - I.T).max() > 1e-12 * max(np.abs(I).max(), 1e-300):
            raise InputError("rigid body inertia: must be symmetric")
        J = 0.5 * np.trace(I) * np.eye(3) - I  # second moments int rho s s^T dV
        lam = np.linalg.eigvalsh(J)
        if lam.min() < -1e-12 * max(abs(lam).max(), 1e-300) or np.linalg.eigvalsh(I).min() <= 0:
            raise InputError(f"rigid body inertia = {I.tolist()}: principal moments must be positive and satisfy the "
                             "triangle inequality I_1 <= I_2 + I_3 (a physical mass distribution)")
        self.mass, self.inertia, self.J = mass, I, J
        self.position = vector3("rigid body position", position)
        self.orientation = np.eye(3) if orientation is None else rotation_matrix("rigid body orientation", orientation)
        self.velocity = np.zeros(3) if velocity is None else vector3("rigid body velocity", velocity)
        self.angular_velocity = (np.zeros(3) if angular_velocity is None
                                 else vector3("rigid body angular_velocity", angular_velocity))
        if size is None:  # the uniform box of the same principal moments (its diagonal frame)
            p = np.clip(np.diag(I)[[1, 2, 0]] + np.diag(I)[[2, 0, 1]] - np.diag(I), 0.0, None)
            size = np.sqrt(6.0 * p / mass)
        self.size = vector3("rigid body size", size)
        self.name = name
        self.forces = []  # (force or f(t), body-frame point s)
        self.torques = []  # torque or f(t)

    def __repr__(self):
        label = f"{self.name!r}, " if self.name else ""
        return f"RigidBody({label}mass {self.mass:g} kg at {np.round(self.position, 6).tolist()})"

    # -- natural coordinates ---------------------------------------------------------------
    @property
    def q0(self):
        """Initial coordinates [r, a_1, a_2, a_3]. Shape: (12,)"""
        return np.concatenate([self.position, self.orientation.T.ravel()])

    @property
    def v0(self):
        """Initial velocities [r', w x a_1, w x a_2, w x a_3]. Shape: (12,)"""
        w = self.angular_velocity
        return np.concatenate([self.velocity] + [np.cross(w, self.orientation[:, i]) for i in range(3)])

    def mass_block(self):
        """The constant 12 x 12 mass matrix diag(m I_3, J (x) I_3). [kg, kg m^2]"""
        M = np.zeros((12, 12))
        M[:3, :3] = self.mass * np.eye(3)
        M[3:, 3:] = np.kron(self.J, np.eye(3))
        return M

    def local(self, point):
        """Body-frame coordinates s of a global reference point (the initial configuration)."""
        return self.orientation.T @ (vector3("point", point) - self.position)

    # -- loads -------------------------------------------------------------------------------
    def add_force(self, force, point=None):
        """A force [N] (three numbers or a function of time t returning them) at ``point`` (a
        global position in the initial configuration, default the centre of mass), keeping
        its global direction while the body moves."""
        if not callable(force):
            force = vector3("body force", force)
        s = np.zeros(3) if point is None else self.local(point)
        self.forces.append((force, s))
        return self

    def add_torque(self, torque):
        """A torque [N m] (three numbers or a function of time) with a fixed global direction."""
        if not callable(torque):
            torque = vector3("body torque", torque)
        self.torques.append(torque)
        return self


def frame_of(q12):
    """(position, rotation-like matrix with columns a_1, a_2, a_3) of 12 coordinates."""
    q12 = np.asarray(q12)
    return q12[:3].copy(), q12[3:].reshape(3, 3).T.copy()
