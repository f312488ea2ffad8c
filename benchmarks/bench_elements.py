"""Benchmark: cost of the elastic forces and of forces + tangent per element variant on a
32 x 32 mesh (1024 elements), relative to P48. Writes JSON and prints a table."""
import argparse
import json
import os
import sys

import numpy as np
from timing import best_of



def main(argv=None):
    import ancf
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--n", type=int, default=32)
    ap.add_argument("--json", default=os.path.join(os.path.dirname(__file__), "results", "elements.json"))
    args = ap.parse_args(argv)
    mesh = ancf.rectangle(1.0, 1.0, args.n, args.n, 0.01)
    rows = []
    for name in ancf.element_names():
        model = ancf.Model(mesh, ancf.Material(2.1e11, 0.3), element=name)
        e = model.e0 + 1e-3 * np.random.default_rng(0).standard_normal(model.n_dof)
        model.internal(e)  # warm-up (compilation)
        tf = best_of(lambda: model.internal(e, tangent=False))
        tk = best_of(lambda: model.internal(e, tangent=True))
        rows.append({"element": name, "elements": mesh.n_elements, "force_s": tf, "force_tangent_s": tk,
                     "kernel": model.element_set.kernel})
    base = next(r for r in rows if r["element"] == "P48")
    for r in rows:
        r["force_ratio_to_P48"] = r["force_s"] / base["force_s"]
        r["tangent_ratio_to_P48"] = r["force_tangent_s"] / base["force_tangent_s"]
    os.makedirs(os.path.dirname(os.path.abspath(args.json)), exist_ok=True)
    with open(args.json, "w") as fh:
        json.dump({"rows": rows}, fh, indent=2)
    print(f"| variant | kernel | F_e [s] | F_e + K_t [s] | x P48 (F_e) | x P48 (F_e + K_t) |  ({mesh.n_elements} elements)")
    for r in rows:
        print(f"| {r['element']} | {r['kernel']} | {r['force_s']:.4f} | {r['force_tangent_s']:.4f} | "
              f"{r['force_ratio_to_P48']:.1f} | {r['tangent_ratio_to_P48']:.1f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
