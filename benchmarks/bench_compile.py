"""Benchmark: the time numba takes to compile every element kernel a user can reach, from an empty
cache, as a fresh clone pays it once: each variant's forces + tangent, forces alone (the stresses
kernel, also the stress output) and the discrete-gradient forces, on two threads (the parallel
kernels) and then on one (their serial twins). P48ps, the laminates and the hyperelastic laws run
the same compiled kernels (the law is a code read at run time), so they add nothing.

Each source tree (this one, and any given with --src, e.g. a checkout of an earlier revision)
runs in a fresh process with its own empty NUMBA_CACHE_DIR, one after the other. Writes JSON and
prints a table beside the target (all kernels within 60 s).

    python benchmarks/bench_compile.py [--src OTHER/src ...] [--json PATH]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
TARGET_S = 60.0
VARIANTS = ("P48", "P48ans", "P48ans-eas")

_CHILD = r"""
import json, sys, time
import numba
import ancf
from ancf.elements.bound import ElementSet
rows = []
for v in sys.argv[1].split(","):
    mesh = ancf.rectangle(1.0, 1.0, 2, 2, thickness=0.01)
    es = ElementSet(v, mesh, ancf.Material(E=1e9, nu=0.3))
    e_el = es.tables.e0_el + 1e-3
    for threads in (2, 1):
        numba.set_num_threads(threads)
        calls = [("forces + tangent", lambda: es.response(e_el, True)), ("forces", lambda: es.response(e_el, False)),
                 ("discrete gradient", lambda: es.algorithmic_forces(e_el, e_el + 1e-4))]
        for what, call in calls:
            if what == "forces + tangent" and threads == 1 and es.n_enhanced == 0:
                continue  # one parallel kernel without enhanced modes, on any thread count
            t = time.perf_counter()
            call()
            rows.append({"variant": v, "kernel": what, "threads": threads, "seconds": time.perf_counter() - t})
print(json.dumps(rows))
"""


def measure(src):
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, ANCF_COMPILE_NOTICE="0", PYTHONPATH=src,
                   NUMBA_NUM_THREADS="2")
        out = subprocess.run([sys.executable, "-c", _CHILD, ",".join(VARIANTS)], env=env, check=True,
                             capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--src", action="append", default=[], help="another source tree to time the same way")
    ap.add_argument("--json", default=os.path.join(HERE, "results", "compile.json"))
    args = ap.parse_args(argv)
    trees = [os.path.join(ROOT, "src")] + [os.path.abspath(s) for s in args.src]
    results = {}
    for src in trees:
        print(f"compiling every kernel from an empty cache: {src} ...", flush=True)
        results[src] = measure(src)
    keys = [(r["variant"], r["kernel"], r["threads"]) for r in results[trees[0]]]
    print()
    print("| variant | kernel | threads | " + " | ".join(f"s ({i})" for i in range(len(trees))) + " |")
    print("|---|---|---|" + "---|" * len(trees))
    for key in keys:
        cells = []
        for src in trees:
            row = next((r for r in results[src] if (r["variant"], r["kernel"], r["threads"]) == key), None)
            cells.append(f"{row['seconds']:.1f}" if row else "-")
        print(f"| {key[0]} | {key[1]} | {key[2]} | " + " | ".join(cells) + " |")
    totals = [sum(r["seconds"] for r in results[src]) for src in trees]
    print("| all | | | " + " | ".join(f"**{t:.0f}**" for t in totals) + " |")
    for i, src in enumerate(trees):
        ratio = f", {totals[i] / totals[0]:.2f}x tree (0)" if i else ""
        print(f"({i}) {src}: {totals[i]:.0f} s in all, target {TARGET_S:.0f} s{ratio}")
    with open(args.json, "w") as fh:
        json.dump({"target_s": TARGET_S, "load_average": os.getloadavg()[0],
                   "trees": {src: {"rows": results[src], "total_s": t} for src, t in zip(trees, totals)}}, fh,
                  indent=1)


if __name__ == "__main__":
    main()
