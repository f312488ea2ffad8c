"""Benchmark: the whole Table 1 (2x2 .. 128x128) and one F_e + K_t assembly of the 128x128
quarter model; the 128x128 solve with each linear back end beside SciPy's default spsolve.

Writes JSON (``--json``, default benchmarks/results/table1.json) and prints a table.
Times are wall-clock seconds on this machine; compare ratios from one run only.
"""
import argparse
import json
import os
import sys
import time

import numpy as np
import scipy.sparse.linalg as spla


def timed(fn, *args, **kw):
    t0 = time.perf_counter()
    out = fn(*args, **kw)
    return out, time.perf_counter() - t0


def main(argv=None):
    from ancf.constraints import Reduction
    from ancf.solvers.linear import available_backends, factorize
    from ancf.studies import table1

    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--max-mesh", type=int, default=128)
    ap.add_argument("--baseline", action="store_true",
                    help="also time scipy's spsolve with its default COLAMD ordering (minutes, GBs)")

    ap.add_argument("--json", default=os.path.join(os.path.dirname(__file__), "results", "table1.json"))
    args = ap.parse_args(argv)

    out = {"max_mesh": args.max_mesh, "backends": available_backends()}
    rows, t_table = timed(table1.run, max_mesh=args.max_mesh, columns=table1.COLUMNS)
    out["table1_seconds"] = t_table  # the paper's five columns (P48lsa listed, not computed)
    _, t_beyond = timed(table1.run, max_mesh=args.max_mesh, columns=table1.COLUMNS_BEYOND)
    out["table1_beyond_seconds"] = t_beyond
    out["table1_rows"] = [{k: r[k] for k in ("element", "nu", "mesh", "seconds")} for r in rows if r["seconds"]]

    n = args.max_mesh
    model, t_build = timed(table1.build_model, "P48", 0.3, n)
    _, t_first = timed(model.internal, None, True)  # includes the one-off CSR pattern
    (F, K, _), t_asm = timed(model.internal, None, True)
    (f_only), t_force = timed(model.elastic_forces, None)
    free = model.free_dofs
    indptr, indices, _ = model.dofmap.pattern
    red, t_red = timed(Reduction, indptr, indices, free, model.n_dof)
    Kf = red.matrix(K)
    b = model.external_forces()[free]
    out.update({"mesh": n, "dofs": int(model.n_dof), "free_dofs": int(len(free)), "nnz": int(Kf.nnz),
                "model_build_seconds": t_build, "first_assembly_seconds": t_first,
                "assembly_force_tangent_seconds": t_asm, "assembly_force_seconds": t_force,
                "solve_seconds": {}})
    for be in available_backends():
        (lu), t_fact = timed(factorize, Kf, be, True)
        _, t_solve = timed(lu.solve, b)
        out["solve_seconds"][be] = t_fact + t_solve
    if args.baseline:
        _, t_base = timed(spla.spsolve, Kf.tocsc(), b)
        out["solve_seconds"]["scipy_spsolve_default"] = t_base
    _, t_row = timed(table1.run_row, "P48", 0.3, n)
    out["row_seconds_end_to_end"] = t_row

    os.makedirs(os.path.dirname(os.path.abspath(args.json)), exist_ok=True)
    with open(args.json, "w") as fh:
        json.dump(out, fh, indent=2)
    print(f"Table 1 to {n}x{n}: {t_table:.2f} s ({len(out['table1_rows'])} rows computed); "
          f"our extra columns (P48ans, P48ans-eas): {t_beyond:.2f} s")
    print(f"{n}x{n} quarter model: {model.n_dof} DOF, {len(free)} free, nnz(K_ff) = {Kf.nnz}")
    print(f"  one F_e + K_t assembly  {t_asm:8.3f} s   (first, with pattern: {t_first:.3f} s)")
    print(f"  F_e only                {t_force:8.3f} s")
    for be, t in out["solve_seconds"].items():
        print(f"  solve [{be:>22}] {t:8.3f} s")
    print(f"  row end to end (build + assemble + solve) {t_row:.3f} s")
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
