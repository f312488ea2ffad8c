"""Benchmark of one Newton iteration on small models (the multibody user's case: small models,
many iterations): the end-moment roll-up of a strip on n x 1 elements in full Newton on one
thread, each state evaluated once (forces and tangent in one kernel call, ``Newton.fuse``) and
as before (a forces call per state plus a tangent call per correction). Prints ms per Newton
correction and the kernel's share, and the ratio of the two in one run; writes JSON.

Indicative only on a shared machine: ratios within one run (interleaved rounds, the median).

    PYTHONPATH=src python benchmarks/bench_newton.py [--quick] [--json PATH]
"""
import argparse
import json
import os
import statistics
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def rollup(n, element):
    import ancf
    L, E, b, H = 1.0, 2.1e11, 0.1, 0.01
    mesh = ancf.rectangle(L, b, n, 1, thickness=H)
    model = ancf.Model(mesh, ancf.Material(E=E, nu=0.0), element=element)
    model.fix(mesh.edge("x0"), "all")
    model.add_end_moment(mesh.edge("x1"), M=np.pi * E * (b * H**3 / 12) / L, axis=(0, -1, 0))
    return model


def one_run(model, fuse):
    from ancf.solvers.newton import Newton
    Newton.fuse = fuse
    calls = [0, 0.0]
    internal = model.internal

    def timed(*args, **kwargs):
        t0 = time.perf_counter()
        out = internal(*args, **kwargs)
        calls[0] += 1
        calls[1] += time.perf_counter() - t0
        return out

    model.internal = timed
    try:
        t0 = time.perf_counter()
        result = model.solve_static(steps=4, newton="full", threads=1)
        seconds = time.perf_counter() - t0
    finally:
        model.internal = internal
        Newton.fuse = True
    return seconds, result.iterations, calls[0], calls[1], result.e


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json", default=os.path.join(HERE, "results", "newton.json"))
    args = ap.parse_args(argv)
    rounds = 2 if args.quick else 9
    cases = [(8, "P48ans-eas"), (8, "P48")] if args.quick else [(8, "P48ans-eas"), (8, "P48"), (32, "P48ans-eas")]
    rows = []
    for n, element in cases:
        model = rollup(n, element)
        one_run(model, True)  # compile and warm up
        runs = {True: [], False: []}
        for _ in range(rounds):
            for fuse in (False, True):  # interleaved
                runs[fuse].append(one_run(model, fuse))
        a, b, e0 = runs[True][0][4], runs[False][0][4], model.e0  # equal to rounding: forces alone sum
        assert np.abs(a - b).max() <= 1e-12 * np.abs(b - e0).max(), "fused and separate calls differ"  # in another order
        row = {"elements": n, "element": element}
        for fuse, key in ((False, "separate"), (True, "fused")):
            s = statistics.median(r[0] for r in runs[fuse])
            its = runs[fuse][0][1]
            row[key] = {"seconds": s, "iterations": its, "kernel_calls": runs[fuse][0][2],
                        "ms_per_iteration": 1e3 * s / its,
                        "kernel_share": statistics.median(r[3] / r[0] for r in runs[fuse])}
        row["ratio_fused_to_separate"] = row["fused"]["seconds"] / row["separate"]["seconds"]
        rows.append(row)
    print(f"{'model':>18} {'calls sep/fused':>16} {'ms/it separate':>15} {'ms/it fused':>12} {'kernel share':>13} {'ratio':>6}")
    for r in rows:
        print(f"{r['element'] + ' ' + str(r['elements']) + 'x1':>18} "
              f"{r['separate']['kernel_calls']:>7} / {r['fused']['kernel_calls']:<6} "
              f"{r['separate']['ms_per_iteration']:>15.2f} {r['fused']['ms_per_iteration']:>12.2f} "
              f"{r['fused']['kernel_share']:>13.2f} {r['ratio_fused_to_separate']:>6.2f}")
    if not args.quick:
        os.makedirs(os.path.dirname(args.json), exist_ok=True)
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump({"rounds": rounds, "threads": 1, "rows": rows}, fh, indent=2)
    return rows


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
