"""Static equilibrium F_e(e) = lambda F_ext(e): Newton-Raphson with adaptive load steps and
cut-back."""
import time

import numpy as np

from ..constraints import free_rigid_modes
from ..errors import ConstraintError, ConvergenceError, InputError, SolverError
from ..results import StaticResult
from .checks import NonFiniteError, check_state, input_scale
from .linear import threads as _threads
from .newton import Newton
from .progress import progress_reporter
from .steps import ROTATION_LIMIT, TARGET_ITERATIONS, first_increment, load_vector, step_factor
from .system import SerialSystem, Terms, check_positive_int, prescribed_values

_prescribed = prescribed_values  # the former name


def check_load_steps(steps, rtol=1e-8, name="steps"):
    """The number of load steps as an int, or InputError when a step 1/steps of the load lies
    below Newton's relative tolerance ``rtol``: such a step is converged before any correction
    and cannot change the state (at most 1/rtol steps)."""
    steps = check_positive_int(name, steps)
    if steps * rtol > 1.0:
        raise InputError(f"{name} = {steps}: a load step of 1/{steps} of the load lies below the Newton tolerance "
                         f"rtol = {rtol:g} and would not change the state; use at most {int(1.0 / rtol)} steps")
    return steps


def check_constrained(model):
    """Raise ConstraintError if the fixed coordinates leave rigid-body motion free."""
    k = free_rigid_modes(model.e0, model.fixed_dofs)
    if k:
        raise ConstraintError(
            f"static problem has {k} free rigid-body mode(s): fix more coordinates "
            "(e.g. model.fix(nodes, 'r') on a support edge), or solve a dynamic or modal problem")


class StaticProblem:
    """R(e) = F_e(e) - lambda F_ext(e) on the free coordinates at load factor ``lam``: the
    Newton problem of one load step (see :mod:`ancf.solvers.newton`). The unknown is the full
    coordinate vector e (its free part changes). A subclass adds equations and unknowns by
    overriding :meth:`residual` and :meth:`border` (e.g. Lagrange multipliers)."""

    def __init__(self, model, system, lam):
        self.model, self.system, self.lam = model, system, lam
        self.free = system.free

    def terms(self):
        return Terms(stiffness=1.0, load=self.lam)

    def border(self, e):
        """Extra rows/columns of the iteration matrix (:class:`~ancf.solvers.system.Border`), or None."""
        return None

    def residual(self, e):
        F = self.system.forces(e)
        Fext = self.model.external_forces(e, self.lam)
        R = (F - Fext)[self.free]
        return R, max(np.linalg.norm(Fext), np.linalg.norm(F), 1e-30)

    def linearize(self, e):
        self.system.linearize(e, self.terms(), self.border(e))

    def has_tangent(self):
        return self.system.linearized is not None

    def solve(self, rhs):
        return self.system.solve(rhs)

    def update(self, e, du):
        e[self.free] += du
        return np.abs(du).max() / max(1.0, np.abs(e).max())


def solve_static(model, steps=1, linear=False, rtol=1e-8, dtol=1e-12, max_iter=30, max_cuts=12,
                 callback=None, e_start=None, system=None, linear_solver=None, threads=None, newton="full",
                 progress=None, raise_on_failure=True, backend=None, adaptive=True, line_search=False,
                 target_iterations=None, max_iter_adaptive=None, rotation_limit=None):
    """Solve the static problem of ``model``; see :meth:`ancf.Model.solve_static`.

    Newton on the exact tangent (elastic plus load stiffness; ``newton="full"``, the default,
    refreshes it every iteration, "auto" keeps a factorisation while it converges fast: thin
    plates in large rotation overshoot after a stale correction, and full Newton ran the static
    cases of benchmarks/bench_defaults.py 1.0-1.25x faster) for load
    factors from 0 to 1; converged when ||R_free|| <= rtol max(||F_ext||, ||F_e||), or when the
    Newton increment reaches round-off, ||du||_inf <= dtol max(1, |e|_inf), with the residual
    below sqrt(rtol) (absolute coordinates resolve positions to ~1e-16 of the model size,
    which bounds the attainable residual of stiff thin plates under small loads).

    Steps (``adaptive=True``, the default): the first is 1 / ``steps``, or less if its linear
    predictor would change a nodal gradient by more than ``rotation_limit`` (about a rotation
    in rad; :func:`~ancf.solvers.steps.first_increment`; default
    :data:`~ancf.solvers.steps.ROTATION_LIMIT` with ``steps=1``, none when a number of steps is
    asked for, 0: none); after a converged step of n Newton
    corrections the next is scaled by :func:`~ancf.solvers.steps.step_factor` (n against
    ``target_iterations``, default by strategy, :data:`~ancf.solvers.steps.TARGET_ITERATIONS`):
    it grows after easy steps and shrinks after hard ones, never beyond 1 / ``steps``. A step that fails
    (residual growth, non-finite values, singular tangent, ``max_iter`` corrections, or, once
    a step has been cut, ``max_iter_adaptive`` corrections, default 3 ``target_iterations``)
    is halved from the last converged state, at most ``max_cuts`` times in a row and never
    below 2^-``max_cuts`` of the first step (near a limit point); then
    :class:`ConvergenceError` (or, with ``raise_on_failure=False``, the last converged state
    with ``converged = False``). ``adaptive=False``: the former fixed steps lambda = i / steps,
    halved on failure and never grown again, at most ``max_cuts`` halvings in all.
    ``line_search``: backtracking on the residual norm in every Newton iteration
    (:class:`~ancf.solvers.newton.Newton`).

    ``system``: a :class:`~ancf.solvers.system.System` (default a
    :class:`~ancf.solvers.system.SerialSystem` with ``linear_solver`` and ``threads``;
    :class:`ancf.petsc.DistributedSystem` for distributed assembly); ``newton``: "auto",
    "full" or "modified" (:mod:`ancf.solvers.newton`); ``callback(lam, e)`` after each
    converged step; ``progress``: True for a progress bar, or ``progress(lam, iterations)``
    after each converged step. ``backend``: the former spelling of ``linear_solver``.
    """
    steps = check_load_steps(steps, rtol)
    check_constrained(model)
    t0 = time.perf_counter()
    if system is None:
        system = SerialSystem(model, linear_solver=linear_solver or backend, threads=threads)
    counters = system.counters
    serial = isinstance(system, SerialSystem)  # a distributed one holds only its share of the elements
    with _threads.of(system):
        if linear:
            e = model.e0 + system.solve_linear()
            check_state(model, e, "the linear solution", linear=True, stresses=serial)
            counters.steps += 1
            return StaticResult(model, e, [], [1.0], True, time.perf_counter() - t0, counters.copy(), linear=True)
        solver = Newton(newton, tol=rtol, max_iter=max_iter, dtol=dtol, diverge=1e3, counters=counters,
                        line_search=line_search)
        target = float(target_iterations or TARGET_ITERATIONS[newton])
        short = max(int(max_iter_adaptive or 3 * target), 1)
        report = progress_reporter(progress, 1.0, "static", unit="load")
        e = (model.e0 if e_start is None else np.asarray(e_start, dtype=float)).copy()
        history, lams = [], []
        lam, dlam, cuts, in_row = 0.0, 1.0 / steps, 0, 0
        if rotation_limit is None:
            rotation_limit = ROTATION_LIMIT if steps == 1 else 0.0
        if adaptive and rotation_limit:
            dlam = min(dlam, _first_increment(model, system, e, rotation_limit))
        # adaptive steps grow again after each converged step, so cuts in a row alone do not
        # bound the work: near a limit point the steps would shrink towards zero without end
        dlam_floor = dlam * 2.0 ** -max_cuts
        converged = True
        try:
            while lam < 1.0 - 1e-14:
                lam_try = min(1.0, lam + dlam)
                if lam_try <= lam:  # a step below the round-off of the load factor
                    raise ConvergenceError(f"Newton did not converge beyond load factor {lam:.6g}: the load step "
                                           f"({dlam:.3g}) fell below its round-off; check the loads and the "
                                           f"prescribed values ({input_scale(model)})", history)
                e_try = e.copy()
                fixed, values = prescribed_values(model, lam_try)
                e_try[fixed] = values
                # once a step has had to be cut, a step that needs many more corrections than
                # the target fails early: halving it is cheaper than iterating on
                solver.max_iter = min(max_iter, short) if adaptive and cuts else max_iter
                result = solver.solve(StaticProblem(model, system, lam_try), e_try)
                history.append({"load_factor": lam_try, "residuals": result.residuals,
                                "converged": result.converged})
                if result.converged:
                    e, lam = e_try, lam_try
                    lams.append(lam)
                    counters.steps += 1
                    for load in model.dependent_loads:
                        load.commit(e)
                    if callback is not None:
                        callback(lam, e)
                    report(lam, result.iterations)
                    in_row = 0
                    if adaptive:
                        dlam = min(dlam * step_factor(result.iterations, target), 1.0 / steps)
                else:
                    cuts += 1
                    in_row += 1
                    counters.cutbacks += 1
                    system.release()
                    too_small = adaptive and dlam / 2.0 < dlam_floor
                    if (in_row if adaptive else cuts) > max_cuts or too_small:
                        if not raise_on_failure:
                            converged = False
                            break
                        why = (f"the load step fell below 2^-{max_cuts} of the first ({dlam:.3g}; a limit "
                               "point or an instability? solve_path follows a path through it)" if too_small
                               else f"after {max_cuts} step cuts")
                        raise _failure(model, system, e, lam, lam_try, result, why, history)
                    dlam /= 2.0
        finally:
            report.close()
        check_state(model, e, "the static solution", stresses=serial)
    return StaticResult(model, e, history, lams, converged, time.perf_counter() - t0, counters.copy())


def _first_increment(model, system, e, limit):
    """The first load increment by :func:`~ancf.solvers.steps.first_increment`: the tangent at
    the start (held for Newton's first correction) and one substitution with the load vector."""
    system.linearize(e, Terms(stiffness=1.0, load=0.0))
    a = np.zeros(model.n_dof)
    try:
        a[system.free] = system.solve(load_vector(model, system, e))
    except NonFiniteError:
        raise
    except SolverError:
        system.release()
        return np.inf
    fixed = model.fixed_dofs
    a[fixed] = model.fixed_values - model.e0[fixed]
    return first_increment(model, a, limit)


def _failure(model, system, e, lam, lam_try, result, why, history):
    """The error that ends a static solve whose step from the converged state e at load factor
    ``lam`` to ``lam_try`` failed for good: the input that likely caused it where the failure
    shows one, else a ConvergenceError."""
    moved = lam > 0.0
    last = ", ".join(f"{r:.3e}" for r in result.residuals[-4:])
    if result.error is not None and result.iterations == 0 and not moved:
        return SolverError(f"Newton could not start at load factor {lam_try:.6g}: {result.error}")
    if not np.isfinite(result.residuals[0]):
        with np.errstate(all="ignore"):
            F = system.forces(e)
        where = f"the state at load factor {lam:.6g}" if moved else "the initial state"
        if not np.all(np.isfinite(F)):
            return SolverError(f"the elastic forces at {where} are not finite: check the material parameters, "
                               "ply angles and thickness")
        return SolverError(f"the residual at load factor {lam_try:.6g} is not finite before any correction (an "
                           f"overflow or an inverted element): check the loads and prescribed values "
                           f"({input_scale(model)})")
    cause = f"; the last tangent: {result.error}" if result.error is not None else ""
    return ConvergenceError(f"Newton did not converge at load factor {lam_try:.6g} {why} (last residuals {last}"
                            f"{cause}); use more load steps or check the loads and constraints", history)
