"""Benchmark: pre-integrated St. Venant-Kirchhoff forces (constant tensors, one dgemm for all
elements) against the compiled Gauss-point kernel and the plain NumPy kernel, for P48 on a
uniform n x n mesh (identical elements, the pre-integrated form's best case). Forces only
(explicit dynamics) and forces + tangent (Newton). Writes JSON and prints a table; ratios
come from one run (best of three)."""
import argparse
import json
import os
import sys
import time

import numpy as np
from timing import best_of



def main(argv=None):
    import ancf
    from ancf.kernels.preintegrated import PreIntegratedSVK
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--n", type=int, default=128)
    ap.add_argument("--json", default=os.path.join(os.path.dirname(__file__), "results", "preintegrated.json"))
    args = ap.parse_args(argv)
    model = ancf.Model(ancf.rectangle(1.0, 1.0, args.n, args.n, 0.01), ancf.Material(2.1e11, 0.3))
    e_el = model.dofmap.gather(model.e0 + 1e-4 * np.random.default_rng(0).standard_normal(model.n_dof))
    s = model.element_set
    t0 = time.perf_counter()
    pre = PreIntegratedSVK(model.tables, model.D)
    t_build = time.perf_counter() - t0
    numpy_kernel = lambda tan: s._response_numpy(e_el, tan)  # noqa: E731
    kernels = {"gauss_compiled": lambda tan: s.response(e_el, tan),
               "gauss_numpy": numpy_kernel,
               "preintegrated": lambda tan: pre.response(e_el, tan)}
    out = {"elements": model.mesh.n_elements, "kernel_of_gauss_compiled": s.kernel,
           "preintegrated_build_s": t_build, "rows": []}
    for name, fn in kernels.items():
        fn(True)  # warm-up
        out["rows"].append({"kernel": name, "force_s": best_of(lambda: fn(False)),
                            "force_tangent_s": best_of(lambda: fn(True))})
    ref = out["rows"][0]
    for r in out["rows"]:
        r["force_ratio"] = r["force_s"] / ref["force_s"]
        r["force_tangent_ratio"] = r["force_tangent_s"] / ref["force_tangent_s"]
    os.makedirs(os.path.dirname(args.json), exist_ok=True)
    with open(args.json, "w") as fh:
        json.dump(out, fh, indent=2)
    print(f"P48, {out['elements']} identical elements; pre-integrated tensor built in {t_build:.2f} s")
    print("| kernel | forces s | x compiled | forces + tangent s | x compiled |")
    print("|---|---|---|---|---|")
    for r in out["rows"]:
        print(f"| {r['kernel']} | {r['force_s']:.3f} | {r['force_ratio']:.2f} | {r['force_tangent_s']:.3f} | "
              f"{r['force_tangent_ratio']:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
