"""Benchmark: elements needed for 1 % accuracy under large rotation, per variant.

The cases of :mod:`ancf.studies.large_rotation` (roll-up to a full circle, end-force elastica,
quarter ring straightened, a wide plate bent by its weight), each on n x 1 elements with n
doubled from 4 until the error against the exact answer is below the tolerance (or n = 128). For
each case and variant: the coarsest n that reaches it, its error and solve time, and the time of
the solve at that n against P48ans-eas's at its own n (ratios from one run of the script; the
machine is shared). Writes JSON and prints a table.
"""
import argparse
import json
import os
import sys

VARIANTS = ("P48", "P48ans", "P48ans-eas")


def main(argv=None):
    from ancf.studies import large_rotation as lr
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--tol", type=float, default=0.01)
    ap.add_argument("--max-n", type=int, default=128)
    ap.add_argument("--json", default=os.path.join(os.path.dirname(__file__), "results", "large_rotation.json"))
    args = ap.parse_args(argv)
    meshes = [n for n in (4, 8, 16, 32, 64, 128, 256) if n <= args.max_n]
    rows = []
    for case, (_, measure) in lr.CASES.items():
        for element in VARIANTS:
            tried = lr.elements_for(case, element, tol=args.tol, meshes=meshes)
            n, err, sec = tried[-1]
            rows.append({"case": case, "measure": measure, "element": element,
                         "n": n if err < args.tol else None, "error": err, "seconds": sec,
                         "tried": [{"n": a, "error": b, "seconds": c} for a, b, c in tried]})
            print(f"  {case}, {element}: " + ", ".join(f"{a} x 1 {100 * b:.3g} %" for a, b, _ in tried),
                  flush=True)
    ref = {r["case"]: r["seconds"] for r in rows if r["element"] == "P48ans-eas"}
    for r in rows:
        r["time_ratio"] = r["seconds"] / ref[r["case"]] if r["n"] else None
    lines = [f"elements for {100 * args.tol:g} % (n x 1), their error and solve time; time / P48ans-eas's",
             f"{'case':30s} {'element':11s} {'n':>5s} {'error':>9s} {'time [s]':>9s} {'ratio':>6s}"]
    for r in rows:
        n = f"{r['n']}" if r["n"] else f">{r['tried'][-1]['n']}"
        ratio = f"{r['time_ratio']:.2f}" if r["time_ratio"] else "-"
        lines.append(f"{r['case']:30s} {r['element']:11s} {n:>5s} {100 * r['error']:8.3g}% {r['seconds']:9.2f} {ratio:>6s}")
    print("\n".join(lines))
    os.makedirs(os.path.dirname(args.json), exist_ok=True)
    tmp = args.json + ".tmp"
    with open(tmp, "w") as f:
        json.dump({"tolerance": args.tol, "rows": rows}, f, indent=1)
    os.replace(tmp, args.json)
    return rows


if __name__ == "__main__":
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))
    main()
