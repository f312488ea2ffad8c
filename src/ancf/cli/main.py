"""The ``ancf`` command: one sub-command per study or task."""
import argparse
import sys

from ..errors import AncfError


def _cmd_table1(args):
    from ..studies import table1
    from .progress import Progress

    columns = table1.COLUMNS
    n_rows = len(columns) * sum(1 for n in table1.MESHES if n <= args.max_mesh)
    with Progress(n_rows, "Table 1", enabled=not args.quiet) as bar:
        rows = table1.run(max_mesh=args.max_mesh, linear=not args.nonlinear,
                          progress=lambda r: bar.update(f"{r['element']} nu={r['nu']:g} {r['mesh']}x{r['mesh']}"))
    print(table1.format_table(rows))
    if args.json:
        from ..io.atomic import write_json
        write_json(args.json, {"rows": rows})
        print(f"wrote {args.json}")
    return 0


def build_parser():
    parser = argparse.ArgumentParser(
        prog="ancf", description="Fully-parameterized ANCF plate elements (Matikainen, Mikkola & Schwab 2009).")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("table1", help="Table 1: simply supported plate, paper beside ours",
                       description="Reproduce Table 1 (centre deflection of the simply supported plate, "
                                   "H/L = 0.01) with both normalisations, the paper's values beside ours.")
    p.add_argument("--max-mesh", type=int, default=128, metavar="N",
                   help="largest mesh N (whole plate N x N), default 128")
    p.add_argument("--json", metavar="PATH", help="write the rows as JSON to PATH (atomically)")
    p.add_argument("--nonlinear", action="store_true", help="Newton instead of the linear solve K0 u = F")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_table1)
    return parser


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except AncfError as exc:
        print(f"ancf {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
