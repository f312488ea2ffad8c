"""Benchmark: do the defaults lose to a manual setting? Writes JSON and prints a table.

Each case runs once with every setting left at its default and then with the manual settings a
user would try: the Newton strategy, the number of load steps, the first step's rotation limit
and the number of threads (statics); the strategy and threads (dynamics); threads and linear
solver (the linear Table 1 solve and the modes). Rounds are interleaved (every setting once per
round, ``--repeat`` rounds, best time kept), so a slow minute of the shared machine hits all
settings alike. The ratio is the default's time over the best setting's; the Newton counters
(corrections, tangents, steps, cut-backs) come with it, since they do not depend on the load.

    PYTHONPATH=src python benchmarks/bench_defaults.py [--quick] [--repeat 2] [--cases a,b]

Cases (P48ans-eas unless named): Table 1 at 128 x 128 (P48, linear), Sze's end-loaded
cantilever 7 x 1, the roll-up by an end moment 10 x 1, the slit annulus 7 x 35, the pull-out
cylinder 8 x 8 and the pinched hemisphere 8 x 8 at P = 400 (thin curved shells in large
deflection), the released strip 10 x 1 (0.2 s in
200 steps), the plate pendulum (4 x 2, 0.2 s) and 20 modes of a free 64 x 64 plate (P48).
"""
import argparse
import json
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def _statics(build):
    def run(kw):
        r = build().solve_static(**kw)
        if not r.converged:
            raise RuntimeError("not converged")
        return r.counters
    grid = [{}]
    for newton in ("full", "auto"):
        grid += [dict(newton=newton, rotation_limit=0.0)] + [dict(newton=newton, steps=s) for s in (2, 4, 8)]
    grid += [dict(newton="auto"), dict(threads=1), dict(threads=2)]
    return run, grid


def _dynamics(build, t_end, dt):
    def run(kw):
        return build().integrate(t_end, dt, output_every=10 ** 9, **kw).counters
    grid = [{}, dict(newton="full"), dict(newton="modified"), dict(newton="auto"), dict(threads=1), dict(threads=2)]
    return run, grid


def _solvers():
    from ancf.solvers.linear import available_backends
    return [b for b in ("pardiso", "superlu") if b in available_backends()]


def cases(quick):
    import ancf
    from ancf.studies import examples, large_rotation as lr, path_benchmarks as pb, table1

    def rollup(n):
        mesh, model = lr._strip(n, "P48ans-eas")
        model.add_end_moment(mesh.edge("x1"), 2 * np.pi * lr.strip_EI() / lr.STRIP["L"], (0, -1, 0))
        return model

    def strip(n):
        mesh = ancf.rectangle(1.0, 0.1, n, 1, 0.01)
        model = ancf.Model(mesh, ancf.Material(2.1e11, 0.3, 7850.0), element="P48ans-eas")
        model.fix(mesh.edge("x0"), "all")
        model.add_gravity()
        return model

    n_t1, n_modes, n_ann = (16, 16, (4, 20)) if quick else (128, 64, (7, 35))
    steps = 20 if quick else 200

    def table1_run(kw):
        return table1.build_model("P48", 0.3, n_t1).solve_static(linear=True, **kw).counters

    def modes_run(kw):
        model = ancf.Model(ancf.rectangle(1.0, 1.0, n_modes, n_modes, 0.01), ancf.Material(2.1e11, 0.3, 7850.0))
        modes = model.solve_modes(20, **kw)
        return {"omega_1": float(modes.elastic_omega[0])}

    solver_grid = [{}] + [dict(threads=t) for t in (1, 2)] + [dict(linear_solver=b) for b in _solvers()]
    yield f"Table 1 {n_t1} x {n_t1} (P48, linear)", table1_run, solver_grid
    yield "Sze end shear 7 x 1", *_statics(lambda: pb.end_shear_cantilever(7)[0])
    yield "roll-up 10 x 1", *_statics(lambda: rollup(10))
    yield f"slit annulus {n_ann[0]} x {n_ann[1]}", *_statics(lambda: pb.slit_annulus(*n_ann, element="P48ans-eas")[0])
    yield "pull-out cylinder 8 x 8", *_statics(lambda: pb.pullout_cylinder(8)[0])
    yield "pinched hemisphere 8 x 8, P = 400", *_statics(lambda: pb.hemisphere(8, P=400.0)[0])
    yield f"released strip 10 x 1, {steps} steps", *_dynamics(lambda: strip(10), steps * 1e-3, 1e-3)
    yield f"pendulum 4 x 2, {steps} steps", *_dynamics(lambda: examples.pendulum_model(2)[0], steps * 1e-3, 1e-3)
    yield f"20 modes {n_modes} x {n_modes} (P48)", modes_run, solver_grid


def _counters(c):
    return c if isinstance(c, dict) else c.as_dict()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="small sizes (checks that it runs)")
    ap.add_argument("--repeat", type=int, default=2, help="interleaved rounds (best time kept)")
    ap.add_argument("--cases", default="", help="comma-separated substrings of the case names to run")
    ap.add_argument("--json", default=os.path.join(HERE, "results", "defaults.json"))
    args = ap.parse_args(argv)
    wanted = [w.strip().lower() for w in args.cases.split(",") if w.strip()]
    out = {"machine": {"cpus": os.cpu_count(), "load_average": os.getloadavg()}, "repeat": args.repeat, "cases": []}
    for name, run, grid in cases(args.quick):
        if wanted and not any(w in name.lower() for w in wanted):
            continue
        run(grid[0])  # compile and warm up (not timed)
        best = [np.inf] * len(grid)
        counters = [None] * len(grid)
        for _ in range(args.repeat):
            for i, kw in enumerate(grid):
                t0 = time.perf_counter()
                try:
                    counters[i] = _counters(run(kw))
                except Exception as exc:  # a setting that fails is listed, not timed
                    counters[i] = {"error": f"{type(exc).__name__}: {exc}"[:120]}
                    continue
                best[i] = min(best[i], time.perf_counter() - t0)
        k = int(np.argmin(best))
        rows = [{"setting": kw or "defaults", "seconds": None if not np.isfinite(t) else t, "counters": c}
                for kw, t, c in zip(grid, best, counters)]
        case = {"case": name, "rows": rows, "best": rows[k]["setting"], "ratio": best[0] / best[k]}
        out["cases"].append(case)
        print(f"  {name}: defaults {best[0]:.3f} s, best {best[k]:.3f} s ({case['best']}), "
              f"ratio {case['ratio']:.2f}", file=sys.stderr, flush=True)
    out["machine"]["load_average_after"] = os.getloadavg()
    os.makedirs(os.path.dirname(os.path.abspath(args.json)), exist_ok=True)
    with open(args.json, "w") as fh:
        json.dump(out, fh, indent=2, default=str)
    print("| case | defaults [s] | best manual setting | its time [s] | defaults / best | defaults: corrections, tangents, steps, cut-backs |")
    print("|---|---|---|---|---|---|")
    for case in out["cases"]:
        d = case["rows"][0]
        c = d["counters"] or {}
        b = next(r for r in case["rows"] if r["setting"] == case["best"])
        counts = ", ".join(str(c.get(k, "-")) for k in ("iterations", "assemblies", "steps", "cutbacks"))
        print(f"| {case['case']} | {d['seconds']:.3f} | {case['best']} | {b['seconds']:.3f} | {case['ratio']:.2f} | {counts} |")
    print(f"wrote {args.json}; load average {out['machine']['load_average']} -> {out['machine']['load_average_after']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
