"""Time integrators of M e'' + C e' + F_e(e) = F_ext(t, e) (Eq. 22) as classes.

:class:`Integrator` holds the state (t, e, v, a), the energy bookkeeping and the counters;
``step(h)`` advances one step, ``run(t_end)`` to an end time (with output, checkpoints and
progress). One class per method:

- :class:`CentralDifference`: velocity Verlet, explicit, second order; M factorised once;
  warns when dt exceeds :func:`stable_step` and stops with :class:`ancf.errors.InstabilityError`
  when the motion diverges;
- :class:`RK45`: adaptive embedded Runge-Kutta (Dormand-Prince, SciPy) inside every step;
- :class:`GeneralizedAlpha`: Chung & Hulbert (1993) with spectral radius ``rho_inf``, Newton on
  the iteration matrix (1 - a_m) M + (1 - a_f) gamma h C + (1 - a_f) beta h^2 K_t, step halving
  when Newton fails;
- :class:`HHT`: Hilber-Hughes-Taylor, the generalized-alpha case a_m = 0, a_f in [0, 1/3];
- :class:`EnergyMomentum`: the energy-momentum scheme of Simo & Tarnow (1992): the midpoint
  rule (a_m = a_f = 1/2, beta = 1/4, gamma = 1/2) with the internal force replaced by the
  discrete gradient of the strain energy, F = int (dE/de at the midpoint)^T S((E_n +
  E_{n+1}) / 2) dV (:meth:`ancf.Model.algorithmic_forces`), so that F . (e_{n+1} - e_n) is
  exactly the strain-energy increment: total energy is conserved to the Newton tolerance, and
  linear and angular momentum exactly. ``method="generalized-alpha"`` with ``rho_inf = 1``
  (the default of :meth:`ancf.Model.integrate`) runs this scheme unless
  ``energy_conserving=False``.

The implicit step is a Newton problem (:mod:`ancf.solvers.newton`) on the unknowns
x = a_{n+1} of the free coordinates: ``residual`` and ``iteration_terms`` define it, ``border``
may append extra unknowns and equations (Lagrange multipliers of joints) to the iteration
matrix, and ``unknowns`` / ``accept`` split and commit x; a constrained (index-3,
Arnold & Bruels 2007) integrator overrides these four.

Constraints: fixed coordinates keep their values; ``prescribed={dof: f(t)}`` drives
coordinates. Energies each step: kinetic, strain, gravity potential, work of the other
external loads, dissipated by damping.
"""
import time
import warnings

import numpy as np

from ..constraints import Reduction
from ..errors import ConvergenceError, InputError, InstabilityError, SolverError, StabilityWarning
from ..results import TimeHistory
from .linear import factorize
from .linear import threads as _threads
from .newton import Newton
from .progress import progress_reporter
from .system import SerialSystem, Terms


class Dynamics:
    """The equations of motion without a solver: constrained coordinates (fixed and
    prescribed), external forces at time t, damping forces. ``M`` is the model's mass matrix."""

    def __init__(self, model, loads=None, prescribed=None, rayleigh=None, material_damping=0.0):
        self.model = model
        n = model.n_dof
        if model.material.rho <= 0:
            raise InputError("dynamics needs a density: Material(..., rho > 0)")
        self.M = model.mass_matrix()
        self.prescribed = dict(prescribed or {})
        for d in self.prescribed:
            if not (isinstance(d, (int, np.integer)) and 0 <= d < n):
                raise InputError(f"prescribed coordinate {d!r} does not exist (0..{n - 1})")
            if not callable(self.prescribed[d]):
                raise InputError(f"prescribed coordinate {d}: expected a function of time f(t)")
        fixed = set(model.fixed_dofs.tolist()) | set(self.prescribed)
        mask = np.ones(n, dtype=bool)
        mask[sorted(fixed)] = False
        self.free = np.flatnonzero(mask)
        self.fixed = np.array(sorted(fixed), dtype=np.int64)
        self.loads = loads
        if rayleigh is not None and len(rayleigh) != 2:
            raise InputError(f"rayleigh = {rayleigh!r}: expected (alpha, beta)")
        self.alpha, self.beta_r = (float(x) for x in rayleigh) if rayleigh is not None else (0.0, 0.0)
        self.eta = float(material_damping or 0.0)
        for name, val in (("rayleigh alpha", self.alpha), ("rayleigh beta", self.beta_r),
                          ("material_damping", self.eta)):
            if not (np.isfinite(val) and val >= 0):
                raise InputError(f"{name} = {val}: damping parameters must be finite and >= 0")
        self.F_grav = model.gravity_force
        self.F_other_const = model.constant_load - model.gravity_force
        self.fixed_values = dict(zip(model.fixed_dofs.tolist(), model.fixed_values.tolist()))
        self._K0 = None
        self._fixed_x = None
        if loads is not None:
            self._check_loads()

    def _check_loads(self):
        F = _evaluate_load(self.loads, 0.0, self.model.n_dof)
        if not np.all(np.isfinite(F)):
            raise InputError("time-dependent load: F(0) has non-finite values")

    @property
    def K0(self):
        if self._K0 is None:
            self._K0 = self.model.stiffness_matrix()
        return self._K0

    def constrained(self, t, h=1e-6):
        """Values, velocities and accelerations of the fixed and prescribed coordinates at t
        (prescribed: central differences of f with step ``h``)."""
        if self._fixed_x is None:
            x0 = np.array([self.fixed_values.get(d, self.model.e0[d]) for d in self.fixed.tolist()])
            where = {d: i for i, d in enumerate(self.fixed.tolist())}
            self._driven = [(where[d], f) for d, f in sorted(self.prescribed.items())]
            self._fixed_x = x0
        x = self._fixed_x.copy()
        v = np.zeros(len(self.fixed))
        a = np.zeros(len(self.fixed))
        for i, f in self._driven:
            x[i] = f(t)
            v[i] = (f(t + h) - f(t - h)) / (2 * h)
            a[i] = (f(t + h) - 2 * x[i] + f(t - h)) / (h * h)
        return x, v, a

    def external(self, t, e):
        """External forces other than gravity at time t (time-dependent + constant + dependent). [N]"""
        F = self.F_other_const.copy()
        for load in self.model.dependent_loads:
            F += load.force(e)
        if self.loads is not None:
            F += _evaluate_load(self.loads, t, len(e))
        return F

    @property
    def damped(self):
        return bool(self.alpha or self.beta_r or self.eta)

    def damping_force(self, v, e, system=None):
        """Rayleigh (alpha M + beta K0) v plus the Kelvin-Voigt material damping force. [N]"""
        if not self.damped:
            return 0.0
        f = self.alpha * (self.M @ v)
        if self.beta_r:
            f = f + self.beta_r * (self.K0 @ v)
        if self.eta:
            f = f + (system or self.model).viscous_forces(e, v, self.eta)
        return f

    def kinetic_energy(self, v):
        return 0.5 * float(v @ (self.M @ v))


def _evaluate_load(loads, t, n):
    if callable(loads):
        F = np.asarray(loads(t), dtype=float)
    else:  # a table (times, forces): linear interpolation
        try:
            times, forces = loads
        except (TypeError, ValueError):
            raise InputError("loads: expected a function F(t) or a table (times, forces)") from None
        forces = np.asarray(forces, dtype=float)
        if forces.ndim != 2 or forces.shape[0] != len(times):
            raise InputError(f"loads table: forces must have shape ({len(times)}, {n}), got {forces.shape}")
        F = np.array([np.interp(t, times, forces[:, j]) for j in range(forces.shape[1])])
    if F.shape != (n,):
        raise InputError(f"time-dependent load: expected a vector of {n} forces, got shape {F.shape}")
    return F


class Integrator:
    """Common base: the state (``t``, ``e``, ``v``, ``a``), the work of the non-gravity loads
    ``W_ext`` and of damping ``W_diss`` [J], ``counters`` (steps, cut-backs, iterations,
    factorisations, ...) and ``step()`` / ``run()``.

    ``dt``: the step [s]; ``system``: a :class:`~ancf.solvers.system.System` on the free
    coordinates (default a serial one with ``linear_solver`` and ``threads``); ``e_init``,
    ``v_init``: initial coordinates and velocities (default e0 and rest); ``loads``: F(t)
    callable or (times, forces) table of generalized forces (n_dof,) added to the model's
    loads; ``prescribed``: {coordinate: f(t)}; ``rayleigh``: (alpha, beta) for
    C = alpha M + beta K0; ``material_damping``: Kelvin-Voigt retardation time eta [s]."""

    name = None
    implicit = False
    dynamics_class = None  # a Dynamics subclass (None: Dynamics), e.g. with the loads of rigid bodies

    def __init__(self, model, dt, *, system=None, e_init=None, v_init=None, loads=None, prescribed=None,
                 rayleigh=None, material_damping=0.0, linear_solver=None, threads=None):
        if not np.isfinite(dt) or dt <= 0:
            raise InputError(f"dt = {dt}: must be a finite number > 0 s")
        self.model = model
        self.dt = float(dt)
        self.dynamics = dyn = (self.dynamics_class or Dynamics)(model, loads, prescribed, rayleigh, material_damping)
        if system is None:
            system = SerialSystem(model, free=dyn.free, linear_solver=linear_solver, threads=threads)
        elif not np.array_equal(system.free, dyn.free):
            raise InputError("system: its free coordinates differ from the integration's (fixed and prescribed ones)")
        self.system = system
        self.counters = system.counters
        self.t = 0.0
        e = (model.e0 if e_init is None else np.asarray(e_init, dtype=float)).copy()
        v = np.zeros(model.n_dof) if v_init is None else np.asarray(v_init, dtype=float).copy()
        for name, x in (("e_init", e), ("v_init", v)):
            if x.shape != (model.n_dof,) or not np.all(np.isfinite(x)):
                raise InputError(f"{name}: expected {model.n_dof} finite numbers, got shape {x.shape}")
        xc, vc, _ = dyn.constrained(0.0)
        e[dyn.fixed], v[dyn.fixed] = xc, vc
        self.e, self.v = e, v
        self.W_ext = self.W_diss = 0.0
        self.step_count = 0
        self.a = self.acceleration(self.t, e, v)

    # -- the state ---------------------------------------------------------------------
    def acceleration(self, t, e, v, reaction=False):
        """a from M a = F_ext + F_grav - F_e - C v on the free coordinates (constrained a
        prescribed); with ``reaction`` also the forces the constraints exert on the fixed and
        prescribed coordinates, (M a + F_e + C v - F_ext - F_grav) there. [m/s^2, N]"""
        dyn = self.dynamics
        _, _, ac = dyn.constrained(t)
        a = np.zeros(self.model.n_dof)
        a[dyn.fixed] = ac
        f = dyn.external(t, e) + dyn.F_grav - self.system.forces(e) - dyn.damping_force(v, e, self.system)
        R = f - dyn.M @ a
        a[dyn.free] = self.system.solve_mass(R[dyn.free])
        if not reaction:
            return a
        return a, (dyn.M @ a - f)[dyn.fixed]

    def state(self):
        """Everything a checkpoint needs to continue bit for bit (arrays and numbers)."""
        return {"t": self.t, "e": self.e, "v": self.v, "a": self.a, "step": self.step_count,
                "W_ext": self.W_ext, "W_diss": self.W_diss, "dt": self.dt}

    def set_state(self, state):
        self.t = float(state["t"])
        self.e, self.v, self.a = (np.array(state[k], dtype=float) for k in ("e", "v", "a"))
        self.step_count = int(state["step"])
        self.W_ext, self.W_diss = float(state["W_ext"]), float(state["W_diss"])

    def parameters(self):
        """The method's identity and parameters (a resume must match them)."""
        return {"method": self.name, "dt": self.dt}

    # -- stepping ----------------------------------------------------------------------
    def step(self, h=None):
        """Advance by ``h`` (default dt) and update the energy bookkeeping; returns self."""
        h = self.dt if h is None else float(h)
        dyn = self.dynamics
        t0, e0, v0 = self.t, self.e, self.v
        F_old = dyn.external(t0, e0)
        self.t, self.e, self.v, self.a = self.advance(t0, h, e0, v0, self.a)
        F_new = dyn.external(self.t, self.e)
        de = self.e - e0
        self.W_ext += 0.5 * float(np.dot(F_old + F_new, de))  # trapezoidal work of the non-gravity loads
        if dyn.damped:
            fd0 = dyn.damping_force(v0, e0, self.system)
            fd1 = dyn.damping_force(self.v, self.e, self.system)
            self.W_diss += 0.5 * float(np.dot(fd0 + fd1, de))
        self.step_count += 1
        self.counters.steps += 1
        self.check(e0, v0)
        return self

    def advance(self, t, h, e, v, a):
        """One step of the method from (t, e, v, a): returns (t + h, e, v, a) of the new state."""
        raise NotImplementedError

    def check(self, e_old, v_old):
        """Called after every step (the explicit methods test for divergence)."""

    def run(self, t_end, history=None, output_every=1, points=None, checkpoint=None, checkpoint_every=100,
            progress=None, stop_after=None):
        """Integrate to ``t_end`` [s]; see :func:`ancf.solvers.dynamic.integrate`. Returns the
        :class:`ancf.results.TimeHistory` (``history`` continues one)."""
        return run(self, t_end, history=history, output_every=output_every, points=points,
                   checkpoint=checkpoint, checkpoint_every=checkpoint_every, progress=progress,
                   stop_after=stop_after)


class CentralDifference(Integrator):
    """Velocity Verlet (explicit central difference, second order); damping at the half step.

    Stable for dt below 2 / omega_max (:func:`stable_step`): a larger dt warns before the run
    (:class:`ancf.errors.StabilityWarning`); a diverging run raises
    :class:`ancf.errors.InstabilityError` naming the stable step: non-finite values, or a
    kinetic energy above ``divergence`` times the energy the motion can have (the initial
    energy plus the work of gravity, of the loads and of the prescribed motion, checked every
    step: above the limit the unstable modes gain orders of magnitude a step)."""

    name = "central-difference"

    def __init__(self, model, dt, divergence=100.0, **options):
        super().__init__(model, dt, **options)
        self.divergence = float(divergence)
        self.dt_stable = stable_step(model, system=self.system)
        if self.dt > self.dt_stable:
            warnings.warn(f"central-difference: dt = {self.dt:.4g} s exceeds the stable step "
                          f"{self.dt_stable:.4g} s (2 / omega_max): the run will diverge; use dt <= "
                          f"{0.9 * self.dt_stable:.3g} s or an implicit method", StabilityWarning, stacklevel=3)
        dyn = self.dynamics
        self._E0 = dyn.kinetic_energy(self.v) + self.model.strain_energy(self.e)
        self._e_start = self.e.copy()
        material = model.material
        volume = float(np.sum(model.mass_matrix().diagonal())) / max(material.rho, 1e-300)  # ~ 3 x volume
        self._E_floor = 1e-14 * abs(getattr(material, "E", 1.0)) * volume  # far below any motion of interest
        self.W_drive = 0.0  # work of the prescribed motion (the constraint forces on driven coordinates)
        self._reaction = None

    def advance(self, t, h, e, v, a):
        dyn = self.dynamics
        v_half = v + 0.5 * h * a
        e_new = e + h * v_half
        t_new = t + h
        xc, vc, _ = dyn.constrained(t_new)
        e_new[dyn.fixed] = xc
        if dyn.prescribed:
            if self._reaction is None:
                self._reaction = self.acceleration(t, e, v, reaction=True)[1]
            a_new, reaction = self.acceleration(t_new, e_new, v_half, reaction=True)  # damping at the half step
            self.W_drive += 0.5 * float(np.dot(self._reaction + reaction, e_new[dyn.fixed] - e[dyn.fixed]))
            self._reaction = reaction
        else:
            a_new = self.acceleration(t_new, e_new, v_half)  # damping at the half step
        v_new = v_half + 0.5 * h * a_new
        v_new[dyn.fixed] = vc
        return t_new, e_new, v_new, a_new

    def check(self, e_old, v_old):
        dyn = self.dynamics
        finite = bool(np.all(np.isfinite(self.v)))
        kinetic = dyn.kinetic_energy(self.v) if finite else np.inf
        # the energy the motion can have: initial energy plus the work of gravity, loads and drivers
        available = (self._E0 + abs(float(dyn.F_grav @ (self.e - self._e_start))) + abs(self.W_ext)
                     + abs(self.W_drive) + self._E_floor)
        if not finite or kinetic > self.divergence * available:
            what = ("non-finite coordinates" if not finite else
                    f"kinetic energy {kinetic:.3g} J against {available:.3g} J available")
            raise InstabilityError(
                f"central-difference diverged at t = {self.t:.6g} s (step {self.step_count}, {what}): "
                f"dt = {self.dt:.4g} s against the stable step {self.dt_stable:.4g} s; use dt <= "
                f"{0.9 * self.dt_stable:.3g} s or an implicit method", t=self.t, stable_step=self.dt_stable)

    def state(self):
        s = super().state()
        s["W_drive"] = self.W_drive
        if self._reaction is not None:
            s["reaction"] = self._reaction
        return s

    def set_state(self, state):
        super().set_state(state)
        self.W_drive = float(state.get("W_drive", 0.0))
        self._reaction = np.array(state["reaction"], dtype=float) if "reaction" in state else None


class RK45(Integrator):
    """Dormand-Prince 5(4) with error control inside every step (``rtol``, ``atol``)."""

    name = "rk45"

    def __init__(self, model, dt, rtol=1e-8, atol=1e-10, **options):
        super().__init__(model, dt, **options)
        self.rtol, self.atol = rtol, atol

    def advance(self, t, h, e, v, a):
        from scipy.integrate import solve_ivp
        dyn = self.dynamics
        n = len(e)

        def rhs(tt, y):
            ee, vv = y[:n].copy(), y[n:].copy()
            xc, vc, _ = dyn.constrained(tt)
            ee[dyn.fixed], vv[dyn.fixed] = xc, vc
            return np.concatenate([vv, self.acceleration(tt, ee, vv)])

        sol = solve_ivp(rhs, (t, t + h), np.concatenate([e, v]), method="RK45", rtol=self.rtol, atol=self.atol)
        if not sol.success:
            raise SolverError(f"rk45 failed at t = {t:.6g} s: {sol.message}")
        y = sol.y[:, -1]
        e_new, v_new = y[:n].copy(), y[n:].copy()
        xc, vc, _ = dyn.constrained(t + h)
        e_new[dyn.fixed], v_new[dyn.fixed] = xc, vc
        return t + h, e_new, v_new, self.acceleration(t + h, e_new, v_new)

    def check(self, e_old, v_old):
        if not (np.all(np.isfinite(self.e)) and np.all(np.isfinite(self.v))):
            raise InstabilityError(f"rk45 produced non-finite coordinates at t = {self.t:.6g} s", t=self.t)


class _NoConvergence(Exception):
    def __init__(self, history):
        super().__init__("no convergence")
        self.history = history


class GeneralizedAlpha(Integrator):
    """Chung & Hulbert (1993) generalized-alpha with spectral radius ``rho_inf`` in [0, 1]:
    M a_{n+1-a_m} + C v_{n+1-a_f} + F_e(e_{n+1-a_f}) = F_ext(t_{n+1-a_f}) with Newmark updates,
    a_m = (2 rho - 1) / (rho + 1), a_f = rho / (rho + 1), gamma = 1/2 - a_m + a_f,
    beta = (1 - a_m + a_f)^2 / 4 (weights on step n). Second order, unconditionally stable;
    rho_inf = 1 is the midpoint rule without dissipation, smaller values damp high frequencies.

    ``newton``: "auto" (default), "full" or "modified" (:mod:`ancf.solvers.newton`);
    ``newton_tol``, ``max_iter``: Newton's relative tolerance and iterations; ``max_cuts``: step
    halvings when Newton fails (the halved steps run to the same end of step)."""

    name = "generalized-alpha"
    implicit = True

    def __init__(self, model, dt, rho_inf=1.0, newton="auto", newton_tol=1e-8, max_iter=20, max_cuts=8,
                 **options):
        self.rho_inf = float(rho_inf)
        self.alpha_m, self.alpha_f, self.beta, self.gamma = self.coefficients(self.rho_inf)
        if int(max_cuts) != max_cuts or max_cuts < 0:
            raise InputError(f"max_cuts = {max_cuts!r}: must be an integer >= 0")
        self.max_cuts = int(max_cuts)
        super().__init__(model, dt, **options)
        self.newton = Newton(newton, tol=newton_tol, max_iter=max_iter, dtol=1e-13, counters=self.counters,
                             stall_tol=np.inf)

    @staticmethod
    def coefficients(rho_inf):
        """(alpha_m, alpha_f, beta, gamma) of Chung & Hulbert for ``rho_inf``."""
        if not 0.0 <= rho_inf <= 1.0:
            raise InputError(f"rho_inf = {rho_inf}: must lie in [0, 1]")
        am, af = (2 * rho_inf - 1) / (rho_inf + 1), rho_inf / (rho_inf + 1)
        return am, af, 0.25 * (1.0 - am + af) ** 2, 0.5 - am + af

    def parameters(self):
        return {"method": self.name, "dt": self.dt, "rho_inf": self.rho_inf}

    # -- checkpoints: the held iteration matrix is part of the state -----------------------
    def state(self):
        s = super().state()
        lin = self.system.linearized
        s["newton_rate"] = self.newton.rate
        if lin is not None:
            s["tangent_e"], s["tangent_terms"] = lin[0], lin[1].as_array()
            if getattr(self, "_border_e", None) is not None:
                s["tangent_border_e"] = self._border_e
        return s

    def set_state(self, state):
        super().set_state(state)
        self.newton.set_state({"rate": float(state.get("newton_rate", 0.0))})
        self.system.release()
        if "tangent_e" in state:  # rebuild the matrix the interrupted run held: same answer
            border_e = state.get("tangent_border_e")
            self._border_e = None if border_e is None else np.array(border_e, dtype=float)
            self.system.linearize(np.array(state["tangent_e"], dtype=float),
                                  Terms.from_array(state["tangent_terms"]),
                                  None if self._border_e is None else self.border(self._border_e))

    # -- one step ------------------------------------------------------------------------
    def advance(self, t, h, e, v, a):
        """One step, halved (recursively, up to max_cuts) when Newton does not converge."""
        try:
            return self.attempt(t, h, e, v, a)
        except _NoConvergence as exc:
            first = exc.history
        sub = h
        for cuts in range(1, self.max_cuts + 1):
            sub /= 2
            self.counters.cutbacks += 1
            try:
                tt, ee, vv, aa = t, e, v, a
                for _ in range(2 ** cuts):
                    tt, ee, vv, aa = self.attempt(tt, sub, ee, vv, aa)
                return tt, ee, vv, aa
            except _NoConvergence:
                continue
        hint = ""
        if first and not np.isfinite(first[0]):
            from .checks import input_scale
            hint = (f"; its residual is not finite before any correction: check the loads and prescribed values "
                    f"({input_scale(self.model)})")
        raise ConvergenceError(f"implicit step at t = {t:.6g} s did not converge after {self.max_cuts} step "
                               f"halvings (dt = {sub:.3g} s){hint}", first)

    def attempt(self, t, h, e, v, a):
        """One step of size h by Newton on a_{n+1}; raises _NoConvergence."""
        dyn = self.dynamics
        xc, vc, ac = dyn.constrained(t + h)
        a_new = a.copy()  # predictor a_{n+1} = a_n; constrained coordinates prescribed
        a_new[dyn.fixed] = ac
        self._step = {"t": t, "h": h, "e": e, "v": v, "a": a, "xc": xc, "vc": vc, "a_new": a_new,
                      "terms": self.iteration_terms(h)}
        x = self.unknowns(a_new)
        result = self.newton.solve(self, x)
        if not result.converged:
            self.system.release()  # the retry starts from a fresh tangent
            raise _NoConvergence(result.residuals)
        e_new, v_new = self.kinematics(x)
        return t + h, e_new, v_new, self.accept(x)

    def iteration_terms(self, h):
        """:class:`Terms` of dR/da_{n+1} = (1 - a_m) M + (1 - a_f) gamma h C + (1 - a_f) beta h^2
        (K_t - K_L) with C = alpha M + beta_R K0 + eta K_t (Kelvin-Voigt)."""
        am, af, beta, gamma = self.alpha_m, self.alpha_f, self.beta, self.gamma
        dyn = self.dynamics
        c = (1 - af) * gamma * h
        k = (1 - af) * beta * h * h
        return Terms(stiffness=k + c * dyn.eta, load=k, mass=(1 - am) + c * dyn.alpha, initial=c * dyn.beta_r)

    # the unknowns of the Newton problem (a constrained integrator appends its multipliers)
    def unknowns(self, a_new):
        return a_new[self.dynamics.free].copy()

    def accept(self, x):
        """The new acceleration (n_dof,) from the converged unknowns."""
        a_new = self._step["a_new"].copy()
        a_new[self.dynamics.free] = x[:len(self.dynamics.free)]
        return a_new

    def border(self, e_new):
        """Extra rows and columns of the iteration matrix at the coordinates e_{n+1} (a
        :class:`~ancf.solvers.system.Border`, e.g. scaled constraint Jacobians), or None."""
        return None

    def kinematics(self, x):
        """e_{n+1}, v_{n+1} (Newmark) for the unknowns x."""
        s, dyn = self._step, self.dynamics
        h, beta, gamma = s["h"], self.beta, self.gamma
        a_new = s["a_new"]
        a_new[dyn.free] = x[:len(dyn.free)]
        e_new = s["e"] + h * s["v"] + h * h * ((0.5 - beta) * s["a"] + beta * a_new)
        v_new = s["v"] + h * ((1 - gamma) * s["a"] + gamma * a_new)
        e_new[dyn.fixed], v_new[dyn.fixed] = s["xc"], s["vc"]
        return e_new, v_new

    def alpha_point(self, x):
        """e_{n+1}, v_{n+1}, a_{n+1} and e, v, a, t at the alpha points for the unknowns x."""
        s = self._step
        am, af = self.alpha_m, self.alpha_f
        e_new, v_new = self.kinematics(x)
        a_new = s["a_new"]
        return (e_new, v_new, a_new, (1 - af) * e_new + af * s["e"], (1 - af) * v_new + af * s["v"],
                (1 - am) * a_new + am * s["a"], s["t"] + (1 - af) * s["h"])

    def internal_forces(self, e_f, e_new):
        """F_e at the alpha point."""
        return self.system.forces(e_f)

    # -- the Newton problem (see ancf.solvers.newton) ------------------------------------
    def residual(self, x):
        dyn = self.dynamics
        e_new, v_new, a_new, e_f, v_f, a_m, t_f = self.alpha_point(x)
        F = self.internal_forces(e_f, e_new)
        Ma = dyn.M @ a_m
        R = Ma + F + dyn.damping_force(v_f, e_f, self.system) - dyn.external(t_f, e_f) - dyn.F_grav
        free = dyn.free
        ref = max(np.linalg.norm(Ma[free]), np.linalg.norm(F[free]), np.linalg.norm(dyn.F_grav[free]), 1e-30)
        return R[free], ref

    def linearize(self, x):
        """The iteration matrix dR/dx at the alpha point of x (K_t and K_L at e_{n+1-a_f})."""
        point = self.alpha_point(x)
        e_new, e_f = point[0], point[3]
        self._border_e = e_new
        self.system.linearize(e_f, self._step["terms"], self.border(e_new))

    def has_tangent(self):
        lin = self.system.linearized
        return lin is not None and lin[1] == self._step["terms"]

    def solve(self, rhs):
        return self.system.solve(rhs)

    def update(self, x, dx):
        x += dx
        s = self._step
        # the change of the coordinates: beta h^2 da (extra unknowns, e.g. multipliers, excluded)
        da = dx[:len(self.dynamics.free)]
        return self.beta * s["h"] ** 2 * np.abs(da).max() / max(1.0, np.abs(s["e"]).max())


class HHT(GeneralizedAlpha):
    """Hilber-Hughes-Taylor alpha: a_m = 0, a_f = (1 - rho_inf) / (1 + rho_inf) in [0, 1/3]
    (rho_inf in [1/2, 1])."""

    name = "hht"

    @staticmethod
    def coefficients(rho_inf):
        if not 0.0 <= rho_inf <= 1.0:
            raise InputError(f"rho_inf = {rho_inf}: must lie in [0, 1]")
        af = (1.0 - rho_inf) / (1.0 + rho_inf)
        if af > 1.0 / 3.0:
            raise InputError(f"rho_inf = {rho_inf}: HHT needs rho_inf >= 0.5")
        return 0.0, af, 0.25 * (1.0 + af) ** 2, 0.5 + af


class EnergyMomentum(GeneralizedAlpha):
    """The energy-momentum method (Simo & Tarnow 1992) for St. Venant-Kirchhoff plates: the
    midpoint rule with the discrete-gradient internal force (see the module docstring). The
    iteration matrix uses K_t at the midpoint (the exact derivative of the discrete gradient
    differs by O(|e_{n+1} - e_n|), which Newton's convergence absorbs)."""

    name = "energy-momentum"

    def __init__(self, model, dt, **options):
        options.pop("rho_inf", None)
        super().__init__(model, dt, rho_inf=1.0, **options)

    def parameters(self):
        return {"method": self.name, "dt": self.dt}

    def internal_forces(self, e_f, e_new):
        return self.system.algorithmic_forces(self._step["e"], e_new)  # exact strain-energy increment


def stable_step(model, iterations=60, seed=0, system=None):
    """Critical step 2 / omega_max of the central-difference method, omega_max^2 estimated by
    power iteration on M^-1 K0 (free coordinates). [s]"""
    free = model.free_dofs if system is None else system.free
    indptr, indices, _ = model.dofmap.pattern
    red = Reduction(indptr, indices, free, model.n_dof)
    K = red.matrix(model.stiffness_matrix())
    if system is not None:
        solve = system.solve_mass
    else:
        solve = factorize(red.matrix(model.mass_matrix()), definite=True, what="the mass matrix").solve
    x = np.random.default_rng(seed).standard_normal(len(free))
    lam = 0.0
    for _ in range(iterations):
        y = solve(K @ x)
        lam = np.linalg.norm(y) / np.linalg.norm(x)
        x = y / np.linalg.norm(y)
    return 2.0 / np.sqrt(lam * 1.02)  # small margin: power iteration underestimates


def run(integrator, t_end, history=None, output_every=1, points=None, checkpoint=None, checkpoint_every=100,
        progress=None, stop_after=None, fingerprint=None):
    """Step ``integrator`` to ``t_end``, recording every ``output_every`` steps into a
    TimeHistory (``history`` continues one), writing a checkpoint every ``checkpoint_every``
    steps (with the problem's ``fingerprint``, a dict, when given); returns the TimeHistory."""
    model = integrator.model
    hist = history
    if hist is None:
        hist = TimeHistory(model, points)
    if not hist.t.size:
        hist.record(integrator.t, integrator.e, integrator.v, integrator.W_ext, integrator.W_diss,
                    integrator.dynamics)
    report = progress_reporter(progress, t_end, integrator.name, unit="s")
    wall0 = time.perf_counter()
    steps0 = integrator.step_count
    end = t_end - 1e-12 * max(1.0, t_end)
    try:
        with _threads.of(integrator.system):
            while integrator.t < end:
                integrator.step(min(integrator.dt, t_end - integrator.t))
                step = integrator.step_count
                if step % output_every == 0 or integrator.t >= end:
                    hist.record(integrator.t, integrator.e, integrator.v, integrator.W_ext, integrator.W_diss,
                                integrator.dynamics)
                if checkpoint is not None and step % checkpoint_every == 0:
                    state = integrator.state()
                    state["parameters"] = integrator.parameters()
                    if fingerprint is not None:
                        state["fingerprint"] = fingerprint
                    hist.save_checkpoint(checkpoint, state)
                report(integrator.t, (step - steps0) / max(time.perf_counter() - wall0, 1e-9))
                if stop_after is not None and step - steps0 >= stop_after:
                    break
    finally:
        report.close()
    hist.finish(time.perf_counter() - wall0, integrator.step_count, integrator.name, integrator.counters.copy())
    return hist
