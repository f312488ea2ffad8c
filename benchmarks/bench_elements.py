"""Benchmark: cost of the elastic forces and of forces + tangent of the bound element set on an
n x n mesh (default 32 x 32 = 1024 elements), per variant and per material law.

Rows and the ratio each is compared with:
- every variant with one isotropic St. Venant-Kirchhoff law, against P48, on one thread and on
  two (numba's thread count set in the run); the targets of P48ans (1.5x forces + tangent, 2x
  forces alone) and P48ans-eas (2x, 3x) are printed beside them;
- the fused one-D P48 kernel the element set replaced (benchmarks/fused_reference.py), against
  the element set's P48 (the single-material path must cost the same);
- a [0/45/-45/90] laminate (one 6 x 6 per point, 2 Gauss points per ply: 128 points), against
  the single-material kernel with the same 4 x 4 x 8 rule (the cost per point) and with its
  default 4 x 4 x 2 rule;
- Neo-Hooke and Mooney-Rivlin (stress and tangent from C = 2E + I), against the same variant
  with St. Venant-Kirchhoff.
The rows after the variants run on one thread.
Writes JSON and prints a table; times are best of three calls (the variant rows: and of three
interleaved rounds), ratios from one run of the script.
"""
import argparse
import json
import os
import sys

import numba
import numpy as np
from timing import best_of


#: the bounds on the cost against P48 that the element kernels aim at (forces alone / forces + tangent)
TARGETS = {"P48ans": "2 / 1.5", "P48ans-eas": "3 / 2"}


def main(argv=None):
    import ancf
    from fused_reference import fused_response
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--n", type=int, default=32)
    ap.add_argument("--threads", default="1,2", help="thread counts of the variant rows (comma-separated)")
    ap.add_argument("--rounds", type=int, default=3, help="interleaved rounds of the variant rows")
    ap.add_argument("--json", default=os.path.join(os.path.dirname(__file__), "results", "elements.json"))
    args = ap.parse_args(argv)
    mesh = ancf.rectangle(1.0, 1.0, args.n, args.n, 0.01)
    steel = ancf.Material(2.1e11, 0.3)
    cfrp = ancf.Orthotropic((1.4e11, 1.0e10, 1.0e10), (0.3, 0.3, 0.45), (5e9, 5e9, 3.5e9))
    quasi = ancf.Laminate([ancf.Ply(cfrp, 0.0025, a) for a in (0, 45, -45, 90)])
    rubber = ancf.NeoHookean(2.1e11, 0.3)
    mr = ancf.MooneyRivlin(2e10, 2.04e10, 1.75e11)
    e = mesh.e0.reshape(-1) + 1e-3 * np.random.default_rng(0).standard_normal(mesh.n_dof)
    rows = []

    def row(label, model, against=None, fn=None, threads=1):
        s = model.element_set
        e_el = model.dofmap.gather(e)
        fn = fn or (lambda tan: s.response(e_el, tan))
        numba.set_num_threads(threads)
        fn(True)  # warm-up (compilation)
        fn(False)
        tf = best_of(lambda: fn(False))
        tk = best_of(lambda: fn(True))
        numba.set_num_threads(1)
        r = {"case": label, "variant": model.element.name, "threads": threads, "points": int(s.tables.dV.shape[1]),
             "point_laws": int(len(s.laws.code)), "kernel": s.kernel, "force_s": tf, "force_tangent_s": tk,
             "against": against}
        rows.append(r)
        return r

    threads = [min(int(t), numba.config.NUMBA_NUM_THREADS) for t in args.threads.split(",")]
    models = {name: ancf.Model(mesh, steel, element=name) for name in ancf.element_names()}
    for rnd in range(args.rounds):  # interleaved rounds, the shortest per row: the first rows of a
        kept = len(rows)            # process run slower (measured: P48 1.7x in its first round)
        for t in dict.fromkeys([1] + threads):  # the one-thread rows are the other rows' references
            for name, model in models.items():
                label = f"{name}, SVK, {t} thread{'s' if t > 1 else ''}"
                r = row(label, model, f"P48, SVK, {t} thread{'s' if t > 1 else ''}", threads=t)
                if rnd:
                    first = next(x for x in rows[:kept] if x["case"] == label)
                    first["force_s"] = min(first["force_s"], r["force_s"])
                    first["force_tangent_s"] = min(first["force_tangent_s"], r["force_tangent_s"])
                    rows.pop()
    row("P48, SVK", ancf.Model(mesh, steel), "P48, SVK")
    m = ancf.Model(mesh, steel)
    row("P48, SVK, fused reference kernel", m, "P48, SVK",
        fn=lambda tan: fused_response(m.tables, m.dofmap.gather(e), m.D, tan))
    row("P48, SVK, 4x4x8 rule", ancf.Model(mesh, steel, order=(4, 4, 8)), "P48, SVK")
    row("P48, laminate [0/45/-45/90]", ancf.Model(mesh, quasi), "P48, SVK, 4x4x8 rule")
    for name in ("P48", "P48ans-eas"):
        row(f"{name}, Neo-Hooke", ancf.Model(mesh, rubber, element=name), f"{name}, SVK, 1 thread")
        row(f"{name}, Mooney-Rivlin", ancf.Model(mesh, mr, element=name), f"{name}, SVK, 1 thread")
    index = {r["case"]: r for r in rows}
    for r in rows:
        ref = index[r["against"]]
        r["force_ratio"] = r["force_s"] / ref["force_s"]
        r["force_tangent_ratio"] = r["force_tangent_s"] / ref["force_tangent_s"]
        r["target"] = TARGETS.get(r["variant"], "") if r["case"].startswith(r["variant"] + ", SVK,") else ""
    os.makedirs(os.path.dirname(os.path.abspath(args.json)), exist_ok=True)
    with open(args.json, "w") as fh:
        json.dump({"elements": mesh.n_elements, "rows": rows}, fh, indent=2)
    print(f"{mesh.n_elements} elements; per element [us]; target: the issue's bound on the ratio (F_e / F_e + K_t)")
    print("| case | points | point laws | kernel | F_e | F_e + K_t | against | x (F_e) | x (F_e + K_t) | target |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    ne = mesh.n_elements
    for r in rows:
        target = r["target"]
        print(f"| {r['case']} | {r['points']} | {r['point_laws']} | {r['kernel']} | {1e6 * r['force_s'] / ne:.1f} | "
              f"{1e6 * r['force_tangent_s'] / ne:.1f} | {r['against']} | {r['force_ratio']:.2f} | "
              f"{r['force_tangent_ratio']:.2f} | {target} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
