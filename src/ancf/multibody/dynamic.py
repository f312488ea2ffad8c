"""``model.integrate`` for a model with bodies, joints or springs (see
:mod:`ancf.multibody.integrators`): the same options as
:func:`ancf.solvers.dynamic.integrate`; returns a :class:`MechanismHistory`."""

from ..solvers.dynamic import _check_resume, check_time_inputs, fingerprints
from ..solvers.integrators import run
from ..solvers.linear import threads as _threads
from .integrators import make_integrator
from .results import MechanismHistory


def integrate(mech, t_end, dt, method="generalized-alpha", rho_inf=1.0, e_init=None, v_init=None, loads=None,
              prescribed=None, rayleigh=None, output_every=1, points=None, checkpoint=None, checkpoint_every=100,
              resume=None, progress=None, newton_tol=1e-8, max_iter=20, max_cuts=8, stop_after=None,
              energy_conserving=True, material_damping=0.0, newton="auto", linear_solver=None, threads=None,
              system=None, fingerprint=None):
    """Integrate the mechanism from t = 0 (or a checkpoint) to ``t_end`` with step ``dt`` [s];
    ``v_init`` defaults to the bodies' initial velocities (projected onto the constraints)."""
    check_time_inputs(dt, t_end, output_every, checkpoint_every)
    integrator = make_integrator(mech, dt, method=method, rho_inf=rho_inf, energy_conserving=energy_conserving,
                                 e_init=e_init, v_init=v_init, loads=loads, prescribed=prescribed, rayleigh=rayleigh,
                                 material_damping=material_damping, newton=newton, newton_tol=newton_tol,
                                 max_iter=max_iter, max_cuts=max_cuts, linear_solver=linear_solver, threads=threads,
                                 system=system)
    hist = MechanismHistory(mech, points)
    prints = fingerprints(integrator, fingerprint) if checkpoint is not None or resume is not None else None
    if resume is not None:
        state = hist.load_checkpoint(resume)
        _check_resume(resume, integrator, state, prints)
        with _threads.of(integrator.system):
            integrator.set_state(state)
    hist.integrator = integrator
    return run(integrator, t_end, history=hist, output_every=output_every, points=points, checkpoint=checkpoint,
               checkpoint_every=checkpoint_every, progress=progress, stop_after=stop_after, fingerprint=prints)
