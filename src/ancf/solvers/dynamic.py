"""Time integration of M e'' + C e' + F_e(e) = F_ext(t) (Eq. 22): :func:`integrate` (behind
:meth:`ancf.Model.integrate`) builds one of the integrator classes of
:mod:`ancf.solvers.integrators` and runs it with output, checkpoints and progress.

Methods (``method=``): ``"central-difference"`` (velocity Verlet), ``"rk45"``,
``"generalized-alpha"`` (Chung-Hulbert, ``rho_inf``; with ``rho_inf = 1`` and
``energy_conserving`` (both defaults) the energy-momentum scheme), ``"hht"``, and
``"energy-momentum"`` by its own name.

Checkpoints (``checkpoint=PATH``, every ``checkpoint_every`` steps) are written atomically
and hold the whole solver state, including the point where the held Newton iteration matrix
was formed: ``resume=PATH`` continues bit for bit, and the answer does not depend on the
checkpoint schedule.
"""
import numpy as np

from ..errors import InputError
from ..results import TimeHistory
from .integrators import (RK45, CentralDifference, EnergyMomentum, GeneralizedAlpha, HHT, Integrator,  # noqa: F401
                          run, stable_step)
from .checks import check_state
from .linear import threads as _threads
from .system import SerialSystem

METHODS = ("central-difference", "rk45", "generalized-alpha", "hht", "energy-momentum")
CLASSES = {"central-difference": CentralDifference, "rk45": RK45, "generalized-alpha": GeneralizedAlpha,
           "hht": HHT, "energy-momentum": EnergyMomentum}


def alpha_parameters(method, rho_inf):
    """(alpha_m, alpha_f, beta, gamma) of generalized-alpha (Chung & Hulbert 1993) or HHT."""
    return (HHT if method == "hht" else GeneralizedAlpha).coefficients(rho_inf)


def make_integrator(model, dt, method="generalized-alpha", rho_inf=1.0, energy_conserving=True, **options):
    """The integrator object for ``method`` (see :data:`CLASSES`); ``generalized-alpha`` with
    ``rho_inf = 1`` and ``energy_conserving`` is :class:`EnergyMomentum`."""
    if method not in METHODS:
        raise InputError(f"method {method!r}: expected one of {', '.join(METHODS)}")
    implicit = {"newton", "newton_tol", "max_iter", "max_cuts"}
    if method in ("central-difference", "rk45"):
        options = {k: v for k, v in options.items() if k not in implicit}  # not used by explicit methods
        return CLASSES[method](model, dt, **options)
    if method == "energy-momentum" or (method == "generalized-alpha" and rho_inf == 1.0 and energy_conserving):
        return EnergyMomentum(model, dt, **options)
    return CLASSES[method](model, dt, rho_inf=rho_inf, **options)


def check_time_inputs(dt, t_end, output_every, checkpoint_every):
    """InputError naming the first of dt [s] > 0, t_end [s] >= 0 (both finite), output_every and
    checkpoint_every (positive integers) that is not so."""
    for name, val in (("dt", dt), ("t_end", t_end)):
        if not np.isfinite(val):
            raise InputError(f"{name} = {val}: must be finite")
    if dt <= 0:
        raise InputError(f"dt = {dt}: must be > 0 s")
    if t_end < 0:
        raise InputError(f"t_end = {t_end}: must be >= 0 s")
    for name, val in (("output_every", output_every), ("checkpoint_every", checkpoint_every)):
        if int(val) != val or val < 1:
            raise InputError(f"{name} = {val!r}: must be a positive integer")


def integrate(model, t_end, dt, method="generalized-alpha", rho_inf=1.0, e_init=None, v_init=None, loads=None,
              prescribed=None, rayleigh=None, output_every=1, points=None, checkpoint=None, checkpoint_every=100,
              resume=None, progress=None, newton_tol=1e-8, max_iter=20, max_cuts=8, backend=None,
              stop_after=None, energy_conserving=True, material_damping=0.0, newton="auto", linear_solver=None,
              threads=None, system=None):
    """Integrate the model from t = 0 (or a checkpoint) to ``t_end`` with step ``dt`` [s].

    ``loads``: F(t) callable or (times, forces) table of generalized forces (n_dof,) added to the
    model's loads; ``rayleigh``: (alpha, beta) for C = alpha M + beta K0; ``material_damping``:
    Kelvin-Voigt retardation time eta [s] (viscous stress eta D dE/dt); ``newton``: "auto"
    (the factorisation kept while Newton converges fast, refreshed when it slows), "full" or
    "modified" (:mod:`ancf.solvers.newton`); ``points``: reference points (x, y, z) whose
    positions are sampled (nearest node); ``progress``: True for a bar, or
    ``progress(t, steps_per_s)`` after every step; ``stop_after``: stop after that many steps
    (to test checkpoints); ``linear_solver``: "pardiso" / "superlu" (``backend``: the former
    spelling); ``threads``: threads of the element kernels and the factorisation (default by
    problem size); ``system``: a :class:`~ancf.solvers.system.System` to assemble and solve
    with. With ``rho_inf = 1`` and ``energy_conserving`` the energy-momentum scheme
    (:class:`~ancf.solvers.integrators.EnergyMomentum`) conserves energy to the Newton
    tolerance. Returns a TimeHistory.
    """
    check_time_inputs(dt, t_end, output_every, checkpoint_every)
    if model.material.rho <= 0:
        raise InputError("dynamics needs a density: Material(..., rho > 0)")
    integrator = make_integrator(model, dt, method=method, rho_inf=rho_inf, energy_conserving=energy_conserving,
                                 e_init=e_init, v_init=v_init, loads=loads, prescribed=prescribed,
                                 rayleigh=rayleigh, material_damping=material_damping, newton=newton,
                                 newton_tol=newton_tol, max_iter=max_iter, max_cuts=max_cuts,
                                 linear_solver=linear_solver or backend, threads=threads, system=system)
    hist = None
    if resume is not None:
        hist = TimeHistory(model, points)
        state = hist.load_checkpoint(resume)
        _check_resume(resume, integrator, state)
        with _threads(integrator.system.threads):
            integrator.set_state(state)
    hist = run(integrator, t_end, history=hist, output_every=output_every, points=points, checkpoint=checkpoint,
               checkpoint_every=checkpoint_every, progress=progress, stop_after=stop_after)
    check_state(model, integrator.e, "the time history's last state",
                stresses=isinstance(integrator.system, SerialSystem))  # a distributed one: its share only
    check_state(model, integrator.v, "the time history's last velocities", stresses=False)
    return hist


def _check_resume(path, integrator, state):
    """Refuse a checkpoint written by another method or step."""
    saved = state.get("parameters")
    if saved is None:
        return
    now = integrator.parameters()
    for key, value in now.items():
        old = saved.get(key)
        if old is not None and old != value:
            raise InputError(f"resume = {path!r}: the checkpoint was written with {key} = {old!r}, this run has "
                             f"{key} = {value!r}; resume with the same settings or start afresh")
