"""The Newton iteration, in one place for statics, time steps (and later path following).

A *problem* is the nonlinear system R(x) = 0 of one load or time step; it provides

- ``residual(x)`` -> (R, ref): the residual on the unknowns and its reference magnitude
  (convergence is ||R|| <= tol ref);
- ``linearize(x)``: the iteration matrix at x, assembled into the problem's
  :class:`~ancf.solvers.system.System` and held there for the next solves (only when a
  correction follows, so a converged iterate never pays for a tangent);
- ``has_tangent()``: whether the system holds an iteration matrix the problem accepts (the
  right step size, ...);
- ``solve(rhs)``: the correction S dx = rhs with the held matrix;
- ``update(x, dx)`` -> float: applies dx in place and returns the size of the change of the
  coordinates relative to their magnitude (round-off: converged stagnation).

Strategies for the iteration matrix (``strategy=``):

- ``"full"``: a new tangent every iteration (quadratic convergence, one factorisation each);
- ``"modified"``: the held factorisation is kept (also across steps) and refreshed only when
  an iteration reduces the residual by less than half;
- ``"auto"`` (default of the time integrators): the held factorisation is kept (also across
  steps) while it converges fast enough to be cheaper than a new one, refreshed as soon as it
  does not. With the contraction rho = r_k / r_(k-1) of the last iteration (at a step's first
  iteration: the last rate of the step before), the stale matrix needs
  n = log(r / (tol ref)) / log(1 / rho) more iterations; a new tangent costs ``refresh_cost``
  iterations' worth of work (tangent assembly and factorisation against a residual and a
  substitution) plus about two quadratic iterations. The matrix is refreshed when n exceeds
  that, or when n would exceed the iterations left. The default price grows with the number
  of unknowns N, 4 log10(N) - 4 within [3, 15] (measured on plates: 3-6 below 400 unknowns,
  where the per-call overheads of both sides are alike, 11-15 from 1,000 to 13,000 unknowns,
  where the tangent kernel and the factorisation dominate). Once a held matrix has increased
  the residual within a solve (a stale correction that overshoots, as thin shells in large
  rotation do after every fresh step), every further correction of that solve takes a new
  tangent: full Newton for the rest of it.

``line_search=True`` (off by default) scales a correction dx by s where the residual is
orthogonal to it, g(s) = dx . R(x + s dx) = 0 (for a conservative static problem g is the
derivative of the potential energy along dx: the energy line search of Crisfield 1991, sect.
9.5): s = 1 is kept when |g(1)| <= 0.8 |g(0)| or g(1) < 0, else s comes from regula falsi
on [0, 1] (Illinois), at most ``max_backtracks`` residual evaluations; the residual of the
accepted point is the next iteration's, so a full step costs nothing extra.

Full Newton evaluates forces and tangent of an iterate in one kernel call (the system's
``prefetch``) where the iterate will need the tangent: every iterate but one that quadratic
convergence predicts converged. The forces alone cost 0.2-0.4 of forces and tangent, so this
saves that fraction of a kernel call per correction; a wrong prediction costs nothing more
than before (forces now, the tangent in a second call).

Every strategy ends a converged solve with one more correction by the held factorisation
from the last (already evaluated) residual, when that factorisation has just reduced the
residual: a substitution only, which takes a linearly converging iteration from the tolerance
to about rho times it and costs nothing else.
All decisions depend on residuals only (not on timings), so a run is reproducible bit for bit.
"""
import numpy as np

from ..errors import InputError, SolverError
from .checks import NonFiniteError

STRATEGIES = ("full", "modified", "auto")


class NewtonResult:
    """``converged``, the relative residual norms ``residuals`` (one per evaluation, the first
    before any correction), ``iterations`` (corrections applied), ``tangents`` (iteration
    matrices assembled), ``error``: the SolverError that ended the iteration (a singular
    iteration matrix), or None."""

    def __init__(self, converged, residuals, iterations, tangents, error=None):
        self.converged = converged
        self.residuals = residuals
        self.iterations = iterations
        self.tangents = tangents
        self.error = error

    def __repr__(self):
        state = "converged" if self.converged else "not converged"
        return (f"NewtonResult({state}, {self.iterations} iterations, {self.tangents} tangents, "
                f"last residual {self.residuals[-1]:.2e})")


class Newton:
    """Newton-Raphson on a problem's R(x) = 0 (see the module docstring).

    ``tol``: relative residual; converged also when a correction changes the coordinates by no
    more than ``dtol`` of their magnitude (round-off) with the residual below ``stall_tol``
    (default sqrt(tol); inf accepts round-off corrections whatever the residual, for
    problems without a force scale such as a free body in uniform motion);
    ``max_iter``: corrections; ``diverge``: a residual above ``diverge`` times max(first,
    1e-3) after three iterations is divergence (None: only non-finite values are);
    ``refresh_cost``: "auto"'s price of a new tangent in iterations (default by the number
    of unknowns, :meth:`default_refresh_cost`); ``counters``: a
    :class:`~ancf.solvers.system.Counters` whose ``iterations`` it advances; ``line_search``:
    the energy line search along every correction (see the module docstring), at most
    ``max_backtracks`` further residual evaluations per correction.
    """

    QUADRATIC = 2.0  # auto: iterations a new tangent needs from a residual near convergence
    fuse = True  # full: forces and tangent of an iterate in one kernel call (module docstring)

    @staticmethod
    def default_refresh_cost(n):
        """auto's price of a new tangent in iterations for n unknowns (see the module docstring)."""
        return float(np.clip(4.0 * np.log10(max(n, 1)) - 4.0, 3.0, 15.0))

    def __init__(self, strategy="full", tol=1e-8, max_iter=30, dtol=1e-12, diverge=None, refresh_cost=None,
                 counters=None, stall_tol=None, line_search=False, max_backtracks=4):
        if strategy not in STRATEGIES:
            raise InputError(f"newton = {strategy!r}: expected one of {', '.join(STRATEGIES)}")
        if not (np.isfinite(tol) and tol > 0):
            raise InputError(f"newton tolerance = {tol!r}: must be a positive number")
        if int(max_iter) != max_iter or max_iter < 1:
            raise InputError(f"max_iter = {max_iter!r}: must be a positive integer")
        self.strategy = strategy
        self.tol, self.max_iter, self.dtol, self.diverge = tol, int(max_iter), dtol, diverge
        self.refresh_cost = None if refresh_cost is None else float(refresh_cost)
        self._price = self.refresh_cost
        self.stall_tol = np.sqrt(tol) if stall_tol is None else stall_tol
        self.counters = counters
        self.line_search = bool(line_search)
        self.max_backtracks = int(max_backtracks)
        self.backtracks = 0  # line-search reductions taken (all solves)
        self.rate = 0.0  # the last contraction of a stale correction (auto, carried across solves)

    # the state that decides the next solve's first iteration (saved in checkpoints)
    def state(self):
        return {"rate": self.rate}

    def set_state(self, state):
        self.rate = float(state.get("rate", 0.0))

    def _stale_too_slow(self, it, r, rho, ref):
        """auto: would the held matrix need more iterations than a new one costs?"""
        if rho >= 1.0:
            return True
        if rho <= 0.0:
            return False
        n = np.log(max(r / (self.tol * ref), 1.0)) / np.log(1.0 / rho)
        return n > self._price + self.QUADRATIC or it + n > self.max_iter - 1

    def solve(self, problem, x):
        """Iterate on x in place; returns a :class:`NewtonResult`."""
        system = getattr(problem, "system", None) if self.strategy == "full" else None
        try:
            return self._solve(problem, x, system)
        finally:
            if system is not None:
                system.prefetch = False

    def _tangent_expected(self, hist):
        """Full Newton: will the state of the next residual need a tangent? Yes unless quadratic
        convergence predicts it converged: r_(k+1) ~ r_k^3 / r_(k-1)^2 below the tolerance."""
        if not self.fuse or len(hist) < 2 or hist[-2] <= 0.0:
            return self.fuse
        return hist[-1] ** 3 / hist[-2] ** 2 > self.tol

    def _solve(self, problem, x, system):
        hist = []
        tangents = 0
        small = False
        r_prev = None
        fresh = False  # the held matrix was formed at the last iterate
        pending = None  # the residual at x, already evaluated by the line search
        self._stale_failed = False  # auto: a held matrix has increased the residual in this solve
        for it in range(self.max_iter + 1):
            if system is not None and pending is None:  # one kernel call for forces and tangent
                system.prefetch = self._tangent_expected(hist)
            with np.errstate(over="ignore", invalid="ignore"):  # an overflow fails the iteration below
                R, ref = problem.residual(x) if pending is None else pending
            pending = None
            if self.refresh_cost is None:
                self._price = self.default_refresh_cost(len(R))
            with np.errstate(over="ignore", invalid="ignore"):
                r = float(np.linalg.norm(R))
            if not (np.isfinite(r) and np.isfinite(ref)):  # an overflowing reference would accept anything
                hist.append(float("nan"))
                return NewtonResult(False, hist, it, tangents)
            hist.append(r / ref)
            if self.diverge is not None and len(hist) > 3 and hist[-1] > self.diverge * max(hist[0], 1e-3):
                return NewtonResult(False, hist, it, tangents)
            if small and r <= self.stall_tol * ref:  # corrections at round-off
                return NewtonResult(True, hist, it, tangents)
            if r <= self.tol * ref:
                if r_prev is not None and r < r_prev:  # the held matrix has just reduced the residual
                    self._final_correction(problem, x, R)
                return NewtonResult(True, hist, it, tangents)
            if it == self.max_iter:
                break
            if self._needs_tangent(problem, it, r, r_prev, ref, fresh):
                problem.linearize(x)  # a tangent at this iterate
                tangents += 1
                fresh = True
                self.rate = 0.0  # the new matrix's stale rate is yet unknown
            else:
                if r_prev is not None and not fresh:
                    self.rate = r / r_prev
                fresh = False
            r_prev = r
            try:
                dx = problem.solve(-R)
            except NonFiniteError:  # a NaN matrix at a finite residual: a defect of the input
                raise
            except SolverError as exc:
                return NewtonResult(False, hist, it, tangents, error=exc)
            if not np.all(np.isfinite(dx)):
                return NewtonResult(False, hist, it, tangents)
            if self.line_search:
                pending, small = self._search(problem, x, dx, R)
            else:
                small = problem.update(x, dx) <= self.dtol
            if self.counters is not None:
                self.counters.iterations += 1
        return NewtonResult(False, hist, self.max_iter, tangents)

    def _search(self, problem, x, dx, R0):
        """Apply s dx with s from the energy line search (module docstring); returns the
        residual at the new x and whether the applied change was at round-off."""
        x0 = np.array(x, copy=True)
        g0 = float(np.dot(dx, R0))
        lo, g_lo = 0.0, g0
        hi, g_hi = None, None
        s, side = 1.0, 0
        for k in range(self.max_backtracks + 1):
            small = problem.update(x, s * dx if s != 1.0 else dx) <= self.dtol
            with np.errstate(over="ignore", invalid="ignore"):
                R1, ref1 = problem.residual(x)
            g = float(np.dot(dx, R1)) if np.all(np.isfinite(R1)) else np.inf
            if g0 >= 0 or abs(g) <= 0.8 * abs(g0) or (g < 0 and s == 1.0) or k == self.max_backtracks or small:
                return (R1, ref1), small
            if g < 0:  # still descending: the root lies above s
                lo, g_lo = s, g
                if side == -1:
                    g_hi *= 0.5  # Illinois: halve the weight of the end point kept twice
                side = -1
            else:
                hi, g_hi = s, (g if np.isfinite(g) else 1e3 * abs(g0))
                if side == 1:
                    g_lo *= 0.5
                side = 1
            s_new = lo - g_lo * (hi - lo) / (g_hi - g_lo)
            s = float(np.clip(s_new, lo + 0.05 * (hi - lo), hi - 0.05 * (hi - lo)))
            x[...] = x0
            self.backtracks += 1

    def _needs_tangent(self, problem, it, r, r_prev, ref, fresh):
        if self.strategy == "full" or not problem.has_tangent():
            return True
        if self.strategy == "modified":
            return r_prev is not None and r > 0.5 * r_prev
        # auto: the contraction of the held matrix, measured now or carried from the last step
        if self._stale_failed:
            return True
        if r_prev is None:
            return self._stale_too_slow(it, r, self.rate, ref)
        rho = r / r_prev
        if fresh:  # the held matrix is this step's tangent: keep it while it converges
            return rho >= 0.5
        if rho >= 1.0:  # a held matrix overshot: new tangents for the rest of this solve
            self._stale_failed = True
            return True
        return self._stale_too_slow(it, r, rho, ref)

    def _final_correction(self, problem, x, R):
        """One more correction from the last residual, by the held factorisation only."""
        if not problem.has_tangent():
            return
        try:
            dx = problem.solve(-R)
        except SolverError:
            return
        if np.all(np.isfinite(dx)):
            problem.update(x, dx)
