"""The ``ancf`` command: one sub-command per study or task.

Bad input ends with exit status 2 and one line naming it; SIGINT and SIGTERM end with 130 /
143 and one line, after the staging files are removed (earlier outputs stay as they were).
"""
import argparse
import math
import os
import signal
import sys

from .. import __version__
from ..errors import AncfError


class Interrupted(BaseException):
    """Raised in the main thread by SIGINT / SIGTERM so that cleanup code runs."""

    def __init__(self, signum):
        super().__init__(signum)
        self.signum = signum


def _on_signal(signum, frame):
    # a second signal during the cleanup is ignored: the cleanup is short and must finish
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    raise Interrupted(signum)


def _cmd_table1(args):
    from ..studies import table1
    from .progress import Progress

    _check_files(args, "json")
    columns = table1.COLUMNS + table1.COLUMNS_BEYOND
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


def _cmd_modes(args):
    from .. import plot
    from ..io.atomic import write_json
    from ..studies import figure2
    from .progress import Progress

    _check_files(args, "json", "png")
    with Progress(None, "modes", enabled=not args.quiet, bar=False) as bar:
        bar.note(figure2.describe(args.nx, args.ny, args.k))
        modal = figure2.run(element=args.element, lx=args.lx, ly=args.ly, thickness=args.thickness, E=args.E,
                            nu=args.nu, rho=args.rho, nx=args.nx, ny=args.ny, k=args.k)
        bar.note(f"eigen-solve done in {modal.seconds:.1f} s; classifying the modes")
        rows = figure2.table_rows(modal)
        print(figure2.format_table(rows))
        if args.json:
            write_json(args.json, {"modes": [{k: r[k] for k in ("index", "omega", "hz", "class")} for r in rows]})
            print(f"wrote {args.json}")
        if args.png:
            idx, labels = figure2.panel_indices(modal)
            bar.note(f"drawing {len(idx)} modes: {args.png}")
            plot.mode_panel(modal, idx, args.png, labels)
            print(f"wrote {args.png}")
    return 0


def _cmd_figure3(args):
    from .. import plot
    from ..io.atomic import write_json
    from ..studies import figure3
    from .progress import Progress

    _check_files(args, "json", "png")
    n = len(figure3.ELEMENTS) * len(figure3.H_OVER_L) * sum(1 for m in figure3.MESHES if m <= args.max_mesh)
    with Progress(n, "Figure 3", enabled=not args.quiet) as bar:
        rows = figure3.run(max_mesh=args.max_mesh, progress=lambda r: bar.update(
            f"{r['element']} H/L={r['h_over_l']} {r['mesh']}x{r['mesh']}"))
    print(figure3.format_table(rows))
    if args.json:
        write_json(args.json, {"rows": rows})
        print(f"wrote {args.json}")
    if args.png:
        figure3.plot(rows, args.png)
        print(f"wrote {args.png}")
    return 0


def _cmd_reproduce(args):
    from ..studies import reproduce
    from .progress import Progress

    with Progress(reproduce.steps(args.quick), "reproduce", enabled=not args.quiet, unit="step") as bar:
        path = reproduce.run(out=args.out, quick=args.quick, progress=bar.update)
    print(f"wrote {path}")
    return 0


def _cmd_example(args):
    from ..case.run import check_steps, dynamic_steps
    from ..io.atomic import output_folder, write_json
    from ..studies import examples
    from .progress import Progress

    out = args.out or f"example_{args.name}_out"
    _check_files(args, "json")
    n = dynamic_steps(args.t_end, args.dt)
    check_steps(n, f"--t-end {args.t_end:g} / --dt {args.dt:g}", args.allow_long)
    with output_folder(out, "--out") as stage, \
            Progress(n, f"example {args.name}", enabled=not args.quiet, unit="step") as bar:
        bar.note(f"{n} steps of dt = {args.dt:g} s to t = {args.t_end:g} s ({args.method})")
        hist, data = examples.run(args.name, t_end=args.t_end, dt=args.dt, method=args.method, mesh=args.mesh,
                                  out=stage, rho_inf=args.rho_inf,
                                  progress=lambda t, rate: bar.update(f"t = {t:.4f} s, {rate:.0f} steps/s"))
    print(hist)
    E = hist.total_energy
    print(f"total energy: start {E[0]:.6g} J, end {E[-1]:.6g} J; corner at the end {data['corner'][-1]}")
    if args.json:
        write_json(args.json, data)
        print(f"wrote {args.json}")
    print(f"wrote {out}/ (VTK series, npz, energy and trajectory plots)")
    return 0


def _cmd_run(args):
    from ..case import load_case, run_case
    from ..io.atomic import check_output_folder
    from .progress import Progress

    case = load_case(args.case)  # CaseError (exit 2) before anything runs
    out = args.out or os.path.splitext(os.path.basename(args.case))[0] + "_out"
    petsc = args.backend == "petsc"
    if not petsc:
        check_output_folder(out, "--out")
    quiet = args.quiet or petsc
    kind = case["analysis"]["type"]
    total = None
    if kind == "dynamic":
        from ..case.run import dynamic_steps
        total = dynamic_steps(case["analysis"]["t_end"], case["analysis"]["dt"])
    with Progress(total, f"run {os.path.basename(args.case)}", enabled=not quiet, unit="step") as bar:
        try:
            summary = run_case(case, out, progress=bar.update, backend=args.backend, petsc_solver=args.petsc_solver,
                               resume=args.resume, allow_long=args.allow_long,
                               check_memory=not args.no_memory_check, note=bar.note)
        except Exception as exc:
            if not petsc:
                raise
            # under mpirun a rank that fails alone would leave the others waiting in a collective
            from mpi4py import MPI
            print(f"ancf run: error: rank {MPI.COMM_WORLD.Get_rank()}: {exc}", file=sys.stderr, flush=True)
            MPI.COMM_WORLD.Abort(2)
    if summary is None:  # a non-writing MPI rank
        return 0
    print(f"{summary['analysis']} analysis of {summary['elements']} elements ({summary['element']}) done; "
          f"wrote {out}/result.json")
    return 0


def _check_files(args, *names):
    from ..io.atomic import check_output_file
    for name in names:
        path = getattr(args, name, None)
        if path:
            check_output_file(path, f"--{name}")


def _positive_int(text):
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected an integer") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"{text}: must be a positive integer")
    return v


def _table1_mesh(text):
    v = _positive_int(text)
    if v < 2:
        raise argparse.ArgumentTypeError(f"{text}: the smallest Table 1 mesh is 2 (2 x 2); give N >= 2")
    return v


def _finite(text):
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a number") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"{text}: must be finite")
    return v


def _positive(text):
    v = _finite(text)
    if not v > 0:
        raise argparse.ArgumentTypeError(f"{text}: must be > 0")
    return v


def _fraction(text):
    v = _finite(text)
    if not 0 <= v <= 1:
        raise argparse.ArgumentTypeError(f"{text}: must lie in [0, 1]")
    return v


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error: the argument, the value, what was expected."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser():
    parser = _Parser(
        prog="ancf", description="Fully-parameterized ANCF plate elements (Matikainen, Mikkola & Schwab 2009).")
    parser.add_argument("--version", action="version", version=f"ancf {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=_Parser)

    p = sub.add_parser("table1", help="Table 1: simply supported plate, paper beside ours",
                       description="Reproduce Table 1 (centre deflection of the simply supported plate, "
                                   "H/L = 0.01) with both normalisations, the paper's values beside ours.")
    p.add_argument("--max-mesh", type=_table1_mesh, default=128, metavar="N",
                   help="largest mesh N (whole plate N x N), N >= 2, default 128")
    p.add_argument("--json", metavar="PATH", help="write the rows as JSON to PATH (atomically)")
    p.add_argument("--nonlinear", action="store_true", help="Newton instead of the linear solve K0 u = F")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_table1)

    p = sub.add_parser("modes", help="eigenmodes of one element or a free mesh (Figure 2)",
                       description="Modes K phi = omega^2 M phi of a free plate (default: the paper's one element "
                                   "1 x 1 x 0.01 m, nu 0.3, rho 7850), classified by their strain-energy split.")
    p.add_argument("--element", default="P48", help="element variant (default P48)")
    p.add_argument("--lx", type=_positive, default=1.0, help="length in x [m]")
    p.add_argument("--ly", type=_positive, default=1.0, help="length in y [m]")
    p.add_argument("--thickness", type=_positive, default=0.01, help="thickness H [m]")
    p.add_argument("--E", type=_positive, default=210e9, help="Young's modulus [Pa]")
    p.add_argument("--nu", type=_finite, default=0.3, help="Poisson's ratio, in (-1, 0.5)")
    p.add_argument("--rho", type=_positive, default=7850.0, help="density [kg/m^3]")
    p.add_argument("--nx", type=_positive_int, default=1, help="elements in x")
    p.add_argument("--ny", type=_positive_int, default=1, help="elements in y")
    p.add_argument("-k", type=_positive_int, default=None, help="number of elastic modes (default 42: all of one element)")
    p.add_argument("--json", metavar="PATH", help="write {modes: [...]} as JSON")
    p.add_argument("--png", metavar="PATH", help="draw a Figure-2-like panel of mode shapes")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=_cmd_modes)

    p = sub.add_parser("figure3", help="Figure 3: first-mode convergence of the free square plate",
                       description="First elastic frequency of the free square plate (nu 0.3), H/L = 0.01 and "
                                   "0.001, normalised by the Kirchhoff value lambda_1 = 13.468.")
    p.add_argument("--max-mesh", type=_positive_int, default=32, metavar="N", help="largest mesh N x N (default 32)")
    p.add_argument("--json", metavar="PATH", help="write {rows: [...]} as JSON")
    p.add_argument("--png", metavar="PATH", help="convergence plot")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_figure3)

    p = sub.add_parser("reproduce", help="the paper's Table 1, Figure 2 and Figure 3 with a report",
                       description="Run Table 1, Figure 2 and Figure 3 and write DIR/report.md with the tables "
                                   "(Table 1 beside the paper's printed values, Figure 2's mode classes against the paper's, "
                                   "Figure 3 against the Kirchhoff value), pictures and JSON files.")
    p.add_argument("--quick", action="store_true", help="cap the meshes (Table 1 at 32 x 32, Figure 3 at 16 x 16)")
    p.add_argument("--out", default="out", metavar="DIR",
                   help="output folder (default ./out): new, empty or one ancf wrote; replaced as a whole "
                        "when the run succeeds")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser("run", help="run a TOML case file",
                       description="Validate and run a case file (geometry, element, material, constraints, "
                                   "loads, analysis, output); writes DIR/result.json, VTK files and plots. "
                                   "A malformed case exits with status 2 and writes nothing.")
    p.add_argument("case", metavar="CASE.toml")
    p.add_argument("--out", metavar="DIR",
                   help="output folder (default CASE_out): new, empty or one ancf wrote; replaced as a whole "
                        "when the run succeeds")
    p.add_argument("--resume", action="store_true",
                   help="continue a dynamic analysis from DIR.checkpoint.npz (written every [analysis] "
                        "checkpoint_every steps) with the same case: only t_end, checkpoint_every and [output] "
                        "may change")
    p.add_argument("--allow-long", action="store_true",
                   help="run a dynamic analysis of more than 1e7 time steps")
    p.add_argument("--no-memory-check", action="store_true",
                   help="build the model even when it looks larger than the available memory")
    p.add_argument("--backend", choices=["pardiso", "superlu", "petsc"], default=None,
                   help="linear solver back end (default: the fastest installed); petsc: distributed "
                        "assembly and KSP solves, run under mpirun (static and modal analyses)")
    p.add_argument("--petsc-solver", choices=["auto", "mumps", "gamg"], default="auto",
                   help="with --backend petsc: auto (MUMPS when PETSc has it), mumps, or gamg (CG with "
                        "smoothed-aggregation AMG and the rigid-body near-null space, for models too "
                        "large to factorise)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("example", help="worked dynamic examples: the plate pendulum, a spinning drop",
                       description="Integrate a worked example and write a VTK series, energy and trajectory plots.")
    p.add_argument("name", choices=["pendulum", "drop"])
    p.add_argument("--t-end", type=_positive, default=1.0, help="end time [s] (default 1)")
    p.add_argument("--dt", type=_positive, default=1e-3, help="time step [s] (default 1e-3)")
    p.add_argument("--method", default="generalized-alpha",
                   choices=["generalized-alpha", "hht", "central-difference", "rk45"])
    p.add_argument("--rho-inf", type=_fraction, default=1.0,
                   help="spectral radius of generalized-alpha, in [0, 1] (1 = trapezoidal)")
    p.add_argument("--mesh", type=_positive_int, default=2, help="N: 2N x N elements (default 2)")
    p.add_argument("--out", metavar="DIR",
                   help="output folder (default example_NAME_out): new, empty or one ancf wrote; replaced as a whole "
                        "when the run succeeds")
    p.add_argument("--json", metavar="PATH", help="write t, energies and the corner trajectory as JSON")
    p.add_argument("--allow-long", action="store_true", help="run more than 1e7 time steps")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_example)
    return parser


def _interrupt_in(exc):
    """The Interrupted / KeyboardInterrupt that caused ``exc`` (its cause or context chain), or None."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, (Interrupted, KeyboardInterrupt)):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None


def _interrupted(prog, exc):
    """One line for an interrupt; the exit status 128 + the signal number."""
    signum = exc.signum if isinstance(exc, Interrupted) else signal.SIGINT
    name = signal.Signals(signum).name
    print(f"{prog}: interrupted by {name}; nothing new written, earlier outputs kept", file=sys.stderr)
    return 128 + signum


def main(argv=None):
    """The ``ancf`` command. SIGINT and SIGTERM are handled from the first line on (the
    package and the studies are imported here, under the handler, not before): one line and
    exit status 130 / 143, whenever they come."""
    handlers = {}
    prog = "ancf"
    try:
        try:
            for sig in (signal.SIGINT, signal.SIGTERM):
                handlers[sig] = signal.signal(sig, _on_signal)
        except ValueError:  # not the main thread: leave the signals alone
            pass
        args = build_parser().parse_args(argv)
        prog = f"ancf {args.command}"
        return args.func(args)
    except (AncfError, ValueError) as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"{prog}: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2
    except Exception as exc:  # an interrupt that another exception wraps (e.g. raised in __set_name__)
        inner = _interrupt_in(exc)
        if inner is None:
            raise
        return _interrupted(prog, inner)
    except (Interrupted, KeyboardInterrupt) as exc:
        return _interrupted(prog, exc)
    finally:
        for sig, h in handlers.items():
            signal.signal(sig, h)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
