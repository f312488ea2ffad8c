"""Joints and drivers: their equations g(z, t) = 0 as quadratic forms of the local coordinates.

With the joint point P, the joint frame N = [n_1 n_2 n_3] (n_3 along ``axis``) and, on each
side, the point p_a, p_b and the frame directions a_i, b_i that start at P and n_i
(:mod:`ancf.multibody.forms`), d = p_b - p_a:

============= =================================================================  ====
kind          equations                                                          m
============= =================================================================  ====
spherical     d = 0                                                              3
revolute      d = 0, a_1 . b_3 = 0, a_2 . b_3 = 0                                 5
universal     d = 0, a_1 . b_2 = 0 (n_1, n_2: the two cross axes)                 4
cylindrical   d . a_1 = 0, d . a_2 = 0, a_1 . b_3 = 0, a_2 . b_3 = 0              4
prismatic     d . a_1 = 0, d . a_2 = 0, a_1 . b_2 = 0, a_2 . b_3 = 0, a_3 . b_1 = 0   5
fixed         d = 0, a_1 . b_2 = 0, a_2 . b_3 = 0, a_3 . b_1 = 0                  6
============= =================================================================  ====

The orientation equations are perpendicularity conditions: zero dot products, unchanged
when a plate node's fibre vectors stretch, so a node's frame r_x, r_y, r_z is used as it
is, without orthonormalisation (its stretch and shear stay elastic unknowns).

Drivers add one equation to a joint: an angle theta(t) of b relative to a about n_3
(revolute, cylindrical): cos(theta) a_2 . b_1 - sin(theta) a_1 . b_1 = 0, zero exactly when
b_1 = cos(theta) a_1 + sin(theta) a_2; the angle from an angular velocity
theta(t) = int_0^t omega; a translation s(t) along n_3 (prismatic, cylindrical):
d . a_3 - s(t) = 0.
"""
import numpy as np

from ..errors import ConstraintError, InputError
from .forms import Local, component, dot, joint_frame, stack

KINDS = ("fixed", "spherical", "revolute", "prismatic", "cylindrical", "universal")
DRIVEN = {"angle": ("revolute", "cylindrical"), "angular_velocity": ("revolute", "cylindrical"),
          "translation": ("prismatic", "cylindrical")}
_NEEDS_AXIS = ("revolute", "prismatic", "cylindrical", "universal")


class Joint:
    """A joint between ``a`` and ``b`` (each ``ancf.GROUND``, a :class:`RigidBody` or a plate
    node index) at ``point`` (global, initial configuration; default the plate node's
    position) with ``axis``: the hinge / slide axis (revolute, prismatic, cylindrical), or the
    two perpendicular cross axes (axis on a, axis on b) of a universal joint. Made by
    :meth:`ancf.Model.add_joint`, which returns it: pass it to ``add_driver`` and to the
    results' ``reaction(joint)``."""

    def __init__(self, kind, a, b, point=None, axis=None, name=None):
        if kind not in KINDS:
            raise InputError(f"joint kind {kind!r}: expected one of {', '.join(KINDS)}")
        self.kind, self.a, self.b, self.name = kind, a, b, name
        self.point = None if point is None else _vector("joint point", point)
        self.axis = self.second = None
        if kind in _NEEDS_AXIS:
            if axis is None:
                raise InputError(f"{kind} joint: give axis= ("
                                 + ("two perpendicular cross axes [[axis on a], [axis on b]]" if kind == "universal"
                                    else "the hinge or slide direction") + ")")
            if kind == "universal":
                from .bodies import _array
                ax = _array("universal joint axis", axis, "two non-zero vectors [[axis fixed in a], [axis fixed in b]]")
                if ax.shape != (2, 3) or not np.all(np.isfinite(ax)) or min(np.linalg.norm(ax, axis=1)) == 0:
                    raise InputError(f"universal joint axis = {axis!r}: expected two non-zero vectors "
                                     "[[axis fixed in a], [axis fixed in b]]")
                n1, n2 = ax / np.linalg.norm(ax, axis=1)[:, None]
                if abs(n1 @ n2) > 1e-9:
                    raise InputError(f"universal joint axes {axis!r}: must be perpendicular (cos = {n1 @ n2:.3g})")
                self.axis, self.second = n1, n2
            else:
                self.axis = _direction(f"{kind} joint axis", axis)
        elif axis is not None:
            self.axis = _direction(f"{kind} joint axis", axis)  # only orients the reported frame
        self.driver = None
        self.index = None  # position in the model's joint list

    @property
    def frame(self):
        """The joint frame N (columns n_1, n_2, n_3) in the initial configuration."""
        return joint_frame(self.axis, self.second)

    def __repr__(self):
        from .forms import describe
        label = f" {self.name!r}" if self.name else (f" #{self.index}" if self.index is not None else "")
        return f"Joint{label}({self.kind}, {describe(self.a)} - {describe(self.b)})"


class Driver:
    """A prescribed joint motion: ``kind`` "angle" [rad], "angular_velocity" [rad/s] (the angle
    is its integral from t = 0) or "translation" [m], ``f`` a function of time t [s] (or a
    number). Derivatives by central differences. ``label`` names it in errors (default: the
    driver kind); a value f(t) that cannot be evaluated or is not finite raises InputError
    naming the label and t."""

    def __init__(self, kind, f, label=None):
        if kind not in DRIVEN:
            raise InputError(f"driver {kind!r}: expected one of {', '.join(DRIVEN)}")
        self.label = label or f"driver {kind}"
        if not callable(f):
            try:
                value = float(f)
            except (TypeError, ValueError):
                raise InputError(f"{self.label} = {f!r}: expected a finite number or a function of time") from None
            if not np.isfinite(value):
                raise InputError(f"{self.label} = {f!r}: expected a finite number or a function of time")
            f = (lambda t, v=value: v)
        self.kind, self.f = kind, f
        self._cache = {}
        self.value(0.0)

    def _f(self, t):
        from ..errors import AncfError
        try:
            v = float(self.f(t))
        except AncfError as exc:
            raise InputError(f"{self.label}: {exc}") from None
        except (ValueError, ArithmeticError, TypeError) as exc:
            raise InputError(f"{self.label}: cannot be evaluated at t = {t:g} s ({exc})") from None
        if not np.isfinite(v):
            raise InputError(f"{self.label}: f({t:g}) = {v!r} is not finite")
        return v

    def check(self, times):
        """Evaluate the value and its derivatives at ``times`` [s] (InputError names the first
        time where it fails)."""
        for t in times:
            self.derivatives(float(t))

    def value(self, t):
        """theta(t) [rad] or s(t) [m]."""
        if self.kind != "angular_velocity":
            return self._f(t)
        t = float(t)
        if t == 0.0:
            return 0.0
        hit = self._cache.get(t)
        if hit is None:
            from scipy.integrate import quad
            hit, _ = quad(self._f, 0.0, t, epsabs=1e-14, epsrel=1e-13, limit=200)
            if len(self._cache) > 64:
                self._cache.clear()
            self._cache[t] = hit
        return hit

    def derivatives(self, t, h=1e-5):
        """(value, first, second derivative) at t."""
        x = self.value(t)
        if self.kind == "angular_velocity":
            w = self._f(t)
            return x, w, (self._f(t + h) - self._f(t - h)) / (2 * h)
        xp, xm = self._f(t + h), self._f(t - h)
        return x, (xp - xm) / (2 * h), (xp - 2 * x + xm) / (h * h)


class Block:
    """A set of m equations on the coordinates ``idx`` (nz,): rows(t) gives (H, c, g0) with
    g_k = 1/2 z^T H_k z + c_k . z + g0_k; ``rows(t, order)`` their time derivatives.
    ``labels`` name the rows; ``owner`` is the joint (or body) they belong to."""

    time_dependent = False

    def __init__(self, idx, forms, labels, owner, what):
        self.idx = np.asarray(idx, dtype=np.int64)
        self.H, self.c, self.g0 = stack(forms) if forms else (np.zeros((0, len(idx), len(idx))),
                                                                np.zeros((0, len(idx))), np.zeros(0))
        self.labels, self.owner, self.what = list(labels), owner, what

    @property
    def m(self):
        return len(self.labels)

    def rows(self, t, order=0):
        if order == 0:
            return self.H, self.c, self.g0
        return np.zeros_like(self.H), np.zeros_like(self.c), np.zeros_like(self.g0)


class DrivenBlock(Block):
    """A joint's equations with its driver's row appended (time-dependent coefficients)."""

    time_dependent = True

    def __init__(self, idx, forms, labels, owner, what, driver, terms, constant=None):
        super().__init__(idx, forms, labels, owner, what)
        self.driver = driver
        self.terms = stack(terms)  # the forms Q_m combined by phi_m(t)
        self.constant = constant  # g0 shift -s(t) of a translation

    def phi(self, t, order=0):
        """Coefficients phi_m(t) (and their time derivatives) of the driver row's forms, and the
        shift psi(t)."""
        x, dx, ddx = self.driver.derivatives(t)
        if self.driver.kind == "translation":
            phi = np.array([1.0]) if order == 0 else np.zeros(1)
            psi = -(x, dx, ddx)[order]
            return phi, psi
        c, s = np.cos(x), np.sin(x)
        if order == 0:
            return np.array([c, -s]), 0.0
        if order == 1:
            return np.array([-s * dx, -c * dx]), 0.0
        return np.array([-c * dx * dx - s * ddx, s * dx * dx - c * ddx]), 0.0

    def rows(self, t, order=0):
        H, c, g0 = super().rows(t, order)
        phi, psi = self.phi(t, order)
        Hq, cq, gq = self.terms
        row_H = np.einsum("m,mij->ij", phi, Hq)
        row_c = phi @ cq
        row_g = phi @ gq + psi
        return (np.concatenate([H, row_H[None]]), np.concatenate([c, row_c[None]]),
                np.concatenate([g0, [row_g]]))


def joint_block(joint, side_a, side_b, point):
    """The :class:`Block` of a joint's equations (with its driver's row, if any)."""
    loc = Local(side_a, side_b)
    N = joint.frame
    d = loc.point(side_b, point) - loc.point(side_a, point)
    a = loc.frame(side_a, N)
    b = loc.frame(side_b, N)
    pos = [component(d, e) for e in np.eye(3)]
    pos_labels = ["d.x", "d.y", "d.z"]
    kind = joint.kind
    if kind == "spherical":
        forms, labels = pos, pos_labels
    elif kind == "revolute":
        forms, labels = pos + [dot(a[0], b[2]), dot(a[1], b[2])], pos_labels + ["a1.b3", "a2.b3"]
    elif kind == "universal":
        forms, labels = pos + [dot(a[0], b[1])], pos_labels + ["a1.b2"]
    elif kind == "cylindrical":
        forms = [dot(d, a[0]), dot(d, a[1]), dot(a[0], b[2]), dot(a[1], b[2])]
        labels = ["d.a1", "d.a2", "a1.b3", "a2.b3"]
    elif kind == "prismatic":
        forms = [dot(d, a[0]), dot(d, a[1]), dot(a[0], b[1]), dot(a[1], b[2]), dot(a[2], b[0])]
        labels = ["d.a1", "d.a2", "a1.b2", "a2.b3", "a3.b1"]
    else:  # fixed
        forms = pos + [dot(a[0], b[1]), dot(a[1], b[2]), dot(a[2], b[0])]
        labels = pos_labels + ["a1.b2", "a2.b3", "a3.b1"]
    what = repr(joint)
    drv = joint.driver
    if drv is None:
        return Block(loc.idx, forms, labels, joint, what), loc
    if drv.kind == "translation":
        terms = [dot(d, a[2])]
    else:
        terms = [dot(a[1], b[0]), dot(a[0], b[0])]
    return DrivenBlock(loc.idx, forms, labels + [f"driver ({drv.kind})"], joint, what, drv, terms), loc


def body_block(body, side):
    """The six normalisation equations a_i . a_j - delta_ij = 0 of a rigid body."""
    from .forms import Side
    loc = Local(side, Side("ground", "GROUND"))
    a = [loc.direction(side, side.A0[:, i]) for i in range(3)]  # the raw axes a_i
    forms, labels = [], []
    for i, j in ((0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (2, 0)):
        f = dot(a[i], a[j])
        f.g0 -= 1.0 if i == j else 0.0
        forms.append(f)
        labels.append(f"a{i + 1}.a{j + 1}")
    return Block(loc.idx, forms, labels, body, f"the frame of {side.label}")


def check_driver(joint, kind):
    if joint.kind not in DRIVEN[kind]:
        raise ConstraintError(f"a {kind} driver needs a {' or '.join(DRIVEN[kind])} joint; {joint!r} is {joint.kind}")
    if joint.driver is not None:
        raise ConstraintError(f"{joint!r} has a driver already")


def _vector(name, value):
    from .bodies import _array
    v = _array(name, value, "three finite numbers")
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise InputError(f"{name} = {value!r}: expected three finite numbers")
    return v


def _direction(name, value):
    v = _vector(name, value)
    if np.linalg.norm(v) == 0:
        raise InputError(f"{name}: must be a non-zero vector")
    return v / np.linalg.norm(v)
