"""Path following: equilibrium paths F_e(e) = lambda F_ext(e) through limit points.

The load factor lambda is one more unknown. The Newton problem of a step (:class:`PathProblem`)
is R(e, lambda) = F_e(e) - lambda F_ext(e) = 0 on the free coordinates (the prescribed ones at
e0 + lambda (value - e0)) bordered by one constraint g(e, lambda) = 0; its iteration matrix
[[K_t, -q], [dg/du, dg/dlambda]] (q = -dR/dlambda, :func:`~ancf.solvers.steps.load_vector`) is
solved by block elimination with the held factorisation of the tangent: a = K_t^-1 q, b =
K_t^-1 (-R), du = b + dlambda a, dlambda from the constraint (two substitutions per
correction, the factorisation symmetric, so PARDISO's inertia is that of K_t itself).

Constraints (``control=``):

- ``"arc-length"``: Crisfield's (1981) constraint ||du||_W^2 + psi^2 dlambda^2 ||a_0||_W^2 =
  ds^2 on the step's increment (psi = 0: cylindrical, the default; psi = 1: spherical), met
  exactly by every correction as the root of a quadratic in dlambda: the root whose increment
  makes the smaller angle with the current one (Crisfield's choice); no real root: the
  minimiser of the quadratic. W weighs positions by 1 and gradient coordinates by the square
  of the mean element edge (a change of a gradient moves the points of an element by about
  that much); a_0 is the first tangent direction (so that psi = 1 weighs load and
  displacement alike);
- ``"displacement"``: one named coordinate of one node moves by the step's increment,
  lambda free;
- ``"load"``: lambda moves by the step's increment (load stepping on the same machinery).

Each step starts with a predictor along the tangent at the last converged state, lambda
increment +- ds / ||a||_W with the sign of the last step's increment dotted with a (Feng et
al. 1996: the path turns back at limit points, keeps its direction through bifurcations);
that tangent's factorisation gives the state's number of negative pivots (its inertia) and
serves the corrector. Step sizes adapt as in :mod:`.static` (:mod:`.steps`): grown after easy
steps, shrunk after hard ones, halved on failure.
"""
import time
import warnings

import numpy as np

from ..constraints import coordinate_offsets
from ..errors import ConvergenceError, InputError, SolverError
from ..results import PathResult
from .checks import check_state, input_scale
from .linear import threads as _threads
from .newton import Newton
from .progress import progress_reporter
from .static import check_constrained
from .steps import ROTATION_LIMIT, TARGET_ITERATIONS, first_increment, load_vector, step_factor
from .system import SerialSystem, Terms, check_positive_int, prescribed_values

CONTROLS = ("arc-length", "displacement", "load")
#: the largest change of a nodal gradient (about a rotation, rad) of a path step's predictor
STEP_ROTATION = 0.1
#: the turn of the path (deg, between the last two arc-length increments) above which the next
#: step shortens in proportion
STEP_ANGLE = 10.0
CONSTRAINTS = {"cylindrical": 0.0, "spherical": 1.0}


class ArcLength:
    """Crisfield's constraint du.(w du) + psi2 dlambda^2 = size^2 (``psi2`` = psi^2 ||a_0||_W^2)."""

    def __init__(self, w, size, psi2):
        self.w, self.size, self.psi2 = w, float(size), float(psi2)

    def norm(self, du, dl):
        return float(np.sqrt(du @ (self.w * du) + self.psi2 * dl * dl))

    def predict(self, a, sign):
        return sign * self.size / self.norm(a, 1.0)

    def correct(self, du, dl, a, b):
        w, p = self.w, self.psi2
        v = du + b
        wa = w * a
        A1 = a @ wa + p
        A2 = 2.0 * (wa @ v + p * dl)
        A3 = v @ (w * v) + p * dl * dl - self.size ** 2
        disc = A2 * A2 - 4.0 * A1 * A3
        if disc < 0:  # no point of the constraint on this line: its closest one
            return -A2 / (2.0 * A1)
        q = -0.5 * (A2 + np.copysign(np.sqrt(disc), A2))
        roots = [q / A1, A3 / q] if q != 0 else [0.0]
        # Crisfield: the smaller angle with the increment so far
        cos = [du @ (w * (v + r * a)) + p * dl * (dl + r) for r in roots]
        return float(roots[int(np.argmax(cos))])


class Displacement:
    """Coordinate ``k`` (an index of the free coordinates) moves by ``size``."""

    def __init__(self, k, size):
        self.k, self.size = int(k), float(size)

    def predict(self, a, sign=1.0):
        if abs(a[self.k]) < 1e-300:
            raise SolverError("displacement control: the load does not move the controlled coordinate")
        return self.size / a[self.k]

    def correct(self, du, dl, a, b):
        return (self.size - du[self.k] - b[self.k]) / a[self.k]


class Load:
    """lambda moves by ``size``."""

    def __init__(self, size):
        self.size = float(size)

    def predict(self, a, sign=1.0):
        return self.size

    def correct(self, du, dl, a, b):
        return self.size - dl


class PathProblem:
    """The Newton problem of one path step (module docstring): unknowns x = [e, lambda]
    (n_dof + 1,), residual R on the free coordinates, every correction meeting the step's
    ``constraint`` exactly."""

    def __init__(self, model, system, start, constraint, a=None, force_scale=0.0):
        self.model, self.system = model, system
        self.free = system.free
        self.start = start.copy()  # [e, lambda] at the step's start
        self.constraint = constraint
        self._a = a  # K_t^-1 q for the held factorisation
        self._x = None
        self.force_scale = force_scale
        self.fixed = model.fixed_dofs

    def residual(self, x):
        e, lam = x[:-1], x[-1]
        F = self.system.forces(e)
        Fext = self.model.external_forces(e, lam)
        self._x = x
        return (F - Fext)[self.free], max(np.linalg.norm(Fext), np.linalg.norm(F), self.force_scale, 1e-30)

    def linearize(self, x):
        self.system.linearize(x[:-1], Terms(stiffness=1.0, load=x[-1]))
        self._a = None

    def has_tangent(self):
        return self.system.linearized is not None

    def direction(self):
        """a = K_t^-1 q with the held factorisation (computed once per factorisation)."""
        if self._a is None:
            self._a = self.system.solve(load_vector(self.model, self.system, self.system.linearized[0]))
        return self._a

    def solve(self, rhs):
        b = self.system.solve(rhs)
        a = self.direction()
        x = self._x
        du = x[:-1][self.free] - self.start[:-1][self.free]
        dl = x[-1] - self.start[-1]
        dlam = self.constraint.correct(du, dl, a, b)
        if not np.isfinite(dlam):
            raise SolverError("path constraint: no finite load increment")
        return np.append(b + dlam * a, dlam)

    def update(self, x, dx):
        e = x[:-1]
        e[self.free] += dx[:-1]
        x[-1] += dx[-1]
        fixed, values = prescribed_values(self.model, x[-1])
        e[fixed] = values
        return np.abs(dx[:-1]).max() / max(1.0, np.abs(e).max())


def _weights(model, free):
    """W of the arc-length norm: 1 on positions, the mean element edge squared on gradients."""
    X, el = model.mesh.nodes, model.mesh.elements
    edge = np.mean(np.concatenate([np.linalg.norm(X[el[:, 1]] - X[el[:, 0]], axis=1),
                                   np.linalg.norm(X[el[:, 3]] - X[el[:, 0]], axis=1)]))
    w = np.where(np.arange(model.n_dof) % 12 < 3, 1.0, edge * edge)
    return w[free]


def _coordinate(model, node, coordinate):
    """The global index of ``coordinate`` (a name of ancf.constraints.NAMES) of ``node``."""
    if node is None:
        return None
    node = int(node)
    if not 0 <= node < model.mesh.n_nodes:
        raise InputError(f"node = {node}: the mesh has nodes 0..{model.mesh.n_nodes - 1}")
    offsets = coordinate_offsets(coordinate)
    if len(offsets) != 1:
        raise InputError(f"coordinate = {coordinate!r}: name one coordinate (r1 .. rz3)")
    return 12 * node + offsets[0]


def solve_path(model, control="arc-length", load_factor=None, displacement=None, node=None, coordinate="r3",
               steps=10, max_steps=200, constraint="cylindrical", newton="full", rtol=1e-8, dtol=1e-12,
               max_iter=30, max_cuts=10, target_iterations=None, max_step=None, rotation_limit=ROTATION_LIMIT,
               line_search=False, callback=None, progress=None, raise_on_failure=True, e_start=None,
               system=None, linear_solver=None, threads=None, at=None, step_rotation=STEP_ROTATION,
               step_angle=STEP_ANGLE):
    """Trace the equilibrium path of ``model`` under its loads times lambda; see
    :meth:`ancf.Model.solve_path` and the module docstring.

    ``control``: "arc-length", "displacement" or "load". ``node``, ``coordinate`` (a name
    of :data:`ancf.constraints.NAMES`, default "r3"): the controlled coordinate (displacement
    control) or the monitored one (its ``displacement`` target, the plot). Stops at the first
    of: lambda reaching ``load_factor`` (default 1 unless a ``displacement`` target is given
    under displacement control), the coordinate's change reaching ``displacement``,
    ``max_steps`` steps; the last step lands on the target exactly (a load or displacement
    step from the state before the crossing).

    ``steps``: the first increment is 1/steps of the target (load factor, or displacement
    under displacement control), less if its linear predictor would change a nodal gradient
    by more than ``rotation_limit``; no step is larger than 1/steps of the target (an
    arc-length step's predictor: of the target load factor), so that every stretch of the
    path is sampled; the next ones follow
    :func:`~ancf.solvers.steps.step_factor` (aiming at ``target_iterations`` corrections a
    step, default by strategy), at most ``max_step`` times the first (None: no limit), with no
    predictor turning a nodal gradient by more than ``step_rotation`` (rad, default 0.1), and an
    arc-length step shortened by step_angle / turn when the path turned by more than
    ``step_angle`` (deg, default 10) over the last step, so that limit points are sampled
    closely (with full Newton a path step takes 4-6 corrections and would otherwise grow to its
    cap: the thin roof's lower limit came out 10 % low, -0.142 against -0.1288). A step
    that fails is halved, at most ``max_cuts`` times in a row; then :class:`ConvergenceError`,
    or with ``raise_on_failure=False`` the path so far (``converged = False``).
    An arc-length step is refused (and halved) when its converged increment points back
    along the path (an angle above 90 degrees with the predictor) or changes the load factor
    by more than twice 1/steps of the target (a jump to another branch along a stiff
    direction, which the cylindrical constraint does not see). ``constraint``: "cylindrical"
    or "spherical" (arc-length). ``newton``, ``rtol``, ``dtol``,
    ``max_iter``, ``line_search``: as in :func:`~ancf.solvers.static.solve_static` (default
    "full": a held matrix reused across the corrections of a path step converged so slowly on
    thin plates that "auto" took 1.5-20x the time, one run each: Sze's cantilever 7 x 1 1006
    against 47 corrections, the elastica 16 x 1 1517 against 81, the hinged roof 4 x 4 and 8 x 8
    1.5-2.0x; on the slit annulus 6 x 30 it used up its 200 steps at load factor 0.013, full
    Newton reached 1 in 11).
    ``callback(lam, e)`` after each step; ``progress``: True for a bar, or ``progress(lam,
    iterations)``. ``at``: load factors the path lands on exactly each time it crosses them
    (a step that crosses one is replaced by a load step from the state before, and the path
    goes on from there; under load control the steps are cut at them): the states of a table
    in the literature, ``result.at`` (their indices into ``states``). Returns a
    :class:`ancf.results.PathResult`.
    """
    if control not in CONTROLS:
        raise InputError(f"control = {control!r}: expected one of {', '.join(CONTROLS)}")
    if constraint not in CONSTRAINTS:
        raise InputError(f"constraint = {constraint!r}: expected one of {', '.join(CONSTRAINTS)}")
    steps = check_positive_int("steps", steps)
    max_steps = check_positive_int("max_steps", max_steps)
    if steps > max_steps:  # no step exceeds 1/steps of the target: it could not be reached
        raise InputError(f"steps = {steps} > max_steps = {max_steps}: no step is larger than 1/steps of the target, "
                         "so the path could not reach it; use fewer steps or more max_steps")
    dof = _coordinate(model, node, coordinate)
    if control == "displacement":
        if dof is None or displacement is None:
            raise InputError("control = 'displacement' needs node=, coordinate= and the target displacement=")
        if dof in set(model.fixed_dofs.tolist()):
            raise InputError(f"node {node} {coordinate}: a fixed coordinate cannot control the path")
        if not (np.isfinite(displacement) and displacement != 0):
            raise InputError(f"displacement = {displacement!r}: a finite, non-zero target [m]")
    elif displacement is not None and dof is None:
        raise InputError("a displacement target needs node= (and coordinate=) to measure it at")
    if load_factor is None and not (control == "displacement"):
        load_factor = 1.0
    if load_factor is not None and not (np.isfinite(load_factor) and load_factor != 0):
        raise InputError(f"load_factor = {load_factor!r}: a finite, non-zero target")
    if max_step is not None and not max_step >= 1:
        raise InputError(f"max_step = {max_step!r}: a factor >= 1 of the first step, or None")
    levels = _levels(at)
    for name, value in (("step_rotation", step_rotation), ("step_angle", step_angle)):
        if not (value is None or (np.isfinite(value) and value >= 0)):
            raise InputError(f"{name} = {value!r}: a limit >= 0 (0 or None: none)")
    check_constrained(model)
    t0 = time.perf_counter()
    if system is None:
        system = SerialSystem(model, linear_solver=linear_solver, threads=threads)
    counters = system.counters
    free = system.free
    k = None if dof is None else np.searchsorted(free, dof)
    target = float(target_iterations or TARGET_ITERATIONS[newton])
    solver = Newton(newton, tol=rtol, max_iter=max_iter, dtol=dtol, diverge=1e3, counters=counters,
                    line_search=line_search)
    e = (model.e0 if e_start is None else np.asarray(e_start, dtype=float)).copy()
    x = np.append(e, 0.0)
    fixed, values = prescribed_values(model, 0.0)
    x[fixed] = values

    def tangent(x):
        """Linearise at x; a = K_t^-1 q and the inertia of that factorisation."""
        system.linearize(x[:-1], Terms(stiffness=1.0, load=x[-1]))
        a = system.solve(load_vector(model, system, x[:-1]))
        return a, system.negative_pivots

    def watched(x):
        return None if dof is None else x[dof] - model.e0[dof]

    grad = (free % 12) >= 3  # the gradient coordinates among the free ones
    with _threads.of(system):
        a, neg = tangent(x)
        full_a = np.zeros(model.n_dof)
        full_a[free] = a
        full_a[fixed] = model.fixed_values - model.e0[fixed]
        w = _weights(model, free)
        # the first increment: of the load factor (arc-length, load) or of the displacement
        goal = displacement if control == "displacement" else load_factor
        dlam0 = (load_factor if load_factor is not None else 1.0) / steps
        dlam_max = abs(dlam0)
        if rotation_limit:
            lim = first_increment(model, full_a, rotation_limit)
            dlam0 = np.copysign(min(abs(dlam0), lim), dlam0)
        if control == "arc-length":
            psi2 = CONSTRAINTS[constraint] * float(a @ (w * a))
            size0 = abs(dlam0) * np.sqrt(a @ (w * a) + psi2)
            make = lambda size: ArcLength(w, size, psi2)  # noqa: E731
        elif control == "displacement":
            size0 = displacement / steps
            if rotation_limit and abs(a[k]) > 0:
                size0 = np.copysign(min(abs(size0), abs(lim * a[k])), size0)
            make = lambda size: Displacement(k, size)  # noqa: E731
        else:
            size0 = dlam0
            make = lambda size: Load(size)  # noqa: E731
        steps_cap = abs(load_factor or 1.0) / steps / abs(size0) if control == "load" else None
        with np.errstate(over="ignore"):
            force_scale = 1e-3 * abs(dlam0) * float(np.linalg.norm(model.external_forces(e)))
        if not np.isfinite(force_scale):
            raise SolverError(f"the loads are far too large: their norm overflows ({input_scale(model)})")
        size = size0
        report = progress_reporter(progress, abs(load_factor or 1.0), "path", unit="load")
        states, lams, pivots, its, history = [x[:-1].copy()], [x[-1]], [neg], [0], []
        landed = []  # indices of the states on the requested levels
        last = None  # the last step's increment (du on the free coordinates, dlambda)
        prev_inc = None
        in_row, converged, stopped = 0, True, "max_steps"
        try:
            while len(states) <= max_steps:
                # landing: clip load and displacement steps at their own target
                if control == "load":
                    size = np.copysign(min(abs(size), abs(size0) * steps_cap, abs(load_factor - x[-1])), size)
                    ahead = [lv - x[-1] for lv in levels
                             if (lv - x[-1]) * size > 0 and abs(lv - x[-1]) > 1e-12 * abs(lv)]
                    if ahead:
                        size = np.copysign(min(abs(size), min(abs(d) for d in ahead)), size)
                elif control == "displacement":
                    size = np.copysign(min(abs(size), abs(displacement) / steps,
                                           abs(displacement - watched(x))), size)
                if control == "arc-length":  # at most 1/steps of the target load a step (on stiff paths)
                    size = min(size, dlam_max * np.sqrt(a @ (w * a) + psi2))
                if step_rotation:  # no predictor turns a nodal gradient by more than step_rotation
                    g = float(np.abs(a[grad]).max(initial=0.0))
                    if g > 0:
                        top = step_rotation / g  # of the load factor
                        if control == "arc-length":
                            size = min(size, top * np.sqrt(a @ (w * a) + psi2))
                        elif control == "load":
                            size = np.copysign(min(abs(size), top), size)
                        else:
                            size = np.copysign(min(abs(size), top * abs(a[k])), size)
                con = make(size)
                sign = 1.0
                if last is not None and control == "arc-length":
                    sign = 1.0 if last[0] @ (w * a) + psi2 * last[1] >= 0 else -1.0
                elif control == "arc-length" and load_factor is not None and load_factor < 0:
                    sign = -1.0
                ok, x_new, result = _step(model, system, solver, x, a, con, sign, force_scale)
                if ok and control == "arc-length" and abs(x_new[-1] - x[-1]) > 2.0 * dlam_max:
                    ok = False  # a jump to another branch along a stiff direction: refused
                history.append({"load_factor": float(x_new[-1]), "residuals": result.residuals if result else [],
                                "converged": ok})
                n_its = result.iterations if ok else 0
                # a requested level crossed before the target: land on it, the path goes on from it
                level = _level_crossed(levels, x[-1], x_new[-1]) if ok and control != "load" else None
                if level is not None and load_factor is not None and _crossed(x[-1], x_new[-1], load_factor) \
                        and abs(load_factor - x[-1]) <= abs(level - x[-1]):
                    level = None  # the target comes first
                if level is not None:
                    ok, x_land, res2 = _land(model, system, solver, x, x_new, Load(level - x[-1]), dof, force_scale,
                                             history)
                    if ok:
                        x_new = x_land
                        n_its += res2.iterations
                if not ok:
                    in_row += 1
                    counters.cutbacks += 1
                    if in_row > max_cuts:
                        converged = False
                        stopped = "not converged"
                        if raise_on_failure:
                            res = history[-1]["residuals"]
                            hint = ("; the residual is not finite before any correction: check the loads and "
                                    f"prescribed values ({input_scale(model)})" if res and not np.isfinite(res[0]) else "")
                            raise ConvergenceError(
                                f"path step from load factor {x[-1]:.6g} did not converge after {max_cuts} step cuts "
                                f"in a row (last residuals {', '.join(f'{r:.3e}' for r in res[-4:])}){hint}",
                                history)
                        break
                    size = size / 2.0
                    system.release()
                    a, _ = tangent(x)
                    continue
                in_row = 0
                # a target crossed by this step: land on it from the state before
                crossed = None
                if level is None and load_factor is not None and control != "load" \
                        and _crossed(x[-1], x_new[-1], load_factor):
                    crossed = Load(load_factor - x[-1])
                elif (level is None and displacement is not None and control != "displacement"
                      and _crossed(watched(x), watched(x_new), displacement)):
                    crossed = Displacement(k, displacement - watched(x))
                if crossed is not None:
                    ok2, x_land, res2 = _land(model, system, solver, x, x_new, crossed, dof, force_scale, history)
                    if ok2:
                        x_new = x_land
                        n_its += res2.iterations
                    stopped = "load_factor" if isinstance(crossed, Load) else "displacement"
                elif control == "load" and abs(x_new[-1] - load_factor) <= 1e-12 * abs(load_factor):
                    stopped = "load_factor"
                elif control == "displacement" and abs(watched(x_new) - displacement) <= 1e-12 * abs(displacement):
                    stopped = "displacement"
                last = (x_new[:-1][free] - x[:-1][free], x_new[-1] - x[-1])
                x = x_new
                counters.steps += 1
                for load in model.dependent_loads:
                    load.commit(x[:-1])
                on = [lv for lv in levels if abs(x[-1] - lv) <= 1e-12 * abs(lv)]
                if on:  # on a requested level up to round-off: exactly on it
                    x[-1] = on[0]
                    fixed, values = prescribed_values(model, on[0])
                    x[fixed] = values
                    landed.append(len(states))
                a, neg = tangent(x)  # the next predictor, and this state's inertia
                states.append(x[:-1].copy())
                lams.append(float(x[-1]))
                pivots.append(neg)
                its.append(n_its)
                if callback is not None:
                    callback(x[-1], x[:-1])
                report(abs(x[-1]), n_its)
                if stopped != "max_steps":
                    break
                size *= step_factor(result.iterations, target)
                if step_angle and control == "arc-length" and prev_inc is not None:
                    turn = _turn(prev_inc, last, w, psi2)
                    if turn > step_angle:  # the path bends (a limit point): shorter steps
                        size *= step_angle / turn
                prev_inc = last
                if max_step is not None:
                    size = np.copysign(min(abs(size), max_step * abs(size0)), size)
        finally:
            report.close()
    check_state(model, np.array(states), "the equilibrium path", stresses=isinstance(system, SerialSystem))
    if stopped == "max_steps":
        goal = (f"load factor {load_factor:g}" if load_factor is not None else f"displacement {displacement:g}")
        warnings.warn(f"the path stopped after max_steps = {max_steps} steps at load factor {lams[-1]:.6g}, short "
                      f"of its target ({goal}): raise max_steps, or use larger steps (steps=)", RuntimeWarning,
                      stacklevel=2)
    return PathResult(model, np.array(lams), np.array(states), pivots, its, history, converged, stopped,
                      control, dof, time.perf_counter() - t0, counters.copy(), at=landed)


def _turn(inc1, inc2, w, psi2):
    """The angle [deg] between two arc-length increments (du, dlambda) in the constraint's norm."""
    (du1, dl1), (du2, dl2) = inc1, inc2
    n1 = np.sqrt(du1 @ (w * du1) + psi2 * dl1 * dl1)
    n2 = np.sqrt(du2 @ (w * du2) + psi2 * dl2 * dl2)
    if not (n1 > 0 and n2 > 0):
        return 0.0
    c = (du1 @ (w * du2) + psi2 * dl1 * dl2) / (n1 * n2)
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


def _levels(at):
    """The requested load factors as a sorted list of distinct finite non-zero numbers."""
    if at is None:
        return []
    try:
        values = np.atleast_1d(np.asarray(at, dtype=float)).ravel()
    except (TypeError, ValueError):
        raise InputError(f"at = {at!r}: expected load factors (numbers)") from None
    if not np.all(np.isfinite(values)) or np.any(values == 0):
        raise InputError(f"at = {at!r}: load factors must be finite and non-zero (the start is state 0)")
    return sorted(set(values.tolist()))


def _level_crossed(levels, before, after):
    """The requested level a step from load factor ``before`` to ``after`` crosses first, or None."""
    hit = [lv for lv in levels if _crossed(before, after, lv)]
    return min(hit, key=lambda lv: abs(lv - before)) if hit else None


def _crossed(before, after, goal):
    return (before - goal) * (after - goal) <= 0 and after != before and before != goal


def _land(model, system, solver, x, x_new, constraint, dof, force_scale, history):
    """A load or displacement step from x onto a target the step to x_new crossed, started
    between them (:func:`_interpolate`); recorded in ``history``. Returns (converged, the
    landed [e, lambda], the NewtonResult)."""
    ok, x_land, result = _step(model, system, solver, x, None, constraint, 1.0, force_scale,
                               guess=_interpolate(x, x_new, constraint, dof))
    history.append({"load_factor": float(x_land[-1]), "residuals": result.residuals, "converged": ok,
                    "landing": True})
    return ok, x_land, result


def _interpolate(x, x_new, constraint, dof):
    """The state between x and x_new where the landing constraint holds, linearly."""
    if isinstance(constraint, Load):
        t = constraint.size / (x_new[-1] - x[-1])
    else:
        t = constraint.size / (x_new[dof] - x[dof])
    return x + t * (x_new - x)


def _step(model, system, solver, x, a, constraint, sign, force_scale, guess=None):
    """One path step from the converged x (its tangent held, a = K_t^-1 q): predictor, then
    Newton; ``guess``: a start instead of the predictor (``a`` None). Returns (converged,
    the new [e, lambda], the NewtonResult or None)."""
    problem = PathProblem(model, system, x, constraint, a=a, force_scale=force_scale)
    x_new = x.copy()
    if guess is not None:  # the held matrix is not x's: the problem forms its own direction
        x_new[:] = guess
    else:
        try:
            dlam = constraint.predict(a, sign)
        except SolverError:
            return False, x.copy(), None
        x_new[:-1][system.free] += dlam * a
        x_new[-1] += dlam
    fixed, values = prescribed_values(model, x_new[-1])
    x_new[fixed] = values
    result = solver.solve(problem, x_new)
    ok = result.converged
    if ok and guess is None and isinstance(constraint, ArcLength):
        # the step must go on along the path, not back: its increment makes an angle below 90
        # degrees with the predictor (a corrector that converged behind the start is refused)
        du = x_new[:-1][system.free] - x[:-1][system.free]
        ok = sign * (du @ (constraint.w * a) + constraint.psi2 * (x_new[-1] - x[-1])) > 0
    return ok, x_new, result
