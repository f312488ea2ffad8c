"""Time integration of M e'' + C e' + F_e(e) = F_ext(t) (Eq. 22).

ANCF's mass matrix is constant, so the explicit methods factorise M once, and there are no
velocity-dependent inertia terms. Methods (``method=``):

- ``"central-difference"``: velocity Verlet (explicit, second order), M factorised once;
- ``"rk45"``: adaptive embedded Runge-Kutta (Dormand-Prince, SciPy), M factorised once;
- ``"generalized-alpha"``: Chung-Hulbert with spectral radius ``rho_inf`` (1 = trapezoidal rule),
  Newton on the exact tangent, step halving on non-convergence;
- ``"hht"``: HHT-alpha as the special case alpha_m = 0, alpha_f in [0, 1/3].

Constraints: fixed coordinates keep their values; ``prescribed={dof: f(t)}`` drives coordinates.
Energies each step: kinetic, strain, gravity potential, work of the other external loads,
dissipated by damping. Checkpoints (``checkpoint=PATH``, every ``checkpoint_every`` steps) are
written atomically; ``resume=PATH`` continues from one bit for bit.
"""
import time

import numpy as np
import scipy.sparse as sp

from ..constraints import Reduction
from ..errors import ConvergenceError, SolverError
from ..results import TimeHistory
from .linear import factorize

METHODS = ("central-difference", "rk45", "generalized-alpha", "hht")


def alpha_parameters(method, rho_inf):
    """(alpha_m, alpha_f, beta, gamma) of generalized-alpha (Chung & Hulbert 1993) or HHT."""
    if not 0.0 <= rho_inf <= 1.0:
        raise ValueError(f"rho_inf = {rho_inf}: must lie in [0, 1]")
    if method == "hht":
        alpha_m, alpha_f = 0.0, (1.0 - rho_inf) / (1.0 + rho_inf)
        if alpha_f > 1.0 / 3.0:
            raise ValueError(f"rho_inf = {rho_inf}: HHT needs rho_inf >= 0.5")
    else:
        alpha_m, alpha_f = (2 * rho_inf - 1) / (rho_inf + 1), rho_inf / (rho_inf + 1)
        # written in the convention M a_{n+1-alpha_m}, F(e_{n+1-alpha_f}) with weights on step n
        alpha_m, alpha_f = alpha_m, alpha_f
    gamma = 0.5 - alpha_m + alpha_f
    beta = 0.25 * (1.0 - alpha_m + alpha_f) ** 2
    return alpha_m, alpha_f, beta, gamma


class _System:
    """Reduced, constraint-aware right-hand sides shared by every method."""

    def __init__(self, model, loads, prescribed, rayleigh, backend, material_damping=0.0):
        self.model = model
        self.M = model.mass_matrix()
        n = model.n_dof
        fixed = set(model.fixed_dofs.tolist())
        self.prescribed = dict(prescribed or {})
        for d in self.prescribed:
            if not 0 <= d < n:
                raise ValueError(f"prescribed coordinate {d} does not exist (0..{n - 1})")
        fixed |= set(self.prescribed)
        mask = np.ones(n, dtype=bool)
        mask[sorted(fixed)] = False
        self.free = np.flatnonzero(mask)
        self.fixed = np.array(sorted(fixed), dtype=np.int64)
        indptr, indices, _ = model.dofmap.pattern
        self.red = Reduction(indptr, indices, self.free, n)
        self.M_ff = self.red.matrix(self.M)
        self.loads = loads
        self.alpha, self.beta_r = rayleigh if rayleigh is not None else (0.0, 0.0)
        self.eta = float(material_damping or 0.0)
        if self.eta < 0 or self.alpha < 0 or self.beta_r < 0:
            raise ValueError("damping parameters (rayleigh alpha, beta and material_damping eta) must be >= 0")
        self.backend = backend
        self.K0 = model.stiffness_matrix() if self.beta_r else None
        self.F_grav = model.gravity_force
        self.F_other_const = model.constant_load - model.gravity_force
        self.fixed_values = dict(zip(model.fixed_dofs.tolist(), model.fixed_values.tolist()))

    def constrained(self, t, h=1e-6):
        """Values, velocities and accelerations of the fixed and prescribed coordinates at t."""
        x = np.empty(len(self.fixed))
        v = np.zeros(len(self.fixed))
        a = np.zeros(len(self.fixed))
        for i, d in enumerate(self.fixed.tolist()):
            f = self.prescribed.get(d)
            if f is None:
                x[i] = self.fixed_values.get(d, self.model.e0[d])
            else:
                x[i] = f(t)
                v[i] = (f(t + h) - f(t - h)) / (2 * h)
                a[i] = (f(t + h) - 2 * x[i] + f(t - h)) / (h * h)
        return x, v, a

    def external(self, t, e):
        """External forces other than gravity at time t (time-dependent + constant + dependent)."""
        F = self.F_other_const.copy()
        for load in self.model.dependent_loads:
            F += load.force(e)
        if self.loads is not None:
            F += _evaluate_load(self.loads, t, len(e))
        return F

    @property
    def damped(self):
        return bool(self.alpha or self.beta_r or self.eta)

    def damping_force(self, v, e):
        """Rayleigh (alpha M + beta K0) v plus the Kelvin-Voigt material damping force. [N]"""
        if not self.damped:
            return 0.0
        f = self.alpha * (self.M @ v)
        if self.beta_r:
            f = f + self.beta_r * (self.K0 @ v)
        if self.eta:
            f = f + self.model.viscous_forces(e, v, self.eta)
        return f

    def damping_matrix(self):
        """C = alpha M + beta K0 on the assembled pattern."""
        data = self.alpha * self.M.data
        if self.beta_r:
            data = data + self.beta_r * self.K0.data
        return sp.csr_matrix((data, self.M.indices, self.M.indptr), shape=self.M.shape)


def _evaluate_load(loads, t, n):
    if callable(loads):
        F = np.asarray(loads(t), dtype=float)
    else:  # a table (times, forces): linear interpolation
        times, forces = loads
        forces = np.asarray(forces, dtype=float)
        F = np.array([np.interp(t, times, forces[:, j]) for j in range(forces.shape[1])])
    if F.shape != (n,):
        raise ValueError(f"time-dependent load: expected a vector of {n} forces, got shape {F.shape}")
    return F


def integrate(model, t_end, dt, method="generalized-alpha", rho_inf=1.0, e_init=None, v_init=None, loads=None,
              prescribed=None, rayleigh=None, output_every=1, points=None, checkpoint=None, checkpoint_every=100,
              resume=None, progress=None, newton_tol=1e-8, max_iter=20, max_cuts=8, backend=None,
              stop_after=None, energy_conserving=True, material_damping=0.0, newton="modified"):
    """Integrate the model from t = 0 (or a checkpoint) to ``t_end`` with step ``dt`` [s].

    ``loads``: F(t) callable or (times, forces) table of generalized forces (n_dof,) added to the
    model's loads; ``rayleigh``: (alpha, beta) for C = alpha M + beta K0; ``material_damping``:
    Kelvin-Voigt retardation time eta [s] (viscous stress eta D dE/dt); ``newton``: "full"
    (tangent every iteration) or "modified" (factorisation kept while Newton converges at
    least linearly, refreshed otherwise); ``points``: reference
    points (x, y, z) whose positions are sampled (nearest node); ``progress(t, steps_per_s)``;
    ``stop_after``: stop after that many steps (to test checkpoints). With ``rho_inf = 1`` and
    ``energy_conserving`` the trapezoidal rule uses the discrete gradient of the strain energy
    (:meth:`ancf.Model.algorithmic_forces`) and conserves energy to the Newton tolerance.
    Returns a TimeHistory.
    """
    if method not in METHODS:
        raise ValueError(f"method {method!r}: expected one of {', '.join(METHODS)}")
    for name, val in (("dt", dt), ("t_end", t_end)):
        if not np.isfinite(val):
            raise ValueError(f"{name} = {val}: must be finite")
    if dt <= 0:
        raise ValueError(f"dt = {dt}: must be > 0 s")
    if t_end < 0:
        raise ValueError(f"t_end = {t_end}: must be >= 0 s")
    if model.material.rho <= 0:
        raise ValueError("dynamics needs a density: Material(..., rho > 0)")
    if newton not in ("full", "modified"):
        raise ValueError(f"newton = {newton!r}: expected 'full' or 'modified'")
    sys_ = _System(model, loads, prescribed, rayleigh, backend, material_damping)
    hist = TimeHistory(model, points)
    if resume is not None:
        state = hist.load_checkpoint(resume)
        t, e, v, a = state["t"], state["e"], state["v"], state["a"]
        step = int(state["step"])
        W_ext, W_diss = float(state["W_ext"]), float(state["W_diss"])
        dt = float(state["dt"])
    else:
        t = 0.0
        e = (model.e0 if e_init is None else np.asarray(e_init, dtype=float)).copy()
        v = np.zeros(model.n_dof) if v_init is None else np.asarray(v_init, dtype=float).copy()
        xc, vc, _ = sys_.constrained(0.0)
        e[sys_.fixed], v[sys_.fixed] = xc, vc
        a = _acceleration(sys_, t, e, v, factorize(sys_.M_ff, backend, definite=True))
        step, W_ext, W_diss = 0, 0.0, 0.0
        hist.record(t, e, v, W_ext, W_diss, sys_)
    stepper = _STEPPERS[method]
    ctx = {"lu_M": None if method.startswith("gen") or method == "hht" else factorize(sys_.M_ff, backend, definite=True),
           "params": alpha_parameters(method, rho_inf) if method in ("generalized-alpha", "hht") else None,
           "newton_tol": newton_tol, "max_iter": max_iter, "max_cuts": max_cuts, "newton": newton,
           "lu": None, "lu_h": None}
    ctx["energy_conserving"] = (energy_conserving and ctx["params"] is not None
                                and ctx["params"][0] == ctx["params"][1] == 0.5)
    wall0 = time.perf_counter()
    steps0 = step
    while t < t_end - 1e-12 * max(1.0, t_end):
        h = min(dt, t_end - t)
        F_old = sys_.external(t, e)
        v_old = v
        t, e, v, a = stepper(sys_, ctx, t, h, e, v, a)
        step += 1
        F_new = sys_.external(t, e)
        # trapezoidal work of the non-gravity loads and of the damping forces
        W_ext += 0.5 * np.dot(F_old + F_new, (e - hist.last_e))
        if sys_.damped:
            fd0, fd1 = sys_.damping_force(v_old, hist.last_e), sys_.damping_force(v, e)
            W_diss += 0.5 * np.dot(fd0 + fd1, (e - hist.last_e))
        if step % output_every == 0 or t >= t_end - 1e-12 * max(1.0, t_end):
            hist.record(t, e, v, W_ext, W_diss, sys_)
        else:
            hist.last_e = e.copy()
        if step % checkpoint_every == 0:
            # the modified-Newton factorisation restarts on this fixed schedule, so that a run
            # resumed from a checkpoint repeats the uninterrupted one bit for bit
            ctx["lu"] = None
        if checkpoint is not None and step % checkpoint_every == 0:
            hist.save_checkpoint(checkpoint, {"t": t, "e": e, "v": v, "a": a, "step": step, "W_ext": W_ext,
                                              "W_diss": W_diss, "dt": dt})
        if progress is not None:
            progress(t, (step - steps0) / max(time.perf_counter() - wall0, 1e-9))
        if stop_after is not None and step - steps0 >= stop_after:
            break
    hist.finish(time.perf_counter() - wall0, step, method)
    return hist


def _acceleration(sys_, t, e, v, lu_M):
    """a from M a = F_ext + F_grav - F_e - C v on the free coordinates (constrained a prescribed)."""
    model = sys_.model
    xc, vc, ac = sys_.constrained(t)
    a = np.zeros(model.n_dof)
    a[sys_.fixed] = ac
    R = sys_.external(t, e) + sys_.F_grav - model.elastic_forces(e) - sys_.damping_force(v, e) - sys_.M @ a
    a[sys_.free] = lu_M.solve(R[sys_.free])
    return a


def _central_difference(sys_, ctx, t, h, e, v, a):
    v_half = v + 0.5 * h * a
    e_new = e + h * v_half
    t_new = t + h
    xc, vc, _ = sys_.constrained(t_new)
    e_new[sys_.fixed] = xc
    a_new = _acceleration(sys_, t_new, e_new, v_half, ctx["lu_M"])  # damping at the half step
    v_new = v_half + 0.5 * h * a_new
    v_new[sys_.fixed] = vc
    return t_new, e_new, v_new, a_new


def _rk45(sys_, ctx, t, h, e, v, a):
    from scipy.integrate import solve_ivp
    n = len(e)

    def rhs(tt, y):
        ee, vv = y[:n].copy(), y[n:].copy()
        xc, vc, _ = sys_.constrained(tt)
        ee[sys_.fixed], vv[sys_.fixed] = xc, vc
        return np.concatenate([vv, _acceleration(sys_, tt, ee, vv, ctx["lu_M"])])

    sol = solve_ivp(rhs, (t, t + h), np.concatenate([e, v]), method="RK45", rtol=1e-8, atol=1e-10)
    if not sol.success:
        raise SolverError(f"rk45 failed at t = {t:.6g} s: {sol.message}")
    y = sol.y[:, -1]
    e_new, v_new = y[:n].copy(), y[n:].copy()
    xc, vc, _ = sys_.constrained(t + h)
    e_new[sys_.fixed], v_new[sys_.fixed] = xc, vc
    return t + h, e_new, v_new, _acceleration(sys_, t + h, e_new, v_new, ctx["lu_M"])


def _generalized_alpha(sys_, ctx, t, h, e, v, a):
    """One step, halved (recursively, up to max_cuts) when Newton does not converge."""
    try:
        return _alpha_step(sys_, ctx, t, h, e, v, a)
    except _NoConvergence as exc:
        cuts = 0
        sub = h
        while True:
            cuts += 1
            sub /= 2
            if cuts > ctx["max_cuts"]:
                raise ConvergenceError(f"implicit step at t = {t:.6g} s did not converge after {cuts - 1} step "
                                       f"halvings (dt = {sub * 2:.3g} s)", exc.history) from None
            try:
                tt, ee, vv, aa = t, e, v, a
                for _ in range(int(round(h / sub))):
                    tt, ee, vv, aa = _alpha_step(sys_, ctx, tt, sub, ee, vv, aa)
                return tt, ee, vv, aa
            except _NoConvergence:
                continue


class _NoConvergence(Exception):
    def __init__(self, history):
        super().__init__("no convergence")
        self.history = history


def _alpha_step(sys_, ctx, t, h, e, v, a):
    am, af, beta, gamma = ctx["params"]
    model = sys_.model
    free, fixed = sys_.free, sys_.fixed
    t_new = t + h
    xc, vc, ac = sys_.constrained(t_new)
    # predictor: a_{n+1} = a_n for the free coordinates, constrained ones prescribed
    a_new = a.copy()
    a_new[fixed] = ac
    # constrained positions from the prescribed values; Newmark for the rest
    hist = []
    C = sys_.damping_matrix() if (sys_.alpha or sys_.beta_r) else None
    modified = ctx["newton"] == "modified"
    if ctx["lu_h"] != h:
        ctx["lu"] = None
    r_prev = None
    for it in range(ctx["max_iter"] + 1):
        e_new = e + h * v + h * h * ((0.5 - beta) * a + beta * a_new)
        v_new = v + h * ((1 - gamma) * a + gamma * a_new)
        e_new[fixed], v_new[fixed] = xc, vc
        e_f = (1 - af) * e_new + af * e
        v_f = (1 - af) * v_new + af * v
        a_m = (1 - am) * a_new + am * a
        t_f = t_new - af * h
        need_tangent = not modified or ctx["lu"] is None
        F, K, _ = model.internal(e_f, tangent=need_tangent)
        if ctx["energy_conserving"]:
            F = model.algorithmic_forces(e, e_new)  # exact strain-energy increment
        R = sys_.M @ a_m + F + sys_.damping_force(v_f, e_f) - sys_.external(t_f, e_f) - sys_.F_grav
        r = np.linalg.norm(R[free])
        ref = max(np.linalg.norm((sys_.M @ a_m)[free]), np.linalg.norm(F[free]),
                  np.linalg.norm(sys_.F_grav[free]), 1e-30)
        hist.append(r / ref)
        if not np.isfinite(r):
            ctx["lu"] = None
            raise _NoConvergence(hist)
        # converged on the residual, or when the last correction moved the coordinates by no more
        # than their round-off (absolute coordinates resolve ~1e-16 of the model size)
        if r <= ctx["newton_tol"] * ref or (it > 0 and beta * h * h * np.abs(da).max()
                                             <= 1e-13 * max(1.0, np.abs(e_new).max())):
            return t_new, e_new, v_new, a_new
        if it == ctx["max_iter"]:
            break
        if modified and ctx["lu"] is not None and r_prev is not None and r > 0.5 * r_prev:
            ctx["lu"] = None  # converging too slowly: refresh the tangent
            F, K, _ = model.internal(e_f, tangent=True)
        r_prev = r
        if ctx["lu"] is None or not modified:
            if K is None:
                F_, K, _ = model.internal(e_f, tangent=True)
            # d R / d a_{n+1} = (1 - am) M + (1 - af) gamma h C + (1 - af) beta h^2 K; M, K and C
            # share the assembled CSR pattern, so their values combine directly
            data = (1 - am) * sys_.M.data + (1 - af) * beta * h * h * K.data
            if C is not None:
                data = data + (1 - af) * gamma * h * C.data
            if sys_.eta:
                data = data + (1 - af) * gamma * h * sys_.eta * K.data  # Kelvin-Voigt ~ eta K
            S = sp.csr_matrix((data, K.indices, K.indptr), shape=K.shape)
            Kl = model.load_stiffness(e_f)
            try:
                if Kl is None:
                    Sf = sys_.red.matrix(S)
                else:
                    S = (S - (1 - af) * beta * h * h * Kl).tocsr()
                    S.sort_indices()
                    Sf = S[free][:, free]
                ctx["lu"] = factorize(Sf, sys_.backend, reuse=ctx.get("lu_old"))
                ctx["lu_old"] = ctx["lu"]
                ctx["lu_h"] = h
            except SolverError:
                ctx["lu"] = None
                raise _NoConvergence(hist) from None
        da = ctx["lu"].solve(-R[free])
        a_new[free] += da
    ctx["lu"] = None
    raise _NoConvergence(hist)


_STEPPERS = {"central-difference": _central_difference, "rk45": _rk45,
             "generalized-alpha": _generalized_alpha, "hht": _generalized_alpha}


def stable_step(model, iterations=60, seed=0):
    """Critical step 2 / omega_max of the central-difference method, omega_max^2 estimated by
    power iteration on M^-1 K0 (free coordinates). [s]"""
    free = model.free_dofs
    indptr, indices, _ = model.dofmap.pattern
    red = Reduction(indptr, indices, free, model.n_dof)
    K = red.matrix(model.stiffness_matrix())
    lu = factorize(red.matrix(model.mass_matrix()), definite=True)
    x = np.random.default_rng(seed).standard_normal(len(free))
    lam = 0.0
    for _ in range(iterations):
        y = lu.solve(K @ x)
        lam = np.linalg.norm(y) / np.linalg.norm(x)
        x = y / np.linalg.norm(y)
    return 2.0 / np.sqrt(lam * 1.02)  # small margin: power iteration underestimates
