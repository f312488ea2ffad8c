"""Benchmark runner: the machine's floating-point peak (a large matrix product), element-kernel
throughput (elements/s and estimated GFLOP/s beside the peak), assembly and solve per back
end, the paper's Table 1 end to end, modes of the free 64x64 plate, pendulum steps/s, and a
scaling plot (static solve time vs. DOF, log-log). Writes benchmarks/results/all.json and
all_scaling.png and prints a table. Ratios are only meaningful within one run."""
import json
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from timing import best_of  # noqa: E402


def timed(fn, *a, **k):
    t0 = time.perf_counter()
    out = fn(*a, **k)
    return out, time.perf_counter() - t0


def peak_gflops(n=3000):
    A = np.random.default_rng(0).random((n, n))
    A @ A
    return 2 * n**3 / best_of(lambda: A @ A) / 1e9


def kernel_flops(n_el, nq=32):
    """Floating-point operations (multiplies and adds) of one Green-strain F_e + K_t evaluation
    by the fused kernel, counted term by term from its loops; the extra entries below the
    diagonal that the four-row blocks compute and finish_tangent overwrites are not counted."""
    per_qp = {
        "H = du/dX": 3 * 3 * 16 * 2,
        "F = R0 + H": 9,
        "E (Voigt)": 6 * 3 * 6 + 6,
        "dE": 3 * 48 + 3 * 48 * 3,
        "S = D E, energy, S w": 36 * 2 + 12 + 3 + 6,
        "F_e += dE^T S w": 48 * 6 * 2,
        "CA = w D dE": 6 * 48 * 6 * 2 + 6 * 48,
        "material: upper triangle incl. diagonal, 6 products + 1 add": 48 * 49 // 2 * 13,
        "dS/dX S": 16 * 3 * 3 * 2,
        "geometric: upper triangle, 3 products + 1 add": 16 * 17 // 2 * 7,
    }
    per_element = 16 * 17 // 2 * 3  # K += Kg (x) I_3
    return n_el * (nq * sum(per_qp.values()) + per_element)


def main():
    import ancf
    from ancf.constraints import Reduction
    from ancf.solvers.linear import available_backends, factorize
    from ancf.studies import examples, table1
    out = {"peak_gflops": peak_gflops()}
    mesh = ancf.rectangle(1, 1, 128, 128, 0.01)
    model = ancf.Model(mesh, ancf.Material(2.1e11, 0.3, 7850.0))
    e = model.e0 + 1e-4 * np.random.default_rng(1).standard_normal(model.n_dof)
    e_el = model.dofmap.gather(e)
    s = model.element_set
    s.response(e_el, True)
    t_fk = best_of(lambda: s.response(e_el, True), repeat=5)
    t_f = best_of(lambda: s.response(e_el, False), repeat=5)
    out["kernel"] = {"elements": mesh.n_elements, "force_tangent_s": t_fk, "force_s": t_f,
                     "elements_per_s": mesh.n_elements / t_fk, "gflops": kernel_flops(mesh.n_elements) / t_fk / 1e9}
    out["kernel"]["fraction_of_peak"] = out["kernel"]["gflops"] / out["peak_gflops"]
    # naive baselines in the same run: the NumPy reference kernel and COO -> CSR assembly
    _, t_np = timed(s._response_numpy, e_el, True)
    out["kernel"]["numpy_force_tangent_s"] = t_np
    _, K_el, _ = s.response(e_el, True)
    import scipy.sparse as sp
    dofs = model.dofmap.dofs
    rows = np.repeat(dofs, 48, axis=1).ravel()
    cols = np.tile(dofs, (1, 48)).ravel()
    t_coo = best_of(lambda: sp.coo_matrix((K_el.ravel(), (rows, cols)), shape=(model.n_dof,) * 2).tocsr())
    t_csr = best_of(lambda: model.dofmap.scatter_matrix(K_el))
    out["assembly_128x128"] = {"coo_to_csr_s": t_coo, "fixed_pattern_s": t_csr}
    del K_el, rows, cols
    _, t_tab = timed(table1.run, 128, table1.COLUMNS)
    out["table1_seconds"] = t_tab
    scaling = []
    for n in (8, 16, 32, 64, 128):
        m = table1.build_model("P48", 0.3, n)
        (F, K, _), t_asm = timed(m.internal, None, True)
        ip, ind, _ = m.dofmap.pattern
        Kf = Reduction(ip, ind, m.free_dofs, m.n_dof).matrix(K)
        b = m.external_forces()[m.free_dofs]
        row = {"mesh": n, "dofs": int(m.n_dof), "assembly_s": t_asm}
        for be in available_backends():
            lu, t1 = timed(factorize, Kf, be, True)
            _, t2 = timed(lu.solve, b)
            row[f"solve_{be}_s"] = t1 + t2
        if n <= 64:  # scipy's default spsolve (COLAMD, unsymmetric): the naive baseline
            import scipy.sparse.linalg as spla
            _, row["solve_scipy_default_s"] = timed(spla.spsolve, Kf.tocsc(), b)
        if n == 128:
            t0 = time.perf_counter()
            m.solve_static(linear=True)
            row["table1_row_end_to_end_s"] = time.perf_counter() - t0  # model built already
        scaling.append(row)
    out["scaling"] = scaling
    free64 = ancf.Model(ancf.rectangle(1, 1, 64, 64, 0.01), ancf.Material(2.1e11, 0.3, 7850.0))
    _, t_modes = timed(free64.solve_modes, 20)
    out["modes_free_64x64_20_s"] = t_modes
    _, out["modes_free_64x64_20_arpack_s"] = timed(free64.solve_modes, 20, method="arpack")
    pend, _ = examples.pendulum_model(mesh=4)
    pend.integrate(2e-3, 1e-3)
    _, t_p = timed(pend.integrate, 0.05, 1e-3, output_every=10**9)
    out["pendulum_8x4_implicit_steps_per_s"] = 50 / t_p
    os.makedirs(os.path.join(HERE, "results"), exist_ok=True)
    with open(os.path.join(HERE, "results", "all.json"), "w") as fh:
        json.dump(out, fh, indent=2)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4.2))
    dofs = [r["dofs"] for r in scaling]
    ax.loglog(dofs, [r["assembly_s"] for r in scaling], "o-", label="assembly F_e + K_t")
    for be in available_backends():
        ax.loglog(dofs, [r[f"solve_{be}_s"] for r in scaling], "s-", label=f"factor + solve ({be})")
    ax.set_xlabel("coordinates (quarter model of Table 1)")
    ax.set_ylabel("time [s]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, "results", "all_scaling.png"), dpi=110)
    k = out["kernel"]
    print(f"peak (dgemm 3000^2): {out['peak_gflops']:.1f} GFLOP/s")
    print(f"kernel F_e + K_t, {k['elements']} elements: {k['force_tangent_s']:.3f} s, {k['elements_per_s']:.0f} el/s, "
          f"~{k['gflops']:.1f} GFLOP/s = {100 * k['fraction_of_peak']:.0f} % of peak; F_e only {k['force_s']:.3f} s")
    print(f"  naive: NumPy kernel F_e + K_t {k['numpy_force_tangent_s']:.2f} s (x{k['numpy_force_tangent_s'] / k['force_tangent_s']:.0f})")
    a = out["assembly_128x128"]
    print(f"assembly 128x128 into CSR: fixed pattern {a['fixed_pattern_s']:.3f} s, COO -> CSR {a['coo_to_csr_s']:.3f} s")
    print(f"Table 1 (paper's columns, 2..128): {t_tab:.2f} s")
    print("| mesh | DOF | assembly s | " + " | ".join(f"{be} s" for be in available_backends()) + " |")
    for r in scaling:
        print(f"| {r['mesh']} | {r['dofs']} | {r['assembly_s']:.3f} | "
              + " | ".join(f"{r[f'solve_{be}_s']:.3f}" for be in available_backends()) + " |")
    for r in scaling:
        if "solve_scipy_default_s" in r:
            print(f"  naive scipy spsolve (default) at mesh {r['mesh']}: {r['solve_scipy_default_s']:.2f} s")
        if "table1_row_end_to_end_s" in r:
            print(f"Table 1 row {r['mesh']} (quarter model): assemble + factor + solve {r['table1_row_end_to_end_s']:.2f} s")
    print(f"20 modes of the free 64x64 plate: {t_modes:.1f} s (block Lanczos), "
          f"{out['modes_free_64x64_20_arpack_s']:.1f} s (ARPACK)")
    print(f"pendulum 8x4 implicit: {out['pendulum_8x4_implicit_steps_per_s']:.0f} steps/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
