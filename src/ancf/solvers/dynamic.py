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
checkpoint schedule. A checkpoint also holds a fingerprint of the problem
(:func:`problem_fingerprint`, and the caller's ``fingerprint=`` entries, e.g. a case file's):
a resume refuses a checkpoint of another model, another step or another problem, naming what
differs.
"""
import hashlib

import numpy as np

from ..errors import AncfError, InputError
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
              threads=None, system=None, fingerprint=None):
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
    with; ``fingerprint``: {key: hash} entries stored in checkpoints beside the problem's own
    (:func:`problem_fingerprint`), a resume refusing a checkpoint whose entries differ. With
    ``rho_inf = 1`` and ``energy_conserving`` the energy-momentum scheme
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
    prints = fingerprints(integrator, fingerprint) if checkpoint is not None or resume is not None else None
    if resume is not None:
        hist = TimeHistory(model, points)
        state = hist.load_checkpoint(resume)
        _check_resume(resume, integrator, state, prints)
        with _threads.of(integrator.system):
            integrator.set_state(state)
    hist = run(integrator, t_end, history=hist, output_every=output_every, points=points, checkpoint=checkpoint,
               checkpoint_every=checkpoint_every, progress=progress, stop_after=stop_after, fingerprint=prints)
    check_state(model, integrator.e, "the time history's last state",
                stresses=isinstance(integrator.system, SerialSystem))  # a distributed one: its share only
    check_state(model, integrator.v, "the time history's last velocities", stresses=False)
    return hist


def _probes(*parts, k=3):
    """[norm, and ``k`` sums with fixed pseudo-random weights] of the values: equal to round-off
    for the same data (whatever the summation order of its assembly), changed by any change."""
    x = np.concatenate([np.ravel(np.asarray(p, dtype=float)) for p in parts])
    w = np.random.default_rng(2009).standard_normal((k, x.size))
    return [float(np.linalg.norm(x))] + [float(v) for v in w @ x]


def _digest(a):
    """sha256 of an integer array (exact)."""
    return hashlib.sha256(np.ascontiguousarray(np.asarray(a, dtype=np.int64)).tobytes()).hexdigest()[:16]


def _matrix_probes(M, k=3):
    """[x_i^T M y_i for fixed pseudo-random x_i, y_i] and the number of stored entries."""
    rng = np.random.default_rng(2009)
    X, Y = rng.standard_normal((2, M.shape[0], k))
    return [[float(v) for v in np.einsum("ik,ik->k", X, M @ Y)], [float(M.nnz)]]


def _law_probes(law):
    """Groups of numbers of a law: per ply its stiffness, kernel parameters, density, k_s,
    position through the thickness and angle."""
    groups = [[float(law.rho)]]
    for ply, z0, z1, angle in law.plies():
        try:
            groups.append(_probes(ply.stiffness()))
        except (NotImplementedError, AttributeError, AncfError):
            pass
        groups += [_probes(ply.parameters())] + [[float(x)] for x in (ply.rho, getattr(ply, "k_s", 1.0), z0, z1,
                                                                     angle)]
    return groups


def problem_fingerprint(integrator):
    """{what: fingerprint} of what defines the integrated problem besides the method and step:
    the mass matrix, the reference configuration e0, the loads (gravity, and the others at
    t = 0 and e0), the constrained coordinates and their values at t = 0, the damping, the
    material laws and the element. Numbers come in groups compared to a relative 1e-9 of each
    group's largest (:func:`differing_key`); a resume of another problem is refused, naming the
    entry that differs."""
    dyn, model = integrator.dynamics, integrator.model
    plate = getattr(model, "plate", model)
    laws = plate.materials
    return {
        "mass matrix": _matrix_probes(dyn.M.tocsr()),
        "reference configuration e0": [_probes(model.e0)],
        "gravity": [_probes(dyn.F_grav)],
        "loads": [_probes(dyn.external(0.0, model.e0))],
        "constrained coordinates": _digest(dyn.fixed),
        "constrained values": [_probes(dyn.constrained(0.0)[0])],
        "damping": [[dyn.alpha], [dyn.beta_r], [dyn.eta]],
        "material laws": " ".join(type(law).__name__ for law in laws.laws) + " " + _digest(laws.index),
        "material parameters": [g for law in laws.laws for g in _law_probes(law)],
        "element": f"{plate.element.name} {tuple(plate.order)} {tuple(plate.mass_order)}",
    }


def fingerprints(integrator, extra=None):
    """The caller's entries (``extra``, e.g. a case file's, first) and :func:`problem_fingerprint`."""
    return {**(extra or {}), **problem_fingerprint(integrator)}


def _check_resume(path, integrator, state, prints=None):
    """Refuse a checkpoint of another model size, method or step, or (when both carry one)
    another problem fingerprint."""
    n = np.shape(state.get("e"))
    if n != (integrator.model.n_dof,):
        raise InputError(f"resume = {path!r}: the checkpoint holds a model of {n[0] if n else 0} coordinates, "
                         f"this one has {integrator.model.n_dof}; resume the same model or start afresh")
    saved = state.get("parameters")
    if saved is not None:
        for key, value in integrator.parameters().items():
            old = saved.get(key)
            if old is not None and old != value:
                raise InputError(f"resume = {path!r}: the checkpoint was written with {key} = {old!r}, this run "
                                 f"has {key} = {value!r}; resume with the same settings or start afresh")
    old = state.get("fingerprint")
    if prints is None or not isinstance(old, dict):
        return  # a checkpoint of an older version carries none
    key = differing_key(old, prints)
    if key is not None:
        raise InputError(f"resume = {path!r}: the checkpoint was written for another problem: {key} differs; "
                         "resume the same problem or start afresh")


def _same(a, b, rtol=1e-9):
    """Equal fingerprint entries: groups (lists) of numbers to ``rtol`` of each group's largest
    magnitude, anything else exactly."""
    def groups(v):
        return isinstance(v, list) and all(isinstance(g, list) and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in g) for g in v)
    if not (groups(a) and groups(b)):
        return a == b
    if [len(g) for g in a] != [len(g) for g in b]:
        return False
    for ga, gb in zip(a, b):
        x, y = np.array(ga, dtype=float), np.array(gb, dtype=float)
        if np.any(np.abs(x - y) > rtol * max(np.abs(x).max(initial=0), np.abs(y).max(initial=0))):
            return False
    return True


def differing_key(old, new):
    """The first key whose entry differs between two fingerprints: of the case-file entries
    ("[section] key"), over both (one missing differs too) when both have them; of the others
    those both have."""
    def case(d):
        return [k for k in d if k.startswith("[")]
    if case(old) and case(new):
        for k in case(new) + [k for k in case(old) if k not in new]:
            if old.get(k) != new.get(k):
                return k
    for k in new:
        if not k.startswith("[") and k in old and not _same(old[k], new[k]):
            return k
    return None
