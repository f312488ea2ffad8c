"""``ancf run CASE.toml``: validate, build, solve, and write result.json, VTK and plots.

The outputs are written into a staging folder beside ``out`` which then replaces ``out`` as a
whole (:func:`ancf.io.atomic.output_folder`): a bad case, a failed solve or an interrupt
leaves no partial output and the earlier folder exactly as it was.
"""
import contextlib
import hashlib
import json
import math
import os
import time

import numpy as np

from ..errors import CaseError, InputError
from ..io.atomic import check_output_folder, output_folder, write_json
from ..solvers.checks import check_state
from .build import build_model

#: a dynamic case with more steps than this is refused unless ``allow_long`` is set
MAX_STEPS = 10_000_000


def checkpoint_path(out):
    """The checkpoint file of a dynamic run into ``out``: beside the folder, not inside it (the
    folder is replaced as a whole when the run ends)."""
    return os.path.abspath(out).rstrip(os.sep) + ".checkpoint.npz"


def dynamic_steps(t_end, dt):
    """Number of time steps from 0 to t_end with step dt (the last one may be shorter)."""
    return max(0, math.ceil(t_end / dt - 1e-9))


def check_steps(n, what, allow_long=False, option="--allow-long"):
    """Refuse more than MAX_STEPS time steps unless ``allow_long``."""
    if n > MAX_STEPS and not allow_long:
        raise CaseError(f"{what}: {n:.4g} time steps (more than {MAX_STEPS:.0e}); use a larger dt or a "
                        f"shorter t_end, or pass {option} to run it anyway")


def history_bytes(n_stored, n_dof):
    """Memory of a time history storing e and v at ``n_stored`` instants. [bytes]"""
    return 16 * n_stored * n_dof + 64 * n_stored


def run_case(case, out, progress=None, backend=None, petsc_solver="auto", resume=False, allow_long=False,
             check_memory=True, note=None):
    """Run a validated case (from :func:`ancf.case.load_case`); returns the summary dict.

    ``backend="petsc"`` solves static cases with the distributed PETSc back end (under mpirun
    only rank 0 writes files), with ``petsc_solver`` "auto" (MUMPS if PETSc has it), "mumps"
    or "gamg" (CG + GAMG, for models too large to factorise). ``resume``: continue a dynamic
    analysis from ``OUT.checkpoint.npz`` (written every ``[analysis] checkpoint_every``
    steps). ``allow_long``: run more than :data:`MAX_STEPS` steps. ``check_memory=False``:
    skip the memory estimates. ``note(text)`` receives one-line notes (step count, estimates).
    """
    src = case.get("_path", "<case>")
    kind = case["analysis"]["type"]
    a = case["analysis"]
    note = note or (lambda text: None)
    petsc_options = {"solver": petsc_solver} if backend == "petsc" else None
    writer = True
    if backend == "petsc":
        from .. import petsc
        writer = petsc.rank() == 0
        if kind in ("dynamic", "path", "buckling"):
            raise CaseError(f"{src}: --backend petsc solves static and modal analyses only")
    ckpt = checkpoint_path(out)
    if resume:
        if kind != "dynamic":
            raise CaseError(f"{src}: --resume continues a dynamic analysis; this one is {kind}")
        if not os.path.isfile(ckpt):
            raise CaseError(f"{src}: --resume: no checkpoint {ckpt} (set [analysis] checkpoint_every and run "
                            "without --resume first)")
    if kind == "dynamic":
        n_steps = dynamic_steps(a["t_end"], a["dt"])
        check_steps(n_steps, f"{src}: [analysis] t_end / dt", allow_long)
    if kind == "static":
        from ..solvers.static import check_load_steps
        try:
            check_load_steps(a["steps"])
        except InputError as exc:
            raise CaseError(f"{src}: [analysis] {exc}") from None
    if writer:
        check_output_folder(out, "--out")  # before anything runs
    t0 = time.perf_counter()
    model, points = build_model(case, check_memory=check_memory, model_memory=backend != "petsc")
    t_build = time.perf_counter() - t0
    if kind in ("modal", "buckling") and a["modes"] > model.n_dof:
        raise CaseError(f"{src}: [analysis] modes = {a['modes']}: the model has {model.n_dof} coordinates, so at "
                        f"most {model.n_dof} modes")
    if kind in _STABILITY and model.multibody:
        raise CaseError(f"{src}: [analysis] type = {kind!r}: path following and buckling take a plate without "
                        "bodies, joints or springs; use a static analysis with load steps for the mechanism")
    if kind == "dynamic":
        stored = n_steps // case["output"]["every"] + 2
        if check_memory:
            from ..mesh import check_memory as check_bytes
            check_bytes(history_bytes(stored, model.n_dof), f"{src}: the time history ({stored} stored states of "
                        f"{model.n_dof} coordinates)", remedy="store fewer states ([output] every) or use a "
                        "coarser mesh")
        note(f"dynamic analysis: {n_steps} steps of dt = {a['dt']:g} s to t_end = {a['t_end']:g} s "
             f"({a['method']}); the progress bar shows the remaining time")
    if resume:
        _check_checkpoint(ckpt, model, case, src)
    if not writer:  # other MPI ranks take part in the solve and write nothing
        if kind == "static":
            _static(case, model, points, None, progress, backend, petsc_options)
        else:
            _modal(case, model, points, None, progress, backend)
        return None
    with output_folder(out, "--out") as stage:
        summary = {"case": src, "title": case["title"], "analysis": kind,
                   "element": model.element.name, "elements": model.mesh.n_elements, "dofs": model.n_dof}
        if len(model.mesh.reoriented):
            summary["reoriented_elements"] = model.mesh.reoriented.tolist()
        t1 = time.perf_counter()
        if kind == "static":
            summary.update(_static(case, model, points, stage, progress, backend, petsc_options, note=note))
        elif kind == "modal":
            summary.update(_modal(case, model, points, stage, progress, backend, note=note))
        elif kind == "dynamic":
            summary.update(_dynamic(case, model, points, stage, progress, ckpt, resume, note))
        else:
            summary.update(_STABILITY[kind](case, model, points, stage, progress, note=note))
        summary["backend"] = backend or "serial"
        summary["timings"] = {"build_s": t_build, "solve_and_output_s": time.perf_counter() - t1}
        write_json(os.path.join(stage, "result.json"), summary)
    return summary


#: [analysis] keys a resume may change (the other settings, the [output] table aside, define the problem)
RESUMABLE = ("t_end", "checkpoint_every")
#: sections of a case that define the problem (a resume must not change any of their keys)
PROBLEM_TABLES = ("geometry", "element", "material", "analysis")
PROBLEM_LISTS = ("regions", "constraints", "loads", "bodies", "joints", "springs")


def _hash(value):
    return hashlib.sha256(json.dumps(value, sort_keys=True, default=repr).encode()).hexdigest()[:16]


def case_fingerprint(case):
    """{"[section] key": hash} of every key that defines the problem: the mesh (and the content
    of a mesh file), element, material(s), regions, constraints, loads, bodies, joints, springs
    and the analysis settings except :data:`RESUMABLE` (a checkpoint stores it; a resume
    names the first key that differs)."""
    out = {}
    for section in PROBLEM_TABLES:
        for key, value in case[section].items():
            if not (section == "analysis" and key in RESUMABLE) and not key.startswith("_"):
                out[f"[{section}] {key}"] = _hash(value)
    g = case["geometry"]
    if g.get("file"):
        src = case.get("_path", "<case>")
        base = os.path.dirname(os.path.abspath(src)) if src != "<case>" else "."
        with contextlib.suppress(OSError):
            with open(os.path.join(base, g["file"]), "rb") as fh:
                out["[geometry] file"] = _hash([g["file"], hashlib.sha256(fh.read()).hexdigest()])
    for name, table in sorted(case["materials"].items()):
        for key, value in table.items():
            out[f"[materials.{name}] {key}"] = _hash(value)
    for section in PROBLEM_LISTS:
        for i, item in enumerate(case[section]):
            for key, value in item.items():
                if not key.startswith("_"):
                    out[f"[[{section}]] #{i + 1} {key}"] = _hash(value)
    return out


def _check_checkpoint(path, model, case, src):
    """Refuse a checkpoint that does not belong to this case: unreadable, another mesh, another
    dt, a time beyond t_end, or another problem (a key of :func:`case_fingerprint` differs)."""
    from ..results import CHECKPOINT_ERRORS
    from ..solvers.dynamic import differing_key
    a = case["analysis"]
    try:
        with np.load(path) as d:
            dt, t, n = float(d["state_dt"]), float(d["state_t"]), int(d["state_e"].shape[0])
            saved = json.loads(str(d["json_fingerprint"][()])) if "json_fingerprint" in d.files else None
    except CHECKPOINT_ERRORS as exc:
        raise CaseError(f"{src}: --resume: {path} is not a readable checkpoint of ancf (truncated or damaged: "
                        f"{type(exc).__name__}: {exc})") from None
    if n != model.n_dof:
        raise CaseError(f"{src}: --resume: {path} holds a model of {n} coordinates, the case {model.n_dof}")
    if dt != a["dt"]:
        raise CaseError(f"{src}: --resume: {path} was written with dt = {dt:g} s, the case has dt = {a['dt']:g} s")
    if t > a["t_end"] + 1e-12 * max(1.0, a["t_end"]):
        raise CaseError(f"{src}: --resume: {path} is at t = {t:g} s, beyond t_end = {a['t_end']:g} s")
    if not isinstance(saved, dict) or not any(k.startswith("[") for k in saved):
        raise CaseError(f"{src}: --resume: {path} holds no fingerprint of a case (written by an older ancf or "
                        "by the Python API); run without --resume")
    key = differing_key(saved, case_fingerprint(case))
    if key is not None:
        raise CaseError(f"{src}: --resume: {path} was written for another problem: {key} differs (a resume may "
                        f"change only [analysis] {' and '.join(RESUMABLE)} and [output]); run without --resume")


def _points(model, e, points):
    return [p.describe(e) for p in points]


def _static(case, model, points, stage, progress, backend=None, petsc=None, note=None):
    from .. import plot
    note = note or (lambda text: None)
    from ..io.vtk import write_series, write_vtu
    a, o = case["analysis"], case["output"]
    states = []
    result = model.solve_static(steps=a["steps"], linear=a["linear"], backend=backend, petsc=petsc,
                                callback=lambda lam, e: (states.append((lam, e.copy())),
                                                         progress and progress(f"load factor {lam:.3g}")))
    if stage is None:
        return {}
    check_state(model, result.e, "the static solution", linear=result.linear)  # before anything is written
    u = result.displacements()
    out = {"converged": result.converged, "load_factors": result.load_factors,
           "newton_iterations": result.iterations, "max_displacement": float(np.abs(u).max()),
           "points": _points(model, result.e, points)}
    if o["vtk"]:
        if len(states) > 1:
            note(f"writing {len(states)} load steps as a VTK series: vtk/static.pvd")
            write_series(model, os.path.join(stage, "vtk"), "static", [s[0] for s in states], [s[1] for s in states])
        note("writing result.vtu")
        write_vtu(model, os.path.join(stage, "result.vtu"), result.e, linear=result.linear)
    if model.multibody:  # bodies, joint reactions (and their VTK)
        from ..multibody.case import multibody_summary
        out["multibody"] = multibody_summary(result, stage if o["vtk"] else None)
    if o["plots"] and len(states) > 1:
        if points:
            p, label = points[0], f"point {points[0].reference}"
            norm = [float(np.linalg.norm(p.displacement(e))) for _, e in states]
        else:
            node = int(np.argmax(np.linalg.norm(u, axis=1)))
            label = f"node {node}"
            norm = [float(np.linalg.norm(e[12 * node:12 * node + 3] - model.e0[12 * node:12 * node + 3]))
                    for _, e in states]
        rows = [{"mesh": lam, "u": un, "element": label} for (lam, _), un in zip(states, norm)]
        note("drawing load_displacement.png")
        plot.load_displacement(rows, os.path.join(stage, "load_displacement.png"))
    return out


def _modal(case, model, points, stage, progress, backend=None, note=None):
    """Modes: result.json with every mode and its class, the shapes as VTK, modes.png; a
    progress line (``note``) before each phase: eigen-solve, classification, VTK, plot."""
    from .. import plot
    from ..io.vtk import write_series
    a, o = case["analysis"], case["output"]
    note = note or (lambda text: None)
    note(f"modal analysis: eigen-solve for the {a['modes']} lowest modes of {model.n_dof} coordinates")
    t0 = time.perf_counter()
    modal = model.solve_modes(a["modes"], backend=backend)
    if stage is None:
        return {}
    note(f"eigen-solve done in {time.perf_counter() - t0:.1f} s: {len(modal.omega)} modes "
         f"({int(modal.n_rigid)} rigid-body); classifying them by their strain energy")
    check_state(model, modal.shapes.T, "the mode shapes", stresses=False)
    if progress:
        progress("modes")
    out = {"modes": modal.rows(), "rigid_body_modes": int(modal.n_rigid)}
    size = np.ptp(model.mesh.nodes, axis=0).max()
    shapes = [model.e0 + 0.1 * size * modal.shapes[:, i] / max(np.abs(modal.shapes[:, i]).max(), 1e-300)
              for i in range(modal.shapes.shape[1])]
    if o["vtk"]:
        note(f"writing {len(shapes)} mode shapes as a VTK series: vtk/modes.pvd")
        # the modes of K_0 phi = omega^2 M phi: the linearised strain and stress of each scaled shape
        write_series(model, os.path.join(stage, "vtk"), "modes", np.arange(1, len(shapes) + 1), shapes, linear=True)
    if o["plots"]:
        idx = list(range(modal.n_rigid, min(len(modal.omega), modal.n_rigid + 8)))
        note(f"drawing {len(idx)} modes: modes.png")
        plot.mode_panel(modal, idx, os.path.join(stage, "modes.png"),
                        [f"mode {i + 1}: {modal.classes[i]}\n{modal.hz[i]:.4g} Hz" for i in idx])
    return out


def centre_of_mass(model, es):
    """Centre of mass (1/m) int rho r dV of the plate in configuration(s) e: with T_c the rigid
    translation along c, m = T_c^T M T_c and m x_c = T_c^T M e (rigid-body coordinates after the
    plate's are left out). Shape: (n_dof,) -> (3,), (n, n_dof) -> (n, 3). [m]"""
    M = model.mass_matrix()
    T = np.zeros((model.n_dof, 3))
    for c in range(3):
        T[c::12, c] = 1.0
    MT = M @ T  # (n_dof, 3)
    mass = T[:, 0] @ MT[:, 0]
    return np.asarray(es)[..., :model.n_dof] @ MT / mass


class _Estimate:
    """Wraps the progress callback: one note with the measured rate and the remaining time once
    the run has gone for a second (or 50 steps)."""

    def __init__(self, n_steps, dt, note, progress):
        self.n, self.dt, self.note, self.progress = n_steps, dt, note, progress
        self.t0 = time.perf_counter()
        self.done = False
        self.calls = 0

    def __call__(self, t, rate):
        self.calls += 1
        if not self.done and (time.perf_counter() - self.t0 > 1.0 or self.calls >= 50):
            self.done = True
            left = max(self.n - round(t / self.dt), 0)
            self.note(f"measured {rate:.3g} steps/s: about {_duration(left / max(rate, 1e-12))} for the "
                      f"remaining {left} steps")
        if self.progress:
            self.progress(f"t = {t:.4g} s, {rate:.0f} steps/s")


def _duration(s):
    if s < 120:
        return f"{s:.0f} s"
    if s < 7200:
        return f"{s / 60:.0f} min"
    if s < 2 * 86400:
        return f"{s / 3600:.1f} h"
    return f"{s / 86400:.1f} days"


def _dynamic(case, model, points, stage, progress, ckpt, resume, note):
    from .. import plot
    a, o = case["analysis"], case["output"]
    v0 = None
    if a["initial_spin"] is not None:
        X = model.e0.reshape(-1, 4, 3).copy()
        X[:, 0] -= model.mesh.nodes.mean(axis=0)
        v0 = np.cross(np.asarray(a["initial_spin"], float), X).ravel()
    n_steps = dynamic_steps(a["t_end"], a["dt"])
    options = {}
    if a["checkpoint_every"] is not None:
        options.update(checkpoint=ckpt, checkpoint_every=a["checkpoint_every"])
        note(f"checkpoint every {a['checkpoint_every']} steps: {ckpt}")
    if resume:
        options["resume"] = ckpt
        note(f"resuming from {ckpt}")
    hist = model.integrate(a["t_end"], a["dt"], method=a["method"], rho_inf=a["rho_inf"], v_init=v0,
                           rayleigh=tuple(a["rayleigh"]) if a["rayleigh"] else None, output_every=o["every"],
                           progress=_Estimate(n_steps, a["dt"], note, progress), fingerprint=case_fingerprint(case),
                           **options)
    e_all = hist.e
    check_state(model, e_all, "the time history")  # every stored state, the last one's stresses
    en = hist.energy
    total = hist.total_energy
    com = centre_of_mass(model, e_all[[0, -1]])
    out = {"steps": hist.steps, "t_end": float(hist.t[-1]), "stored_states": len(hist.t),
           "energy": {k: {"initial": float(v[0]), "final": float(v[-1])} for k, v in en.items()},
           "energy_balance_error": float(np.abs(total - total[0]).max()),
           "centre_of_mass": {"initial": com[0].tolist(), "final": com[1].tolist()},
           "points": _points(model, e_all[-1], points)}
    if model.multibody:  # bodies, joint reactions, constraint residuals (to_vtk draws the bodies)
        from ..multibody.case import multibody_summary
        out["multibody"] = multibody_summary(hist)
    if o["vtk"]:
        note(f"writing {len(hist.t)} stored states as a VTK series: vtk/dynamic.pvd")
        hist.to_vtk(os.path.join(stage, "vtk"), "dynamic", every=1)
    note("writing history.npz")
    hist.save_npz(os.path.join(stage, "history.npz"))
    if o["plots"]:
        note("drawing energy.png" + (" and trajectory.png" if points else ""))
        plot.energies(hist, os.path.join(stage, "energy.png"))
        if points:
            plot.trajectory(points[0].position(e_all), os.path.join(stage, "trajectory.png"),
                            title=f"trajectory of the point {points[0].reference}", t=hist.t)
    return out


def _path(case, model, points, stage, progress, note=None):
    """Path following: result.json with the path, load_displacement.png, a VTK series."""
    a, o = case["analysis"], case["output"]
    note = note or (lambda text: None)
    node = model.mesh.nearest_node(a["at"]) if a["at"] is not None else (model.mesh.nearest_node(points[0].reference) if points else None)
    result = model.solve_path(control=a["control"], constraint=a["constraint"], load_factor=a["load_factor"],
                              displacement=a["displacement"], node=node, coordinate=a["coordinate"],
                              steps=a["steps"], max_steps=a["max_steps"],
                              progress=(lambda lam, its: progress(f"load factor {lam:.4g}")) if progress else None)
    check_state(model, result.states, "the equilibrium path")
    out = {"converged": result.converged, "stopped": result.stopped, "steps": len(result) - 1,
           "load_factors": result.load_factors.tolist(), "negative_pivots": result.negative_pivots.tolist(),
           "newton_iterations": result.iterations.tolist(), "counters": result.counters.as_dict(),
           "limit_points": result.limit_points().tolist(), "stability_changes": result.stability_changes().tolist(),
           "points": _points(model, result.e, points)}
    if node is not None:
        out["monitored"] = {"node": int(node), "coordinate": a["coordinate"],
                            "reference": model.mesh.nodes[node].tolist(), "displacement": result.values().tolist()}
    np.savez_compressed(os.path.join(stage, "path.npz"), load_factors=result.load_factors, states=result.states,
                        negative_pivots=result.negative_pivots)
    if o["vtk"]:
        note(f"writing {len(result)} states of the path as a VTK series: vtk/path.pvd")
        result.to_vtk(os.path.join(stage, "vtk"), "path")
    if o["plots"]:
        note("drawing load_displacement.png")
        if node is None:  # the node that moved most
            node = int(np.argmax(np.linalg.norm((result.e - model.e0).reshape(-1, 12)[:, :3], axis=1)))
        result.plot(os.path.join(stage, "load_displacement.png"), node=node, name=a["coordinate"])
    return out


def _buckling(case, model, points, stage, progress, note=None):
    """Linearised buckling: result.json with the load factors, the mode shapes as VTK and a plot."""
    a, o = case["analysis"], case["output"]
    note = note or (lambda text: None)
    result = model.solve_buckling(k=a["modes"])
    if progress:
        progress("buckling")
    out = {"load_factors": result.load_factors.tolist(), "modes": result.rows()}
    if o["vtk"]:
        note(f"writing {len(result.load_factors)} buckling modes as a VTK series: vtk/buckling.pvd")
        result.to_vtk(os.path.join(stage, "vtk"))
    if o["plots"]:
        note("drawing buckling_modes.png")
        result.plot(os.path.join(stage, "buckling_modes.png"))
    return out


_STABILITY = {"path": _path, "buckling": _buckling}
