"""Constrained statics: F_int(q) - lambda_load F_ext(q) + G(q, t)^T lambda = 0, g(q, t) = 0.

Newton on [q (free coordinates), mu] with the symmetric indefinite iteration matrix
[[K_t - lambda_load K_L + sum_k lambda_k H_k, s G^T], [s G, 0]], the constraint rows scaled
by a stiffness s (the median diagonal of the plate's tangent) and lambda = s mu, so that
both blocks carry the same units and magnitude. Load steps scale the loads and the plate's
prescribed values; drivers are evaluated at ``time`` (their values ramp with the load
factor from t = 0). A redundant set of constraints is refused before the first step
(:meth:`ConstraintSet.check_redundancy`); a mechanism that can move without deforming makes
the matrix singular, reported as :class:`ancf.ConstraintError`.
"""
import time as _time

import numpy as np

from ..errors import ConstraintError, ConvergenceError, SolverError
from ..solvers.linear import threads as _threads
from ..solvers.newton import Newton
from ..solvers.progress import progress_reporter
from ..solvers.system import Border, Terms, check_positive_int, prescribed_values
from .results import MechanismStaticResult
from .system import MechanismSystem


class ConstrainedStaticProblem:
    """One load step (see the module docstring). Unknowns x = [q (all coordinates; the free
    ones change), mu (m)]."""

    def __init__(self, mech, system, lam, t, scale):
        self.mech, self.system, self.lam_load, self.t, self.s = mech, system, lam, t, scale
        self.cons = mech.constraints
        self.free = system.free
        self.nf = len(self.free)
        self.n = mech.n_dof

    def residual(self, x):
        q, mu = x[:self.n], x[self.n:]
        F = self.system.forces(q)
        Fext = self.mech.external_forces(q, self.lam_load, self.t)
        fc = self.s * self.cons.force(q, self.t, mu)[self.free]
        R = (F - Fext)[self.free] + fc
        g = self.s * self.cons.values(q, self.t)
        ref = max(np.linalg.norm(Fext), np.linalg.norm(F), np.linalg.norm(fc), 1e-30)
        return np.concatenate([R, g]), ref

    def linearize(self, x):
        q, mu = x[:self.n], x[self.n:]
        extra = self.cons.hessian_triplets(self.t, self.s * mu, self.system.colmap, self.nf)
        B = self.cons.jacobian_triplets(q, self.t, self.system.colmap, self.nf)
        B.data = self.s * B.data
        self.system.linearize(q, Terms(stiffness=1.0, load=self.lam_load), Border(B), extra=extra)

    def has_tangent(self):
        return self.system.linearized is not None

    def solve(self, rhs):
        return self.system.solve(rhs)

    def update(self, x, dx):
        x[self.free] += dx[:self.nf]
        x[self.n:] += dx[self.nf:]
        q = x[:self.n]
        return np.abs(dx[:self.nf]).max() / max(1.0, np.abs(q).max())


def stiffness_scale(mech, system):
    """The median diagonal of the plate's tangent at e0 on its free coordinates. [N/m]"""
    K = system.plate.K0
    d = np.abs(K.diagonal()[system.plate_free]) if len(system.plate_free) else np.ones(1)
    d = d[d > 0]
    return float(np.median(d)) if d.size else 1.0


def solve_static(mech, steps=1, linear=False, time=0.0, rtol=1e-8, dtol=1e-12, max_iter=30, max_cuts=12,
                 callback=None, e_start=None, system=None, linear_solver=None, threads=None, newton="auto",
                 progress=None, raise_on_failure=True):
    """Static equilibrium of a mechanism; see the module docstring and
    :func:`ancf.solvers.static.solve_static` for the options. ``time``: the time [s] at which
    drivers and timed loads are evaluated. ``linear=True``: one Newton correction from the
    initial state (the linearised problem). Returns a :class:`MechanismStaticResult`."""
    steps = check_positive_int("steps", steps)
    t0 = _time.perf_counter()
    system = system or MechanismSystem(mech, linear_solver=linear_solver, threads=threads)
    cons = mech.constraints
    counters = system.counters
    with _threads.of(system):
        q = (mech.e0 if e_start is None else np.asarray(e_start, dtype=float)).copy()
        cons.check_assembled(q, 0.0)
        cons.check_redundancy(q, 0.0, system.colmap)
        scale = stiffness_scale(mech, system)
        x = np.concatenate([q, np.zeros(cons.m)])
        _check_movable(mech, system, x, scale)
        strategy = "full" if linear else newton
        solver = Newton(strategy, tol=rtol, max_iter=1 if linear else max_iter, dtol=dtol, diverge=1e3,
                        counters=counters)
        report = progress_reporter(progress, 1.0, "static", unit="load")
        history, lams = [], []
        lam, dlam, cuts = 0.0, 1.0 / (1 if linear else steps), 0
        converged = True
        try:
            while lam < 1.0 - 1e-14:
                lam_try = min(1.0, lam + dlam)
                x_try = x.copy()
                fixed, values = prescribed_values(mech.plate, lam_try)
                x_try[fixed] = values
                problem = ConstrainedStaticProblem(mech, system, lam_try, lam_try * time, scale)
                if linear:
                    problem.linearize(x_try)
                    R, _ = problem.residual(x_try)
                    problem.update(x_try, problem.solve(-R))
                    result = None
                    ok = True
                else:
                    result = solver.solve(problem, x_try)
                    ok = result.converged
                    history.append({"load_factor": lam_try, "residuals": result.residuals, "converged": ok})
                if ok:
                    x, lam = x_try, lam_try
                    lams.append(lam)
                    counters.steps += 1
                    for load in mech.dependent_loads:
                        load.commit(x[:mech.n_dof])
                    if callback is not None:
                        callback(lam, x[:mech.n_dof].copy())
                    report(lam, 1 if result is None else result.iterations)
                else:
                    cuts += 1
                    counters.cutbacks += 1
                    system.release()
                    if cuts > max_cuts:
                        if not raise_on_failure:
                            converged = False
                            break
                        raise ConvergenceError(
                            f"Newton did not converge at load factor {lam_try:.6g} after {max_cuts} step cuts "
                            f"(last residuals {', '.join(f'{r:.3e}' for r in result.residuals[-4:])}); use more "
                            "load steps or check the loads, joints and drivers", history)
                    dlam /= 2.0
        finally:
            report.close()
    n = mech.n_dof
    result = MechanismStaticResult(mech, x[:n].copy(), scale * x[n:], history, lams, converged,
                                   _time.perf_counter() - t0, counters.copy(), time, system.negative_pivots)
    result.linear = bool(linear)
    return result


def _check_movable(mech, system, x, scale):
    """A clear error when the initial iteration matrix is singular: a body, a plate part or a
    joint free to move without deforming anything."""
    problem = ConstrainedStaticProblem(mech, system, 1.0, 0.0, scale)
    problem.linearize(x)
    try:
        system.factorize()
    except SolverError:
        system.release()
        raise ConstraintError(
            "static problem is singular: the mechanism can move without deforming anything (a free rigid body, a "
            "plate part held by nothing, or a joint motion no driver, spring or support resists); add joints, "
            "drivers, springs or fixed coordinates, or solve a dynamic problem") from None
