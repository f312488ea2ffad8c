"""Benchmark of nonlinear solution control. Writes JSON and prints tables.

1. ``annulus``: the slit annular plate (Sze, Liu & Lo 2004; 6 x 30 P48ans) with the static
   solver's defaults, before (the revision ``--before``, default the commit this work started
   from, run from a copy of its ``src`` extracted by git into a temporary folder) and after
   (this tree): Newton corrections, factorisations, load steps, cut-backs, seconds; and the
   lifts W_A, W_B beside Table 4a.
2. ``roof``: the hinged cylindrical roof, h = 12.7 and 6.35 mm, a quarter in n x n P48ans-eas
   elements, traced by arc-length to P_max: limit loads and turning deflections beside Sze's
   Tables 9a and 9d, with the solver's counters and seconds.
3. ``elastica``: the clamped-free strip with a lateral imperfection of 1e-4 P_cr, arc-length
   to 2.5 P_cr: the largest deviation of P / P_cr from the elastica (tip rotation >= 10 deg).
4. ``buckling``: Euler's strip and the simply supported square plate (k = 4), meshes and
   seconds.

Indicative only on a shared machine (the counters do not depend on it). The released strip's
Newton strategies and the thread sweep on three model sizes are in bench_solvers.py.

    PYTHONPATH=src python benchmarks/bench_path.py [--quick] [--parts annulus,roof,elastica,buckling]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

_ANNULUS_RUN = r"""
import json, sys, time
import numpy as np
import ancf
from ancf.mesh import Mesh
d = np.load(sys.argv[1])
mesh = Mesh(d["nodes"], d["elements"], float(d["thickness"]), d["e0"], d["J"])
model = ancf.Model(mesh, ancf.Material(21e6, 0.0), element="P48ans")
model.fix(d["clamped"], "all")
model.add_edge_load(d["loaded"], (0.0, 0.0, 0.8))
model.solve_static(linear=True)  # compilation and patterns outside the timing
t0 = time.perf_counter()
r = model.solve_static(max_cuts=20)
sec = time.perf_counter() - t0
A, B = int(d["loaded"][0]), int(d["loaded"][-1])
print(json.dumps({"seconds": sec, "counters": r.counters.as_dict(), "steps": len(r.load_factors),
                  "first_step": r.load_factors[0], "W_A": float(r.displacement(A)[2]),
                  "W_B": float(r.displacement(B)[2])}))
"""


def annulus(before, quick):
    from ancf.studies import path_benchmarks as pb
    nr, nt = (3, 15) if quick else (6, 30)
    model, A, B = pb.slit_annulus(nr, nt)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        data = os.path.join(tmp, "annulus.npz")
        mesh = model.mesh
        loaded = nt * (nr + 1) + np.arange(nr + 1)
        np.savez(data, nodes=mesh.nodes, elements=mesh.elements, thickness=mesh.thickness, e0=mesh.e0, J=mesh.J,
                 clamped=np.arange(nr + 1), loaded=loaded)
        script = os.path.join(tmp, "run.py")
        with open(script, "w") as fh:
            fh.write(_ANNULUS_RUN)
        trees = [("after (this tree)", os.path.join(ROOT, "src"))]
        if before:
            old = os.path.join(tmp, "before")
            os.makedirs(old)
            archive = subprocess.run(["git", "-C", ROOT, "archive", before, "src"], check=True, capture_output=True).stdout
            subprocess.run(["tar", "-x", "-C", old], input=archive, check=True)
            trees.insert(0, (f"before ({before})", os.path.join(old, "src")))
        for label, src in trees:
            env = dict(os.environ, PYTHONPATH=src)
            out = subprocess.run([sys.executable, script, data], env=env, capture_output=True, text=True)
            if out.returncode:
                raise RuntimeError(out.stderr)
            row = json.loads(out.stdout.strip().splitlines()[-1])
            row["label"], row["mesh"] = label, f"{nr} x {nt}"
            rows.append(row)
            print(f"  annulus {label}: {row['counters']['iterations']} iterations, {row['seconds']:.1f} s",
                  file=sys.stderr, flush=True)
    return rows


def roof(quick):
    from ancf.studies import path_benchmarks as pb
    rows = []
    for h, ref in ((12.7, pb.SZE_ROOF_127), (6.35, pb.SZE_ROOF_635)):
        for n in ((4,) if quick else (4, 8, 16)):
            model, C = pb.roof(h, n)
            t0 = time.perf_counter()
            r = model.solve_path(node=C, coordinate="r3", load_factor=1.0, steps=20)
            sec = time.perf_counter() - t0
            w = -r.values()
            end = np.interp(1.0, ref[-3:, 0], ref[-3:, 1])
            rows.append({"h": h, "mesh": f"{n} x {n}", "seconds": sec, "counters": r.counters.as_dict(),
                         "states": len(r), "load_extrema": pb.extrema(r.load_factors, w),
                         "turning_points": pb.extrema(w, r.load_factors), "W_end": float(w[-1]),
                         "ref_load_extrema": pb.extrema(ref[:, 0], ref[:, 1], refine=False),
                         "ref_turning_points": pb.extrema(ref[:, 1], ref[:, 0], refine=False), "ref_W_end": float(end),
                         "path": [r.load_factors.tolist(), w.tolist()],
                         "negative_pivots": r.negative_pivots.tolist()})
            print(f"  roof h = {h} {n}x{n}: {sec:.1f} s", file=sys.stderr, flush=True)
    return rows


def elastica(quick):
    from ancf.studies import path_benchmarks as pb
    rows = []
    for n in ((8,) if quick else (16, 32)):
        model, tip, P = pb.strip(n=n, element="P48ans", imperfection=1e-4)
        t0 = time.perf_counter()
        r = model.solve_path(load_factor=2.5 if not quick else 1.1, node=tip[0], coordinate="r3")
        sec = time.perf_counter() - t0
        alpha = pb.tip_rotation(r.states, tip[0])
        sel = alpha >= np.radians(10)
        err = r.load_factors[sel] / pb.elastica_load(alpha[sel]) - 1
        rows.append({"mesh": f"{n} x 1", "seconds": sec, "counters": r.counters.as_dict(),
                     "max_rotation_deg": float(np.degrees(alpha.max())), "max_error": float(np.abs(err).max()),
                     "path": [np.degrees(alpha).tolist(), r.load_factors.tolist()]})
        print(f"  elastica {n}x1: {sec:.1f} s", file=sys.stderr, flush=True)
    return rows


def buckling(quick):
    from ancf.studies import path_benchmarks as pb
    rows = []
    for n in ((4, 8) if quick else (4, 8, 16)):
        model, tip, P = pb.strip(n=n, element="P48")
        t0 = time.perf_counter()
        lam = model.solve_buckling(k=2).load_factors
        rows.append({"case": "clamped-free strip, P48", "mesh": f"{n} x 1", "ratio": lam.tolist(),
                     "exact": [1.0, 9.0], "seconds": time.perf_counter() - t0})
    for n in ((4, 8) if quick else (4, 8, 16, 24)):
        model, Ncr = pb.ss_plate(n)
        t0 = time.perf_counter()
        lam = model.solve_buckling(k=3).load_factors / Ncr
        rows.append({"case": "SS square plate, P48ans-eas", "mesh": f"{n} x {n}", "ratio": lam.tolist(),
                     "exact": [1.0, pb.plate_buckling_k(2) / 4, pb.plate_buckling_k(3) / 4],
                     "seconds": time.perf_counter() - t0})
        print(f"  buckling plate {n}x{n}: {rows[-1]['seconds']:.1f} s", file=sys.stderr, flush=True)
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="small meshes (checks that it runs)")
    ap.add_argument("--parts", default="annulus,roof,elastica,buckling")
    ap.add_argument("--before", default="dba8c00", help="git revision of the 'before' annulus run ('' to skip)")
    ap.add_argument("--json", default=os.path.join(HERE, "results", "path.json"))
    args = ap.parse_args(argv)
    parts = args.parts.split(",")
    out = {"machine": {"cpus": os.cpu_count(), "load_average": os.getloadavg()}}
    for name, fn in (("annulus", lambda: annulus(args.before, args.quick)), ("roof", lambda: roof(args.quick)),
                     ("elastica", lambda: elastica(args.quick)), ("buckling", lambda: buckling(args.quick))):
        if name in parts:
            out[name] = fn()
    out["machine"]["load_average_after"] = os.getloadavg()
    os.makedirs(os.path.dirname(os.path.abspath(args.json)), exist_ok=True)
    with open(args.json, "w") as fh:
        json.dump(out, fh, indent=1)
    if "annulus" in out:
        print("| slit annular plate | mesh | Newton corrections | factorisations | load steps | cut-backs | s | W_A (Sze 13.891) | W_B (Sze 17.528) |")
        print("|---|---|---|---|---|---|---|---|---|")
        for r in out["annulus"]:
            c = r["counters"]
            print(f"| {r['label']} | {r['mesh']} | {c['iterations']} | {c['factorizations']} | {r['steps']} | "
                  f"{c['cutbacks']} | {r['seconds']:.1f} | {r['W_A']:.3f} | {r['W_B']:.3f} |")
    if "roof" in out:
        print()
        print("| roof h | mesh | upper limit P/P_max (Sze) | lower limit (Sze) | turning -W_C (Sze) | -W_C at P_max (Sze) | states | corrections | s |")
        print("|---|---|---|---|---|---|---|---|---|")
        for r in out["roof"]:
            le, rle = r["load_extrema"], r["ref_load_extrema"]
            tp, rtp = r["turning_points"], r["ref_turning_points"]
            turn = ", ".join(f"{a:.3f}" for a, _ in tp) or "-"
            rturn = ", ".join(f"{a:.3f}" for a, _ in rtp) or "-"
            lims = [f"{a[0]:.4f} ({b[0]:.4f})" for a, b in zip(le, rle)] + ["-"] * (2 - min(len(le), len(rle)))
            print(f"| {r['h']} | {r['mesh']} | {lims[0]} | {lims[1]} | {turn} ({rturn}) | {r['W_end']:.2f} "
                  f"({r['ref_W_end']:.2f}) | {r['states']} | {r['counters']['iterations']} | {r['seconds']:.1f} |")
    if "elastica" in out:
        print()
        print("| elastica | mesh | largest tip rotation [deg] | largest error of P/P_cr (rotation >= 10 deg) | corrections | s |")
        print("|---|---|---|---|---|---|")
        for r in out["elastica"]:
            print(f"| strip | {r['mesh']} | {r['max_rotation_deg']:.1f} | {100 * r['max_error']:.2f} % | "
                  f"{r['counters']['iterations']} | {r['seconds']:.1f} |")
    if "buckling" in out:
        print()
        print("| buckling | mesh | load factors / exact | s |")
        print("|---|---|---|---|")
        for r in out["buckling"]:
            ratios = ", ".join(f"{a / b:.4f}" for a, b in zip(r["ratio"], r["exact"]))
            print(f"| {r['case']} | {r['mesh']} | {ratios} | {r['seconds']:.2f} |")
    print(f"wrote {args.json}; load average {out['machine']['load_average']} -> {out['machine']['load_average_after']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
