"""``ancf run CASE.toml``: validate, build, solve, and write result.json, VTK and plots.

All outputs are written into a staging folder and moved into ``out`` only when the run has
succeeded, so a bad case or a failed solve leaves no partial output and keeps earlier files.
"""
import os
import shutil
import tempfile
import time

import numpy as np

from ..io.atomic import write_json
from .build import build_model


def run_case(case, out, progress=None, backend=None, petsc_solver="auto"):
    """Run a validated case (from :func:`ancf.case.load_case`); returns the summary dict.
    ``backend="petsc"`` solves static cases with the distributed PETSc back end (under mpirun
    only rank 0 writes files), with ``petsc_solver`` "auto" (MUMPS if PETSc has it), "mumps"
    or "gamg" (CG + GAMG, for models too large to factorise)."""
    petsc_options = {"solver": petsc_solver} if backend == "petsc" else None
    t0 = time.perf_counter()
    model, point_nodes = build_model(case)  # raises CaseError before anything is written
    t_build = time.perf_counter() - t0
    kind = case["analysis"]["type"]
    writer = True
    if backend == "petsc":
        from .. import petsc
        writer = petsc.rank() == 0
        if kind in ("dynamic", "path", "buckling"):
            from ..errors import CaseError
            raise CaseError(f"{case.get('_path')}: --backend petsc solves static and modal analyses only")
    if not writer:  # other MPI ranks take part in the solve and write nothing
        if kind == "static":
            _static(case, model, point_nodes, None, progress, backend, petsc_options)
        else:
            _modal(case, model, point_nodes, None, progress, backend)
        return None
    os.makedirs(out, exist_ok=True)
    stage = tempfile.mkdtemp(prefix=".stage-", dir=out)
    try:
        summary = {"case": case.get("_path"), "title": case["title"], "analysis": kind,
                   "element": model.element.name, "elements": model.mesh.n_elements, "dofs": model.n_dof}
        t1 = time.perf_counter()
        if kind == "static":
            summary.update(_static(case, model, point_nodes, stage, progress, backend, petsc_options))
        elif kind == "modal":
            summary.update(_modal(case, model, point_nodes, stage, progress, backend))
        else:
            summary.update(_RUNNERS[kind](case, model, point_nodes, stage, progress))
        summary["backend"] = backend or "serial"
        summary["timings"] = {"build_s": t_build, "solve_and_output_s": time.perf_counter() - t1}
        write_json(os.path.join(stage, "result.json"), summary)
        for name in sorted(os.listdir(stage)):
            dst = os.path.join(out, name)
            if os.path.isdir(dst) and not os.path.islink(dst):
                shutil.rmtree(dst)
            os.replace(os.path.join(stage, name), dst)
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    return summary


def _points(model, e, nodes):
    return [{"node": int(n), "reference": model.mesh.nodes[n].tolist(),
             "displacement": (e[12 * n:12 * n + 3] - model.e0[12 * n:12 * n + 3]).tolist()} for n in nodes]


def _static(case, model, nodes, stage, progress, backend=None, petsc=None):
    from .. import plot
    from ..io.vtk import write_series, write_vtu
    a, o = case["analysis"], case["output"]
    states = []
    result = model.solve_static(steps=a["steps"], linear=a["linear"], backend=backend, petsc=petsc,
                                callback=lambda lam, e: (states.append((lam, e.copy())),
                                                         progress and progress(f"load factor {lam:.3g}")))
    if stage is None:
        return {}
    u = result.displacements()
    out = {"converged": result.converged, "load_factors": result.load_factors,
           "newton_iterations": result.iterations, "max_displacement": float(np.abs(u).max()),
           "points": _points(model, result.e, nodes)}
    if o["vtk"]:
        if len(states) > 1:
            write_series(model, os.path.join(stage, "vtk"), "static", [s[0] for s in states], [s[1] for s in states])
        write_vtu(model, os.path.join(stage, "result.vtu"), result.e)
    if o["plots"] and len(states) > 1:
        node = nodes[0] if nodes else int(np.argmax(np.linalg.norm(u, axis=1)))
        rows = [{"mesh": lam, "u": float(np.linalg.norm(e[12 * node:12 * node + 3] - model.e0[12 * node:12 * node + 3])),
                 "element": f"node {node}"} for lam, e in states]
        plot.load_displacement(rows, os.path.join(stage, "load_displacement.png"))
    return out


def _modal(case, model, nodes, stage, progress, backend=None):
    from .. import plot
    from ..io.vtk import write_series
    a, o = case["analysis"], case["output"]
    modal = model.solve_modes(a["modes"], backend=backend)
    if stage is None:
        return {}
    if progress:
        progress("modes")
    out = {"modes": modal.rows(), "rigid_body_modes": int(modal.n_rigid)}
    size = np.ptp(model.mesh.nodes, axis=0).max()
    shapes = [model.e0 + 0.1 * size * modal.shapes[:, i] / max(np.abs(modal.shapes[:, i]).max(), 1e-300)
              for i in range(modal.shapes.shape[1])]
    if o["vtk"]:
        write_series(model, os.path.join(stage, "vtk"), "modes", np.arange(1, len(shapes) + 1), shapes)
    if o["plots"]:
        idx = list(range(modal.n_rigid, min(len(modal.omega), modal.n_rigid + 8)))
        plot.mode_panel(modal, idx, os.path.join(stage, "modes.png"),
                        [f"mode {i + 1}: {modal.classes[i]}\n{modal.hz[i]:.4g} Hz" for i in idx])
    return out


def _dynamic(case, model, nodes, stage, progress):
    from .. import plot
    a, o = case["analysis"], case["output"]
    v0 = None
    if a["initial_spin"] is not None:
        X = model.e0.reshape(-1, 4, 3).copy()
        X[:, 0] -= model.mesh.nodes.mean(axis=0)
        v0 = np.cross(np.asarray(a["initial_spin"], float), X).ravel()
    hist = model.integrate(a["t_end"], a["dt"], method=a["method"], rho_inf=a["rho_inf"], v_init=v0,
                           rayleigh=tuple(a["rayleigh"]) if a["rayleigh"] else None,
                           progress=(lambda t, r: progress(f"t = {t:.4g} s, {r:.0f} steps/s")) if progress else None)
    en = hist.energy
    total = hist.total_energy
    out = {"steps": hist.steps, "t_end": float(hist.t[-1]),
           "energy": {k: {"initial": float(v[0]), "final": float(v[-1])} for k, v in en.items()},
           "energy_balance_error": float(np.abs(total - total[0]).max()),
           "points": _points(model, hist.e[-1], nodes)}
    if o["vtk"]:
        hist.to_vtk(os.path.join(stage, "vtk"), "dynamic", every=o["every"])
    hist.save_npz(os.path.join(stage, "history.npz"))
    if o["plots"]:
        plot.energies(hist, os.path.join(stage, "energy.png"))
        if nodes:
            plot.trajectory(hist.positions(nodes[0]), os.path.join(stage, "trajectory.png"))
    return out


def _path(case, model, nodes, stage, progress):
    """Path following: result.json with the path, load_displacement.png, a VTK series."""
    a, o = case["analysis"], case["output"]
    node = model.mesh.nearest_node(a["at"]) if a["at"] is not None else (nodes[0] if nodes else None)
    result = model.solve_path(control=a["control"], constraint=a["constraint"], load_factor=a["load_factor"],
                              displacement=a["displacement"], node=node, coordinate=a["coordinate"],
                              steps=a["steps"], max_steps=a["max_steps"],
                              progress=(lambda lam, its: progress(f"load factor {lam:.4g}")) if progress else None)
    out = {"converged": result.converged, "stopped": result.stopped, "steps": len(result) - 1,
           "load_factors": result.load_factors.tolist(), "negative_pivots": result.negative_pivots.tolist(),
           "newton_iterations": result.iterations.tolist(), "counters": result.counters.as_dict(),
           "limit_points": result.limit_points().tolist(), "stability_changes": result.stability_changes().tolist(),
           "points": _points(model, result.e, nodes)}
    if node is not None:
        out["monitored"] = {"node": int(node), "coordinate": a["coordinate"],
                            "reference": model.mesh.nodes[node].tolist(), "displacement": result.values().tolist()}
    np.savez_compressed(os.path.join(stage, "path.npz"), load_factors=result.load_factors, states=result.states,
                        negative_pivots=result.negative_pivots)
    if o["vtk"]:
        result.to_vtk(os.path.join(stage, "vtk"), "path")
    if o["plots"]:
        if node is None:  # the node that moved most
            node = int(np.argmax(np.linalg.norm((result.e - model.e0).reshape(-1, 12)[:, :3], axis=1)))
        result.plot(os.path.join(stage, "load_displacement.png"), node=node, name=a["coordinate"])
    return out


def _buckling(case, model, nodes, stage, progress):
    """Linearised buckling: result.json with the load factors, the mode shapes as VTK and a plot."""
    a, o = case["analysis"], case["output"]
    result = model.solve_buckling(k=a["modes"])
    if progress:
        progress("buckling")
    out = {"load_factors": result.load_factors.tolist(), "modes": result.rows()}
    if o["vtk"]:
        result.to_vtk(os.path.join(stage, "vtk"))
    if o["plots"]:
        result.plot(os.path.join(stage, "buckling_modes.png"))
    return out


_RUNNERS = {"static": _static, "modal": _modal, "dynamic": _dynamic, "path": _path, "buckling": _buckling}
