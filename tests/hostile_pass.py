"""Hostile pass: a broad sweep of bad inputs through the real command line and the Python API.

Not a pytest module (no ``test_`` prefix, no test functions): a script that measures, to be run
again after each round of fixes::

    PYTHONPATH=src /work/main/.venv/bin/python tests/hostile_pass.py [--quick] [--json PATH]

Every input runs in its own folder under a temporary root, as a subprocess (``python -m
ancf.cli.main ...`` or a small API script) with a timeout, so that a segmentation fault or a
hang is caught. Each folder holds, before the run, the case (or script), a user's own file
``notes.txt`` and, for ``ancf run``, an output folder ``out`` that an earlier ``ancf run``
wrote (a byte copy of one written once at the start, manifest included). The user's file sits
beside ``out`` rather than inside it for the input mistakes: inside, the output-folder check
would refuse every run before its input is read, and an input that is silently accepted would
look refused. The output-folder items put foreign files inside ``out`` on purpose.

Outcomes:

- ``refused``: exit status 2 (a signal: 130 / 143; the API: a documented ``ancf`` exception),
  exactly one line on stderr, no traceback, and the folder (``out``, the checkpoint, the
  user's files) unchanged byte for byte;
- ``traceback``: a Python traceback, more than one stderr line, or another exit status;
- ``crash``: killed by a signal (e.g. -11, a segmentation fault) or the timeout;
- ``silent``: exit status 0 although the input is bad, or a non-finite number in the results
  (result.json, any .vtu, any .npz), or a wrong answer of a measurement (linear stresses);
- ``lost``: a file that ancf did not write changed or removed;
- ``debris``: refused in one line, but something was left behind or an earlier output altered
  (a ``.stage-`` folder or link, a changed file of the earlier ancf output);
- ``ok``: a valid control: exit status 0 and finite results.

A refusal is also checked for its message (``misleading`` in the table): it should name the case
file and the key or value at fault, and not say what the issue calls misleading ("singular
matrix", "use more load steps", NumPy's "Integers to negative integer powers").

Compile notices are silenced (ANCF_COMPILE_NOTICE=0), and the valid controls run first with a
long timeout so that the numba kernels are compiled (once per tree) before the timed inputs.
"""
import argparse
import copy
import hashlib
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import textwrap
import time
import tomllib
from dataclasses import dataclass, field

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SRC = os.path.join(ROOT, "src")
EXAMPLES = os.path.join(ROOT, "examples")
TIMEOUT = 120  # [s] per input
WARM_TIMEOUT = 900  # [s] per valid control (they compile the kernels)
NAN, INF = float("nan"), float("inf")

OUTCOMES = ("refused", "ok", "traceback", "crash", "silent", "lost", "debris")
HEADINGS = ("Data loss", "Silently wrong", "Crashes and tracebacks", "Misleading messages",
            "Case-file mistakes (sweep)", "Command-line options", "Valid controls")
#: phrases the issue names as misleading or raw (case-insensitive)
NEVER = ("singular matrix", "use more load steps", "integers to negative integer powers")
USER_NOTE = "the user's own notes: keep me\n"


# -- TOML ------------------------------------------------------------------------------------
class Raw(str):
    """TOML text written as it is (a value no Python type spells)."""


def toml_value(v):
    if isinstance(v, Raw):
        return str(v)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(v)


def _is_tables(v):
    return isinstance(v, list) and v and all(isinstance(x, dict) for x in v)


def toml_dumps(doc):
    """A case dict as TOML: top-level scalars, [tables] (nested dicts as [a.b]), [[arrays]]."""
    lines = []

    def table(prefix, d):
        for k, v in d.items():
            if not isinstance(v, dict):
                lines.append(f"{k} = {toml_value(v)}")
        for k, v in d.items():
            if isinstance(v, dict):
                lines.append(f"[{prefix}{k}]")
                table(f"{prefix}{k}.", v)

    for k, v in doc.items():
        if not isinstance(v, dict) and not _is_tables(v):
            lines.append(f"{k} = {toml_value(v)}")
    for k, v in doc.items():
        if isinstance(v, dict):
            lines.append(f"[{k}]")
            table(f"{k}.", v)
    for k, v in doc.items():
        if _is_tables(v):
            for item in v:
                lines.append(f"[[{k}]]")
                table(f"{k}.", item)
    return "\n".join(lines) + "\n"


# -- valid bases: a 2 x 1 plate of 1 x 0.5 x 0.01 m, clamped at x = 0 ------------------------
ANALYSES = ("static", "modal", "dynamic", "path", "buckling")
PLATE = {"type": "rectangle", "lx": 1.0, "ly": 0.5, "nx": 2, "ny": 1, "thickness": 0.01}
MATERIAL = {"E": 1e9, "nu": 0.3, "rho": 1000.0}
SOFT = {"E": 1e6, "nu": 0.3, "rho": 10.0}
TIP = {"type": "point", "node": 2, "force": [0.0, 0.0, -1.0]}  # node 2 = (1, 0)
ANALYSIS = {"static": {"type": "static", "steps": 2},
            "modal": {"type": "modal", "modes": 4},
            "dynamic": {"type": "dynamic", "t_end": 0.004, "dt": 0.001},
            "path": {"type": "path", "steps": 3, "max_steps": 10},
            "buckling": {"type": "buckling", "modes": 2}}


def base(kind):
    case = {"title": f"hostile pass: {kind}", "geometry": dict(PLATE), "material": dict(MATERIAL),
            "constraints": [{"edge": "x0", "fix": "all"}], "analysis": dict(ANALYSIS[kind])}
    if kind in ("static", "dynamic", "path"):
        case["loads"] = [dict(TIP)]
    elif kind == "buckling":
        case["loads"] = [{"type": "edge", "edge": "x1", "force": [-1.0, 0.0, 0.0]}]
    if kind == "dynamic":
        case["output"] = {"every": 1}
    return case


MECH_ANALYSIS = {"static": {"type": "static"}, "modal": {"type": "modal", "modes": 3},
                 "dynamic": {"type": "dynamic", "t_end": 0.02, "dt": 0.005},
                 "path": {"type": "path", "max_steps": 5}, "buckling": {"type": "buckling", "modes": 2}}


def mechanism(kind):
    """A 1 x 0.1 m strip held by a hub on a driven revolute joint, a spring at its tip."""
    return {"title": f"hostile pass: mechanism, {kind}",
            "geometry": {"type": "rectangle", "lx": 1.0, "ly": 0.1, "nx": 2, "ny": 1, "thickness": 0.01},
            "material": {"E": 2.1e11, "nu": 0.0, "rho": 7850.0},
            "bodies": [{"name": "hub", "mass": 5.0, "inertia": [0.05, 0.05, 0.05], "position": [0.0, 0.05, 0.0]}],
            "joints": [{"kind": "revolute", "a": "ground", "b": "hub", "axis": [0, 0, 1], "name": "motor",
                        "angle": "0.1 * t"},
                       {"kind": "fixed", "a": "hub", "b": {"at": [0.0, 0.0, 0.0]}},
                       {"kind": "fixed", "a": "hub", "b": {"at": [0.0, 0.1, 0.0]}}],
            "springs": [{"kind": "translational", "a": "ground", "b": {"at": [1.0, 0.1, 0.0]}, "stiffness": 10.0,
                         "point_a": [1.0, 0.1, 0.5]}],
            "loads": [dict(TIP)], "analysis": dict(MECH_ANALYSIS[kind])}


def laminate(angle=0.0):
    return {"law": "laminate", "plies": [{"material": "a", "thickness": 0.005, "angle": 0.0},
                                         {"material": "a", "thickness": 0.005, "angle": angle}]}


def msh(nodes, quads):
    """A Gmsh 2.2 ASCII file of quadrilaterals (1-based node numbers)."""
    out = ["$MeshFormat", "2.2 0 8", "$EndMeshFormat", "$Nodes", str(len(nodes))]
    out += [f"{i + 1} {x} {y} 0" for i, (x, y) in enumerate(nodes)]
    out += ["$EndNodes", "$Elements", str(len(quads))]
    out += [f"{i + 1} 3 2 0 1 " + " ".join(str(n + 1) for n in q) for i, q in enumerate(quads)]
    return "\n".join(out + ["$EndElements"]) + "\n"


GRID = [[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [0.0, 0.5], [0.5, 0.5], [1.0, 0.5]]
GOOD_QUADS = [[0, 1, 4, 3], [1, 2, 5, 4]]
BOWTIE_QUADS = [[0, 1, 4, 3], [1, 2, 4, 5]]  # the second crosses itself


# -- the inputs ------------------------------------------------------------------------------
@dataclass
class Input:
    name: str
    heading: str
    item: str  # the issue's bullet (or the sweep's mistake kind) it covers
    analysis: str = "-"
    kind: str = "run"  # run (ancf run CASE), cli (other arguments), api (a script), signal
    expect: str = "refused"
    case: object = None  # dict, TOML text or bytes (kind run / signal)
    argv: list = None  # for cli / signal: arguments after ``-m ancf.cli.main``
    extra: list = field(default_factory=list)  # more arguments of ancf run
    files: dict = field(default_factory=dict)  # more files of the input's folder
    out: str = "ancf"  # what the output folder holds before (see prepare)
    checkpoint: str = None  # None, "good", "truncated", "empty"
    code: str = None  # kind api: the body of the script
    sig: tuple = None  # kind signal: (signal, delay [s])
    must: list = field(default_factory=list)  # fragments a refusal should name
    never: list = field(default_factory=list)  # fragments that make it misleading
    post: object = None  # a measurement of a successful run: f(folder) -> None or the reason it is wrong
    quick: bool = False


def _edit(case, fn):
    case = copy.deepcopy(case)
    fn(case)
    return case


def _set(section, **kw):
    def fn(c):
        c.setdefault(section, {}).update(kw)
    return fn


def _material(table, named=None):
    def fn(c):
        c["material"] = table
        if named:
            c["materials"] = named
    return fn


def _where(expr):
    def fn(c):
        c["constraints"][0] = {"where": expr, "fix": "all"}
    return fn


def _region(expr):
    def fn(c):
        c["materials"] = {"soft": dict(SOFT)}
        c["regions"] = [{"where": expr, "material": "soft"}]
    return fn


def _element(name, **mat):
    def fn(c):
        c["element"] = {"name": name}
        c["material"].update(mat)
    return fn


def _gmsh(text):
    def fn(c):
        c["geometry"] = {"type": "gmsh", "file": "mesh.msh", "thickness": 0.01}
    return fn, {"mesh.msh": text}


def _quad_mesh(quads):
    def fn(c):
        c["geometry"] = {"type": "quad_mesh", "nodes": GRID, "elements": quads, "thickness": 0.01}
    return fn


def _chain(*fns):
    def fn(c):
        for f in fns:
            f(c)
    return fn


# Each sweep mistake: (item, heading, must, analyses (None: all five), edit, files, quick analyses)
SW, SILENT, CRASH, MISLEAD, LOSS = HEADINGS[4], HEADINGS[1], HEADINGS[2], HEADINGS[3], HEADINGS[0]
LAM = {"a": dict(MATERIAL)}
MISTAKES = [
    # unknown keys
    ("unknown key [geometry] thikness", SW, ["thikness"], None, _set("geometry", thikness=0.01), {}, ("static",)),
    ("unknown key [material] Young", SW, ["Young"], ("static", "modal"), _set("material", Young=1e9), {}, ()),
    ("unknown key [analysis] stepz", SW, ["stepz"], None, _set("analysis", stepz=2), {}, ()),
    ("unknown key in [[constraints]]", SW, ["fixed"], ("static", "dynamic"),
     lambda c: c["constraints"][0].update(fixed="all"), {}, ()),
    ("unknown table [solver]", SW, ["solver"], ("static",), _set("solver", tolerance=1e-9), {}, ()),
    # keys that do not apply (the issue: "Keys that do not apply are ignored")
    ("k_s with P48", SILENT, ["k_s"], None, _set("material", k_s=0.8), {}, ("static",)),
    ("k_s with P48ans", SILENT, ["k_s"], None, _element("P48ans", k_s=0.8), {}, ("static",)),
    ("k_s with P48ans-eas", SILENT, ["k_s"], None, _element("P48ans-eas", k_s=0.8), {}, ("dynamic",)),
    ("k_s with neo-hooke", SILENT, ["k_s"], None,
     _material({"law": "neo-hooke", "E": 1e9, "nu": 0.3, "rho": 1000.0, "k_s": 0.8}), {}, ()),
    ("E with a laminate", SILENT, ["E"], None, _material(dict(laminate(), E=1e9), LAM), {}, ("static",)),
    ("E with mooney-rivlin", SILENT, ["E"], None,
     _material({"law": "mooney-rivlin", "c10": 1e6, "c01": 1e5, "kappa": 1e8, "rho": 1000.0, "E": 1e9}), {},
     ("buckling",)),
    ("c10 with svk", SILENT, ["c10"], None, _set("material", c10=1e6), {}, ()),
    # keys of another analysis or mesh kind
    ("key of another analysis type", SW, [], None, None, {}, ()),  # filled per analysis below
    ("rectangle with radius", SW, ["radius"], ("static", "modal"), _set("geometry", radius=1.0), {}, ()),
    # wrong types
    ("E = \"stiff\" (a string)", SW, ["E"], None, _set("material", E="stiff"), {}, ()),
    ("nx = 2.5 (not an integer)", SW, ["nx"], ("static",), _set("geometry", nx=2.5), {}, ()),
    ("thickness = [0.01] (a list)", SW, ["thickness"], ("static", "modal"), _set("geometry", thickness=[0.01]), {}, ()),
    ("fix = 3 (a number)", SW, ["fix"], ("static", "buckling"), lambda c: c["constraints"][0].update(fix=3), {}, ()),
    # non-finite, negative and absurd numbers
    ("E = nan", SW, ["E"], None, _set("material", E=NAN), {}, ("static",)),
    ("E = inf", SW, ["E"], ("static",), _set("material", E=INF), {}, ()),
    ("E = -1e9", SW, ["E"], None, _set("material", E=-1e9), {}, ()),
    ("E = 1e308", MISLEAD, ["E"], None, _set("material", E=1e308), {}, ("static",)),
    ("nu = 0.5", SW, ["nu"], None, _set("material", nu=0.5), {}, ()),
    ("nu = -1.5", SW, ["nu"], ("static",), _set("material", nu=-1.5), {}, ()),
    ("rho = -1", SW, ["rho"], None, _set("material", rho=-1.0), {}, ()),
    ("rho = nan", SW, ["rho"], ("dynamic",), _set("material", rho=NAN), {}, ()),
    ("thickness = 1e-300", MISLEAD, ["thickness"], None, _set("geometry", thickness=1e-300), {}, ("static",)),
    ("thickness = 0", SW, ["thickness"], ("static",), _set("geometry", thickness=0.0), {}, ()),
    ("lx = inf", SW, ["lx"], ("static",), _set("geometry", lx=INF), {}, ()),
    ("ply angle 1e300", CRASH, ["angle"], None, _material(laminate(1e300), LAM), {}, ("static",)),
    ("ply angle nan", SW, ["angle"], ("static",), _material(laminate(NAN), LAM), {}, ()),
    # selections that match nothing
    ("region matching no element", SILENT, ["regions"], None, _region("x > 5"), {}, ("static",)),
    ("constraint where selecting no node", SW, ["where"], None, _where("x < -1"), {}, ()),
    # where expressions
    ("where sqrt(x, y) < 1e-9 (positional out)", SILENT, ["sqrt"], None, _where("sqrt(x, y) < 1e-9"), {},
     ("static",)),
    ("where abs(x, y) < 1e-9 (positional out)", SILENT, ["abs"], None, _where("abs(x, y) < 1e-9"), {}, ()),
    ("where abs() < 1", CRASH, ["abs"], None, _where("abs() < 1"), {}, ("static",)),
    ("where with 100000 leading '-'", CRASH, ["where"], None, _where("-" * 100_000 + "x < 1"), {}, ("modal",)),
    ("region where abs(x, y) < 1", SILENT, ["abs"], ("dynamic",), _region("abs(x, y) < 1"), {}, ()),
    # meshes
    ("bow-tie quad in a node mesh", MISLEAD, ["self-intersecting"], None, _quad_mesh(BOWTIE_QUADS), {},
     ("static",)),
    ("bow-tie quad in a Gmsh file", MISLEAD, ["self-intersecting"], None, *_gmsh(msh(GRID, BOWTIE_QUADS)),
     ()),
    ("garbage .msh", CRASH, ["mesh.msh"], None, *_gmsh("garbage\nnot a mesh at all\n"), ("static",)),
    # non-finite results
    ("constraint value = 1e200", SILENT, [], None,
     lambda c: c["constraints"].append({"nodes": [5], "fix": ["r3"], "value": 1e200}), {}, ("static",)),
    ("point force -1e308", SILENT, [], ("static", "dynamic", "path", "buckling"),
     lambda c: c.setdefault("loads", []).append({"type": "point", "node": 5, "force": [0.0, 0.0, -1e308]}),
     {}, ("static",)),
    ("constraint value = 1e200, steps = 1", SILENT, [], ("static",),
     _chain(lambda c: c["constraints"].append({"nodes": [5], "fix": ["r3"], "value": 1e200}),
            _set("analysis", steps=1)), {}, ()),
    ("point force -1e308, steps = 1", SILENT, [], ("static",),
     _chain(lambda c: c["loads"].append({"type": "point", "node": 5, "force": [0.0, 0.0, -1e308]}),
            _set("analysis", steps=1)), {}, ()),
]

#: per analysis: a key of another analysis, and the settings of the analysis itself that are bad
OTHER_KEY = {"static": ("dt", 0.001), "modal": ("steps", 2), "dynamic": ("modes", 4), "path": ("linear", True),
             "buckling": ("t_end", 1.0)}
ANALYSIS_MISTAKES = {
    "static": [("steps = 0", {"steps": 0}), ("steps = -1", {"steps": -1}),
               ("steps = 1000000000", {"steps": 1_000_000_000}), ("steps = \"ten\"", {"steps": "ten"})],
    "path": [("steps = 0", {"steps": 0}), ("steps = 1000000000", {"steps": 1_000_000_000}),
             ("max_steps = 0", {"max_steps": 0}), ("load_factor = nan", {"load_factor": NAN}),
             ("load_factor = -inf", {"load_factor": -INF})],
    "dynamic": [("dt = 0", {"dt": 0.0}), ("dt = -1e-3", {"dt": -1e-3}), ("dt = nan", {"dt": NAN}),
                ("dt = 1e-300", {"dt": 1e-300}), ("t_end = -1", {"t_end": -1.0}), ("t_end = nan", {"t_end": NAN}),
                ("t_end = inf", {"t_end": INF}), ("rho_inf = 2", {"rho_inf": 2.0})],
    "modal": [("modes = 0", {"modes": 0}), ("modes = -1", {"modes": -1}),
              ("modes = 1000000000", {"modes": 1_000_000_000}), ("modes = 4.0", {"modes": 4.0})],
    "buckling": [("modes = 0", {"modes": 0}), ("modes = -1", {"modes": -1}),
                 ("modes = 1000000000", {"modes": 1_000_000_000})],
}


def sweep():
    out = []
    for item, heading, must, analyses, fn, files, quick in MISTAKES:
        for a in analyses or ANALYSES:
            if item == "key of another analysis type":
                key, value = OTHER_KEY[a]
                fn_a, must_a = _set("analysis", **{key: value}), [key]
            else:
                fn_a, must_a = fn, must
            out.append(Input(f"{item}", heading, item, a, case=_edit(base(a), fn_a), files=dict(files),
                             must=["case.toml"] + must_a, quick=a in quick))
    for a, rows in ANALYSIS_MISTAKES.items():
        for label, kw in rows:
            key = next(iter(kw))
            heading = MISLEAD if label == "steps = 1000000000" else SW
            out.append(Input(f"[analysis] {label}", heading, "absurd analysis settings", a,
                             case=_edit(base(a), _set("analysis", **kw)), must=["case.toml", key],
                             never=["did not converge"] if key == "steps" else [],
                             quick=label in ("steps = 1000000000", "t_end = -1") and a != "path"))
    for a in ("modal", "dynamic"):
        out.append(Input("rho = 0 where mass is needed", SW, "absurd numbers", a,
                         case=_edit(base(a), _set("material", rho=0.0)), must=["case.toml", "rho"]))
    return out


def mechanism_inputs():
    rows = [("joint b {at} 49 m from the plate", SILENT, ["at", "50"],
             lambda c: c["joints"][2].update(b={"at": [50.0, 0.0, 0.0]})),
            ("spring b {at} 49 m from the plate", SILENT, ["at", "50"],
             lambda c: c["springs"][0].update(b={"at": [50.0, 0.1, 0.0]})),
            ("driver angle = max()", CRASH, ["max", "joints"], lambda c: c["joints"][0].update(angle="max()")),
            ("body mass = -1", SW, ["mass"], lambda c: c["bodies"][0].update(mass=-1.0)),
            ("body inertia = \"x\"", SW, ["inertia"], lambda c: c["bodies"][0].update(inertia="x")),
            ("body position nan", SW, ["position"], lambda c: c["bodies"][0].update(position=[NAN, 0.0, 0.0])),
            ("joint kind \"weld\"", SW, ["weld"], lambda c: c["joints"][1].update(kind="weld")),
            ("joint b = \"nobody\"", SW, ["nobody"], lambda c: c["joints"][1].update(b="nobody"))]
    only = {"body inertia = \"x\"": ("static", "dynamic"), "body position nan": ("dynamic",),
            "joint kind \"weld\"": ("dynamic",), "joint b = \"nobody\"": ("dynamic",)}
    out = []
    for a in ("static", "modal", "dynamic"):
        for item, heading, must, fn in rows:
            if a not in only.get(item, (a,)):
                continue
            out.append(Input(item, heading, item, a, case=_edit(mechanism(a), fn), must=["case.toml"] + must,
                             quick=a == "dynamic" and item.startswith(("joint b {at}", "driver"))))
    out.append(Input("driver angle = sqrt(0.01 - t)", MISLEAD, "driver sqrt(0.01 - t)", "dynamic",
                     case=_edit(mechanism("dynamic"), lambda c: c["joints"][0].update(angle="sqrt(0.01 - t)")),
                     must=["case.toml", "motor", "t ="], quick=True))
    for a in ("path", "buckling"):
        out.append(Input("a mechanism (bodies, joints) in this analysis", SILENT, "keys that do not apply", a,
                         case=mechanism(a), must=["case.toml", "joint"]))
    return out


# -- resume ------------------------------------------------------------------------------------
def checkpointed(t_end=0.004):
    return _edit(base("dynamic"), _set("analysis", t_end=t_end, checkpoint_every=2))


def resume_inputs():
    longer = checkpointed(0.008)
    rows = [("resume after g changed", SILENT, "good", ["g"],
             _edit(longer, lambda c: c["loads"].append({"type": "gravity", "g": [0.0, 0.0, -20.0]}))),
            ("resume after E changed", SILENT, "good", ["E"], _edit(longer, _set("material", E=2e9))),
            ("resume after the element changed", SILENT, "good", ["element"],
             _edit(longer, _set("element", name="P48ans"))),
            ("resume after dt changed", SILENT, "good", ["dt"], _edit(longer, _set("analysis", dt=0.0005))),
            ("resume after the clamp changed", SILENT, "good", ["constraints"],
             _edit(longer, lambda c: c["constraints"][0].update(fix="r"))),
            ("truncated checkpoint --resume", CRASH, "truncated", ["checkpoint"], longer),
            ("empty checkpoint --resume", CRASH, "empty", ["checkpoint"], longer),
            ("--resume without a checkpoint", SW, None, ["checkpoint"], longer)]
    out = [Input(name, heading, name, "dynamic", case=case, extra=["--resume"], checkpoint=ckpt,
                 must=["case.toml", "--resume"] + must, quick=name.startswith(("resume after g", "truncated")))
           for name, heading, ckpt, must, case in rows]
    for a in ("static", "modal", "path", "buckling"):
        out.append(Input("--resume of a non-dynamic analysis", SW, "resume", a, case=base(a), extra=["--resume"],
                         checkpoint="good", must=["--resume"]))
    out.append(Input("resume with only t_end changed", HEADINGS[6], "resume", "dynamic", expect="ok", case=longer,
                     extra=["--resume"], checkpoint="good", quick=True))
    return out


# -- output folders, links, the CLI options -----------------------------------------------------
def output_inputs():
    out = []
    for a in ANALYSES:
        for layout, label, must in (("notes", "out/ = ancf output + notes.txt", "notes.txt"),
                                    ("mydata", "out/ = ancf output + mydata/raw.csv", "mydata"),
                                    ("holiday", "out/ = only holiday.png + settings.json", "holiday.png")):
            out.append(Input(label, LOSS, "--out deletes files ancf did not write", a, case=base(a), out=layout,
                             must=["--out", must], quick=a == "static" and layout != "mydata"))
    for a, layout, expect, label in (("static", "link-empty", "ok", "--out a link to an empty folder"),
                                     ("static", "link-ancf", "ok", "--out a link to an ancf folder"),
                                     ("dynamic", "link-ancf", "ok", "--out a link to an ancf folder"),
                                     ("static", "link-notes", "refused", "--out a link to ancf output + notes.txt"),
                                     ("static", "link-dangling", "refused", "--out a dangling link"),
                                     ("static", "file", "refused", "--out an existing user file")):
        out.append(Input(label, LOSS, "a symlinked --out", a, expect=expect, case=base(a), out=layout,
                         must=["--out"], quick=layout in ("link-ancf", "link-notes") and a == "static"))
    out.append(Input("--out the case file itself", LOSS, "--out deletes files ancf did not write", "static",
                     kind="cli", case=base("static"), out="none",
                     argv=["run", "case.toml", "--out", "case.toml", "--quiet"], must=["--out", "case.toml"]))
    pend = ["example", "pendulum", "--t-end", "0.002", "--dt", "0.001", "--mesh", "1", "--out", "out", "--quiet"]
    out.append(Input("example pendulum, out/ = ancf output + notes.txt", LOSS, "--out deletes files ancf did not "
                     "write", kind="cli", argv=pend, out="notes", must=["--out", "notes.txt"], quick=True))
    out.append(Input("reproduce --quick, out/ = only holiday.png + settings.json", LOSS, "--out deletes files ancf "
                     "did not write", kind="cli", argv=["reproduce", "--quick", "--out", "out", "--quiet"],
                     out="holiday", must=["--out", "holiday.png"]))
    out.append(Input("example pendulum into an ancf folder", HEADINGS[6], "controls", kind="cli", expect="ok",
                     argv=pend, out="ancf"))
    return out


def cli_inputs():
    modes = ["modes", "--nx", "1", "--ny", "1", "-k", "6", "--quiet"]
    pend = ["example", "pendulum", "--t-end", "0.002", "--dt", "0.001", "--mesh", "1", "--out", "out", "--quiet"]

    def swap(argv, opt, *value):
        argv = list(argv)
        if opt in argv:
            i = argv.index(opt)
            del argv[i:i + 2]
        return argv + [opt, *value]

    rows = [(swap(modes, "--E", "nan"), "--E"), (swap(modes, "--E", "-1"), "--E"),
            (swap(modes, "--nu", "0.5"), "--nu"), (swap(modes, "--thickness", "1e-300"), "--thickness"),
            (swap(modes, "-k", "0"), "-k"), (swap(modes, "--nx", "0"), "--nx"),
            (swap(modes, "--element", "P99"), "P99"),
            (swap(pend, "--dt", "0"), "--dt"), (swap(pend, "--dt", "-0.001"), "--dt"),
            (swap(pend, "--t-end", "-1"), "--t-end"), (swap(pend, "--t-end", "nan"), "--t-end"),
            (swap(pend, "--rho-inf", "2"), "--rho-inf"),
            (swap(swap(pend, "--t-end", "1e9"), "--dt", "1e-9"), "--allow-long"),
            (swap(pend, "--method", "nope"), "--method"),
            (["table1", "--max-mesh", "1", "--quiet"], "--max-mesh"),
            (["table1", "--max-mesh", "2", "--json", ".", "--quiet"], "--json"),
            (["run", "case.toml", "--out", "out", "--backend", "nope", "--quiet"], "--backend"),
            (["run", "missing.toml", "--out", "out", "--quiet"], "missing.toml"),
            (["run", "sub", "--out", "out", "--quiet"], "sub"),
            (["nonsense"], "nonsense")]
    out = [Input(" ".join(a for a in argv if a != "--quiet"), HEADINGS[5], "options", kind="cli",
                 argv=argv, case=base("static"), files={"sub/keep.txt": USER_NOTE}, must=[must],
                 quick=" ".join(argv[-2:]) in ("--E nan", "--dt 0"))
           for argv, must in rows]
    out.append(Input("modes -k 6 (one element)", HEADINGS[6], "controls", kind="cli", expect="ok", argv=modes,
                     out="none"))
    return out


def garbage_inputs():
    rows = [("case file not TOML", "[geometry\ntype = rectangle\n"), ("empty case file", ""),
            ("binary case file", bytes(range(256)) * 4), ("case file in UTF-16", toml_dumps(base("static"))
                                                           .encode("utf-16")),
            ("no [analysis]", toml_dumps({k: v for k, v in base("static").items() if k != "analysis"})),
            ("no [geometry]", toml_dumps({k: v for k, v in base("static").items() if k != "geometry"})),
            ("[analysis] type = \"nonsense\"", toml_dumps(_edit(base("static"), _set("analysis", type="nonsense"))))]
    return [Input(name, SW, "malformed case files", case=text, must=["case.toml"], quick=name == "binary case file")
            for name, text in rows]


def signal_inputs():
    out = []
    for a in ANALYSES:
        out.append(Input("Ctrl-C 0.2 s after start", CRASH, "Ctrl-C during imports", a, kind="signal", case=base(a),
                         sig=(signal.SIGINT, 0.2), must=["interrupted"], quick=a == "static"))
    for delay in (0.5, 1.0):
        out.append(Input(f"Ctrl-C {delay} s after start", CRASH, "Ctrl-C during imports", "static", kind="signal",
                         case=base("static"), sig=(signal.SIGINT, delay), must=["interrupted"]))
    out.append(Input("SIGTERM 0.2 s after start", CRASH, "Ctrl-C during imports", "static", kind="signal",
                     case=base("static"), sig=(signal.SIGTERM, 0.2), must=["interrupted"]))
    out.append(Input("Ctrl-C 0.2 s into ancf modes", CRASH, "Ctrl-C during imports", kind="signal", out="none",
                     argv=["modes", "--quiet"], sig=(signal.SIGINT, 0.2), must=["interrupted"]))
    out.append(Input("Ctrl-C 0.2 s into ancf example", CRASH, "Ctrl-C during imports", kind="signal",
                     argv=["example", "pendulum", "--t-end", "0.01", "--mesh", "1", "--out", "out", "--quiet"],
                     sig=(signal.SIGINT, 0.2), must=["interrupted"]))
    return out


# -- the Python API (a script per input, in a subprocess) -----------------------------------------
API_PRELUDE = '''
import math, sys
import numpy as np
import ancf


def plate():
    return ancf.rectangle(1.0, 0.5, 2, 1, 0.01)


def clamped(law=None, element="P48"):
    mesh = plate()
    m = ancf.Model(mesh, law if law is not None else ancf.Material(1e9, 0.3, 1000.0), element=element)
    m.fix(mesh.nodes_where(lambda x, y, z: x < 1e-9), "all")
    return m


def finite(what, *arrays):
    for a in arrays:
        if not np.all(np.isfinite(np.asarray(a, dtype=float))):
            print(f"SILENT: {what} is not finite")
            sys.exit(0)


def pendulum(E=1e5, g=(0, 0, -9.81)):
    mesh = ancf.rectangle(0.6, 0.3, 2, 1, 0.01)
    m = ancf.Model(mesh, ancf.Material(E, 0.3, 7810.0))
    m.fix([0], "r")
    m.add_gravity(g)
    return m


try:
{body}
except ancf.AncfError as exc:
    print(f"ancf api: error: {type(exc).__name__}: {exc}", file=sys.stderr)
    sys.exit(2)
'''

LINEAR_API = '''
L, b, H, E = 1.0, 0.1, 0.01, 2.1e11
mesh = ancf.rectangle(L, b, 8, 1, H)
I = b * H ** 3 / 12
found = []
for frac in (350, 175):
    P = 3 * E * I * (L / frac) / L ** 3  # tip deflection L / frac
    m = ancf.Model(mesh, ancf.Material(E, 0.0))
    m.fix(mesh.nodes_where(lambda x, y, z: x < 1e-9), "all")
    m.add_edge_load(mesh.nodes_where(lambda x, y, z: x > L - 1e-9), (0.0, 0.0, -P / b))
    r = m.solve_static(linear=True)
    xc = 7.5 / 8 * L  # centre of the last element
    S = ancf.postprocess.evaluate(m, r.e, 7, 0.0, 0.0, [-1.0, 1.0])["stress"][:, 0]
    found.append(S / (6 * P * (L - xc) / (b * H ** 2)))  # beam theory: [-1, 1] (bottom, top)
bad = [f"L/{f}: S_xx bottom {s[0]:+.3f}, top {s[1]:+.3f} of 6M/(bH^2)" for f, s in zip((350, 175), found)
       if abs(s[0] + 1) > 0.1 or abs(s[1] - 1) > 0.1]
if bad:
    print("SILENT: solve_static(linear=True) stresses near the tip " + "; ".join(bad))
'''

RESUME_API = '''
import os
ck = "c.npz"
pendulum().integrate(0.004, 1e-3, checkpoint=ck, checkpoint_every=2)
{change}
h = {model}.integrate(0.008, 1e-3, resume=ck)
print("SILENT: the resume ran (energy balance error "
      f"{{float(np.abs(h.total_energy - h.total_energy[0]).max()):.3g}} J)")
'''


def api(name, heading, item, body, must=(), expect="refused", quick=False):
    code = API_PRELUDE.replace("{body}", textwrap.indent(body.strip(), "    "))
    return Input(name, heading, item, kind="api", code=code, expect=expect, must=list(must), out="none", quick=quick)


def api_inputs():
    rows = [
        ("Laminate(None)", CRASH, "API bare errors", "ancf.Laminate(None)", ["plies"]),
        ("RigidBody(1, \"x\", position=...)", CRASH, "API bare errors",
         "ancf.RigidBody(1, 'x', position=(0, 0, 0))", ["inertia"]),
        ("Ply(angle=1e300)", SILENT, "Ply(angle=1e300) accepted",
         "ancf.Ply(ancf.Material(1e9, 0.3), 1e-3, 1e300)", ["angle"]),
        ("Ply(angle=nan)", SILENT, "non-finite inputs", "ancf.Ply(ancf.Material(1e9, 0.3), 1e-3, float('nan'))",
         ["angle"]),
        ("laminate with a 1e300 ply angle solved", CRASH, "ply angle 1e300 segfault",
         "lam = ancf.Laminate([ancf.Ply(ancf.Material(1e9, 0.3, 1000.0), 0.01, 1e300)])\n"
         "m = clamped(lam)\nm.add_point_force(2, (0, 0, -1))\nr = m.solve_static()\nfinite('e', r.e)", ["angle"]),
        ("Material(E=nan)", SW, "non-finite inputs", "ancf.Material(float('nan'), 0.3)", ["E"]),
        ("Material(nu=0.5)", SW, "absurd numbers", "ancf.Material(1e9, 0.5)", ["nu"]),
        ("Material(rho=-1)", SW, "absurd numbers", "ancf.Material(1e9, 0.3, -1.0)", ["rho"]),
        ("Material(E=1e308)", MISLEAD, "E = 1e308", "ancf.Material(1e308, 0.3)", ["E"]),
        ("k_s with P48 (API)", SILENT, "k_s passed to elements that ignore it",
         "clamped(ancf.Material(1e9, 0.3, 1000.0, k_s=0.8), 'P48')", ["k_s"]),
        ("k_s with P48ans (API)", SILENT, "k_s passed to elements that ignore it",
         "clamped(ancf.Material(1e9, 0.3, 1000.0, k_s=0.8), 'P48ans')", ["k_s"]),
        ("k_s with P48ans-eas (API)", SILENT, "k_s passed to elements that ignore it",
         "clamped(ancf.Material(1e9, 0.3, 1000.0, k_s=0.8), 'P48ans-eas')", ["k_s"]),
        ("NeoHookean(k_s=0.8)", SILENT, "k_s passed to elements that ignore it", "ancf.NeoHookean(1e6, 0.3, k_s=0.8)",
         ["k_s"]),
        ("rectangle(thickness=1e-300)", MISLEAD, "H = 1e-300", "ancf.rectangle(1, 1, 2, 2, 1e-300)", ["thickness"]),
        ("quad_mesh with a bow-tie", MISLEAD, "bow-tie quad",
         "ancf.quad_mesh([[0, 0], [1, 0], [0, 1], [1, 1]], [[0, 1, 2, 3]], 0.01)", ["self-intersecting"]),
        ("Mesh.node_at 49 m away", SILENT, "a joint too far from the plate", "plate().node_at((50.0, 0.0, 0.0))",
         ["50"]),
        ("Regions matching no element", SILENT, "a region that matches no element",
         "clamped(ancf.Regions((lambda x, y, z: x > 5, ancf.Material(1e6, 0.3)), default=ancf.Material(1e9, 0.3)))",
         ["region"]),
        ("point force -1e308, solve_static", SILENT, "non-finite results",
         "m = clamped()\nm.add_point_force(2, (0.0, 0.0, -1e308))\nr = m.solve_static()\nfinite('e', r.e)\n"
         "E, S = m.strains_and_stresses(r.e)\nfinite('stresses', S)", []),
        ("fix value 1e200, solve_static", SILENT, "non-finite results",
         "m = clamped()\nm.fix([5], ['r3'], 1e200)\nr = m.solve_static()\nfinite('e', r.e)\n"
         "E, S = m.strains_and_stresses(r.e)\nfinite('stresses', S)", []),
        ("solve_static(steps=0)", SW, "absurd analysis settings", "m = clamped()\nm.add_point_force(2, (0, 0, -1))\n"
         "m.solve_static(steps=0)", ["steps"]),
        ("solve_static(steps=10**9)", MISLEAD, "steps = 1e9", "m = clamped()\nm.add_point_force(2, (0, 0, -1))\n"
         "m.solve_static(steps=10**9)", ["steps"]),
        ("integrate(t_end=-1)", SW, "absurd analysis settings", "pendulum().integrate(-1.0, 1e-3)", ["t_end"]),
        ("integrate(dt=0)", SW, "absurd analysis settings", "pendulum().integrate(0.01, 0.0)", ["dt"]),
        ("integrate(dt=nan)", SW, "absurd analysis settings", "pendulum().integrate(0.01, float('nan'))", ["dt"]),
        ("solve_modes(0)", SW, "absurd analysis settings", "clamped().solve_modes(0)", ["k"]),
        ("solve_buckling(k=0)", SW, "absurd analysis settings",
         "m = clamped()\nm.add_edge_load([2, 5], (-1, 0, 0))\nm.solve_buckling(k=0)", ["k"]),
        ("API resume after g changed", SILENT, "resume after the physics changed",
         RESUME_API.format(change="", model="pendulum(g=(0, 0, -20))"), ["gravity"]),
        ("API resume after E changed", SILENT, "resume after the physics changed",
         RESUME_API.format(change="", model="pendulum(E=2e5)"), ["material"]),
        ("API resume from a truncated checkpoint", CRASH, "truncated checkpoint",
         RESUME_API.format(change="data = open(ck, 'rb').read()\nopen(ck, 'wb').write(data[:len(data) // 2])",
                           model="pendulum()"), ["checkpoint"]),
    ]
    out = [api(name, heading, item, body, must, quick=name in ("Laminate(None)",
                                                                "Ply(angle=1e300)", "k_s with P48 (API)",
                                                                "point force -1e308, solve_static"))
           for name, heading, item, body, must in rows]
    out.append(api("solve_static(linear=True) stresses vs beam theory", SILENT, "linear analyses report stresses "
                   "from the full Green strain", LINEAR_API, expect="ok", quick=True))
    out.append(api("API static solve (control)", HEADINGS[6], "controls",
                   "m = clamped()\nm.add_point_force(2, (0, 0, -1))\nr = m.solve_static(steps=2)\nfinite('e', r.e)",
                   expect="ok"))
    out.append(api("API k_s with P48ps, a 45 deg laminate (control)", HEADINGS[6], "controls",
                   "clamped(ancf.Material(1e9, 0.3, 1000.0, k_s=5 / 6), 'P48ps')\n"
                   "lam = ancf.Laminate([ancf.Ply(ancf.Material(1e9, 0.3, 1000.0), 0.01, 45.0)])\n"
                   "m = clamped(lam)\nm.add_point_force(2, (0, 0, -1))\nfinite('e', m.solve_static().e)", expect="ok"))
    return out


# -- measurements through the command line ----------------------------------------------------------
def _strip_case(frac, n=8):
    """A cantilever strip 1 x 0.1 x 0.01 m, E = 2.1e11, nu = 0, its tip pulled down to L / frac."""
    L, b, H, E = 1.0, 0.1, 0.01, 2.1e11
    P = 3 * E * (b * H ** 3 / 12) * (L / frac) / L ** 3
    return {"title": f"linear cantilever, tip deflection L/{frac}",
            "geometry": {"type": "rectangle", "lx": L, "ly": b, "nx": n, "ny": 1, "thickness": H},
            "material": {"E": E, "nu": 0.0}, "constraints": [{"edge": "x0", "fix": "all"}],
            "loads": [{"type": "edge", "edge": "x1", "force": [0.0, 0.0, -P / b]}],
            "analysis": {"type": "static", "linear": True}, "output": {"plots": False}}, P


def _linear_stresses(frac):
    """result.vtu's S_xx at 0.85 <= x <= 0.95 against 6 M / (b H^2) of beam theory (bottom -1, top +1)."""
    def check(folder):
        import meshio
        import numpy as np
        _, P = _strip_case(frac)
        m = meshio.read(os.path.join(folder, "out", "result.vtu"))
        x = (m.points - m.point_data["displacement"])[:, 0]
        face, S = m.point_data["face"].ravel(), m.point_data["pk2_stress"][:, 0]
        sel = (x >= 0.85) & (x <= 0.95)
        ratio = S[sel] / (6 * P * (1.0 - x[sel]) / (0.1 * 0.01 ** 2))
        bottom, top = ratio[face[sel] == 0], ratio[face[sel] == 1]
        worst = max(np.abs(bottom + 1).max(), np.abs(top - 1).max())
        if worst > 0.1:
            return (f"S_xx near the tip: bottom {bottom.min():+.2f}..{bottom.max():+.2f}, top {top.min():+.2f}.."
                    f"{top.max():+.2f} of 6M/(bH^2) (beam theory -1 / +1)")
        return None
    return check


def measurement_inputs():
    return [Input(f"linear = true, S_xx vs beam theory at L/{frac}", SILENT, "linear analyses report stresses from "
                  "the full Green strain", "static", expect="ok", case=_strip_case(frac)[0],
                  post=_linear_stresses(frac), quick=frac == 350) for frac in (350, 175)]


# -- valid controls ---------------------------------------------------------------------------------
def _example(name, edit):
    with open(os.path.join(EXAMPLES, name), "rb") as fh:
        case = tomllib.load(fh)
    edit(case)
    return case


def control_inputs():
    C = HEADINGS[6]
    out = [Input("valid base case", C, "controls", a, expect="ok", case=base(a), quick=a in ("static", "dynamic"))
           for a in ANALYSES]
    out += [Input("where x < 10 ** -1 (valid)", MISLEAD, "x < 10 ** -1 refused", a, expect="ok",
                  case=_edit(base(a), _where("x < 10 ** -1")), quick=a == "static") for a in ANALYSES]
    out += [Input("valid mechanism", C, "controls", a, expect="ok", case=mechanism(a))
            for a in ("static", "modal", "dynamic")]
    laws = [("P48ps with k_s = 5/6", _element("P48ps", k_s=5 / 6)), ("P48ans", _element("P48ans")),
            ("P48ans-eas", _element("P48ans-eas")),
            ("neo-hooke", _material({"law": "neo-hooke", "E": 1e9, "nu": 0.3, "rho": 1000.0})),
            ("mooney-rivlin", _material({"law": "mooney-rivlin", "c10": 1e6, "c01": 1e5, "kappa": 1e8,
                                         "rho": 1000.0})),
            ("laminate 0/90", _material(laminate(90.0), LAM)),
            ("orthotropic", _material({"law": "orthotropic", "E": [1e9, 5e8, 5e8], "nu": [0.3, 0.3, 0.3],
                                       "G": [4e8, 3e8, 3e8], "rho": 1000.0})),
            ("a region of another material", _region("x > 0.5"))]
    out += [Input(f"valid {label}", C, "controls", "static", expect="ok", case=_edit(base("static"), fn))
            for label, fn in laws]
    out.append(Input("valid Gmsh file", C, "controls", "static", expect="ok",
                     case=_edit(base("static"), _gmsh(msh(GRID, GOOD_QUADS))[0]), files={"mesh.msh": msh(GRID,
                                                                                                         GOOD_QUADS)}))
    small = {
        "curved_cantilever.toml": _set("geometry", nx=4),
        "deploy_panel.toml": _chain(_set("geometry", nx=2), _set("analysis", t_end=0.02), _set("output", every=1)),
        "drop.toml": _chain(_set("geometry", nx=2, ny=1), _set("analysis", t_end=0.01)),
        "figure2_element.toml": _set("analysis", modes=6),
        "figure3_free_plate.toml": _set("geometry", nx=2, ny=2),
        "gmsh_patch.toml": _set("analysis", steps=1),
        "pendulum.toml": _chain(_set("geometry", nx=2, ny=1), _set("analysis", t_end=0.01)),
        "rollup.toml": lambda c: (c["geometry"].update(nx=4), c["analysis"].update(steps=2),
                                  c["loads"][0].update(M=c["loads"][0]["M"] * 0.05)),
        "table1_plate.toml": _set("geometry", nx=2, ny=2),
    }
    for name, edit in small.items():
        case = _example(name, edit)
        files = {"patch.msh": open(os.path.join(EXAMPLES, "patch.msh")).read()} if name == "gmsh_patch.toml" else {}
        out.append(Input(f"examples/{name}, small", C, "controls", case["analysis"]["type"], expect="ok", case=case,
                         files=files, quick=name == "gmsh_patch.toml"))
    return out


def all_inputs():
    inputs = (control_inputs() + measurement_inputs() + sweep() + mechanism_inputs() + resume_inputs()
              + output_inputs() + cli_inputs() + garbage_inputs() + signal_inputs() + api_inputs())
    names = [(i.name, i.analysis) for i in inputs]
    assert len(set(names)) == len(names), [n for n in names if names.count(n) > 1]
    return inputs


# -- running -----------------------------------------------------------------------------------------
def snapshot(folder):
    """{relative path: ("dir",) | ("link", target) | ("file", sha256)} of everything below folder."""
    out = {}
    for dirpath, dirs, files in os.walk(folder):
        for name in dirs + files:
            p = os.path.join(dirpath, name)
            rel = os.path.relpath(p, folder)
            if os.path.islink(p):
                out[rel] = ("link", os.readlink(p))
            elif os.path.isdir(p):
                out[rel] = ("dir",)
            else:
                with open(p, "rb") as fh:
                    out[rel] = ("file", hashlib.sha256(fh.read()).hexdigest())
    return out


def _write(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as fh:
        fh.write(data if isinstance(data, bytes) else data.encode())


def _copy_owned(src, dst, folder):
    shutil.copytree(src, dst, symlinks=True)
    return {os.path.relpath(os.path.join(dp, n), folder) for dp, ds, fs in os.walk(dst) for n in ds + fs} | {
        os.path.relpath(dst, folder)}


def prepare(inp, folder, templates):
    """Write the input's files; return the set of paths (relative) that ancf wrote (the rest is
    the user's)."""
    owned = set()
    _write(os.path.join(folder, "notes.txt"), USER_NOTE)
    if inp.case is not None:
        text = inp.case if isinstance(inp.case, (str, bytes)) else toml_dumps(inp.case)
        _write(os.path.join(folder, "case.toml"), text)
    for name, data in inp.files.items():
        _write(os.path.join(folder, name), data)
    out = os.path.join(folder, "out")
    layout = inp.out if inp.kind in ("run", "signal", "cli") else "none"
    if layout in ("ancf", "notes", "mydata"):
        owned |= _copy_owned(templates["ancf"], out, folder)
    if layout == "notes":
        _write(os.path.join(out, "notes.txt"), USER_NOTE)
    elif layout == "mydata":
        _write(os.path.join(out, "mydata", "raw.csv"), "t,x\n0,1\n")
    elif layout == "holiday":
        _write(os.path.join(out, "holiday.png"), b"\x89PNG\r\n\x1a\n" + os.urandom(64))
        _write(os.path.join(out, "settings.json"), '{"theme": "dark"}\n')
    elif layout.startswith("link-"):
        real = os.path.join(folder, "real")
        if layout == "link-empty":
            os.mkdir(real)
            owned.add("real")
        elif layout in ("link-ancf", "link-notes"):
            owned |= _copy_owned(templates["ancf"], real, folder)
            if layout == "link-notes":
                _write(os.path.join(real, "notes.txt"), USER_NOTE)
        os.symlink("real" if layout != "link-dangling" else "nowhere", out)
    elif layout == "file":
        _write(out, "the user's data file called out\n")
    if inp.checkpoint:
        ck = os.path.join(folder, "out.checkpoint.npz")
        shutil.copy(templates["checkpoint"], ck)
        owned.add("out.checkpoint.npz")
        with open(ck, "rb") as fh:
            data = fh.read()
        if inp.checkpoint == "truncated":
            _write(ck, data[:len(data) // 2])
        elif inp.checkpoint == "empty":
            _write(ck, b"")
    if inp.kind == "api":
        _write(os.path.join(folder, "api.py"), inp.code)
    return owned


def child_env():
    env = dict(os.environ, PYTHONPATH=SRC, ANCF_COMPILE_NOTICE="0", NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1",
               MKL_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MPLBACKEND="Agg")
    env.pop("PYTHONWARNINGS", None)  # the warnings a user sees by default
    env.pop("PYTHONSTARTUP", None)
    return env


def argv_of(inp):
    if inp.kind == "api":
        return [sys.executable, "api.py"]
    if inp.argv is not None:
        return [sys.executable, "-m", "ancf.cli.main", *inp.argv]
    return [sys.executable, "-m", "ancf.cli.main", "run", "case.toml", "--out", "out", "--quiet", *inp.extra]


def execute(inp, folder, timeout):
    """Run the input's process in ``folder``: (exit status or None on timeout, stdout, stderr, seconds)."""
    t0 = time.monotonic()
    proc = subprocess.Popen(argv_of(inp), cwd=folder, env=child_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True, text=True, errors="replace")
    if inp.sig:
        time.sleep(inp.sig[1])
        if proc.poll() is None:
            proc.send_signal(inp.sig[0])
    try:
        out, err = proc.communicate(timeout=timeout)
        rc = proc.returncode
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)  # the group of the process this pass started
        out, err = proc.communicate()
        rc = None
    return rc, out, err, time.monotonic() - t0


def _json_nonfinite(obj, path="$"):
    if isinstance(obj, float) and not math.isfinite(obj):
        return f"{path} = {obj}"
    if isinstance(obj, dict):
        items = obj.items()
    elif isinstance(obj, list):
        items = enumerate(obj)
    else:
        return None
    for k, v in items:
        bad = _json_nonfinite(v, f"{path}.{k}" if isinstance(k, str) else f"{path}[{k}]")
        if bad:
            return bad
    return None


def nonfinite_outputs(folder):
    """The first non-finite number in the results below ``folder`` (JSON, VTU, NPZ), or None."""
    import numpy as np
    for dirpath, _, files in sorted(os.walk(folder)):
        for f in sorted(files):
            p = os.path.join(dirpath, f)
            rel = os.path.relpath(p, os.path.dirname(folder))
            try:
                if f.endswith(".json"):
                    with open(p) as fh:
                        bad = _json_nonfinite(json.loads(fh.read(), parse_constant=float))
                    if bad:
                        return f"{rel}: {bad}"
                elif f.endswith(".vtu"):
                    import meshio
                    m = meshio.read(p)
                    arrays = [("points", m.points), *m.point_data.items(),
                              *((k, v) for k, vs in m.cell_data.items() for v in vs)]
                    for name, a in arrays:
                        a = np.asarray(a)
                        if a.dtype.kind in "fc" and not np.isfinite(a).all():
                            return f"{rel}: {name} has {int((~np.isfinite(a)).sum())} non-finite values"
                elif f.endswith(".npz"):
                    with np.load(p, allow_pickle=False) as z:
                        for k in z.files:
                            a = z[k]
                            if a.dtype.kind in "fc" and not np.isfinite(a).all():
                                return f"{rel}: {k} has {int((~np.isfinite(a)).sum())} non-finite values"
            except Exception as exc:  # an unreadable result is a result that is wrong
                return f"{rel}: unreadable ({type(exc).__name__}: {exc})"
    return None


def _last(err):
    lines = [ln for ln in err.splitlines() if ln.strip()]
    return lines[-1].strip() if lines else ""


def classify(inp, folder, rc, out, err, before, after, owned):
    """(outcome, reason, misleading note) of one run."""
    lines = [ln for ln in err.splitlines() if ln.strip()]
    foreign = [p for p in before if p not in owned and after.get(p) != before[p]]
    if foreign:
        what = "removed" if foreign[0] not in after else "changed"
        return "lost", f"{foreign[0]} {what} (rc {rc}); {_last(err)}", ""
    if rc is None:
        return "crash", f"timeout after {TIMEOUT} s; {_last(err)}", ""
    if rc < 0:
        return "crash", f"killed by {signal.Signals(-rc).name} ({rc}); {_last(err)}", ""
    if "Traceback (most recent call last)" in err:
        return "traceback", f"rc {rc}: {_last(err)}", ""
    if rc == 0:
        target = os.path.realpath(os.path.join(folder, "out"))
        bad = nonfinite_outputs(target) if os.path.isdir(target) else None
        if bad:
            return "silent", f"exit 0 with a non-finite result: {bad}", ""
        marker = next((ln for ln in out.splitlines() if ln.startswith("SILENT:")), None)
        if marker:
            return "silent", marker[len("SILENT:"):].strip(), ""
        if inp.post is not None:
            wrong = inp.post(folder)
            if wrong:
                return "silent", wrong, ""
        stray = sorted(p for p in after if p not in before and ".stage-" in p)
        if stray:
            return "debris", f"exit 0 but left {stray[0]}", ""
        if inp.expect == "ok":
            return "ok", (out.strip().splitlines() or [""])[-1] + (f" [stderr: {lines[-1]}]" if lines else ""), ""
        return "silent", "exit 0: accepted. " + (out.strip().splitlines() or [""])[-1], ""
    want = 128 + inp.sig[0] if inp.sig else 2
    if rc != want:
        return "traceback", f"exit status {rc} (not {want}): {_last(err)}", ""
    if len(lines) != 1:
        return "traceback", f"{len(lines)} stderr lines: {lines[0].strip()} ... {_last(err)}", ""
    if inp.kind == "api":  # files the script writes itself (a checkpoint) are no debris
        after = {p: v for p, v in after.items() if p in before}
    if after != before:
        diff = sorted(p for p in set(before) | set(after) if before.get(p) != after.get(p))
        return "debris", f"{diff[0]} {'left' if diff[0] not in before else 'changed'}; {lines[0]}", ""
    message = lines[0]
    low = message.lower()
    notes = [f"says {n.strip()!r}" for n in NEVER + tuple(inp.never) if n.strip().lower() in low]
    notes += [f"does not name {m!r}" for m in inp.must if m.lower() not in low]
    return "refused", message, "; ".join(notes)


def run_input(index, inp, root, templates):
    folder = os.path.join(root, f"{index:03d}")
    os.mkdir(folder)
    owned = prepare(inp, folder, templates)
    before = snapshot(folder)
    timeout = WARM_TIMEOUT if inp.expect == "ok" else TIMEOUT
    rc, out, err, seconds = execute(inp, folder, timeout)
    after = snapshot(folder)
    outcome, reason, note = classify(inp, folder, rc, out, err, before, after, owned)
    return {"index": index, "name": inp.name, "heading": inp.heading, "item": inp.item, "analysis": inp.analysis,
            "kind": inp.kind, "expected": inp.expect, "outcome": outcome, "reason": reason, "misleading": note,
            "exit_status": rc, "seconds": round(seconds, 2), "stderr_lines": len([ln for ln in err.splitlines()
                                                                                 if ln.strip()]),
            "stderr": err[-4000:]}


def make_templates(root):
    """An output folder written by ancf run (static base) and a dynamic run's checkpoint."""
    t = os.path.join(root, "templates")
    os.makedirs(t)
    for name, case in (("static", base("static")), ("dynamic", checkpointed())):
        d = os.path.join(t, name)
        os.mkdir(d)
        _write(os.path.join(d, "case.toml"), toml_dumps(case))
        rc, out, err, _ = execute(Input("template", "", "", case=case), d, WARM_TIMEOUT)
        if rc != 0:
            sys.exit(f"hostile_pass: the valid {name} template run failed (exit {rc}):\n{err}")
    return {"ancf": os.path.join(t, "static", "out"), "checkpoint": os.path.join(t, "dynamic", "out.checkpoint.npz")}


def shorten(text, n):
    text = " ".join(text.split())
    return text if len(text) <= n else text[:n - 3] + "..."


def report(results):
    lines = [f"{'#':>3}  {'input':<52} {'analysis':<9} {'outcome':<10} message / reason"]
    for r in results:
        flag = "" if r["outcome"] == ("ok" if r["expected"] == "ok" else "refused") else " !"
        mis = f" [misleading: {r['misleading']}]" if r["misleading"] else ""
        lines.append(f"{r['index']:>3}  {shorten(r['name'], 52):<52} {r['analysis']:<9} "
                     f"{r['outcome'] + flag:<10} {shorten(r['reason'], 110)}{mis}")
    tally = {o: sum(r["outcome"] == o for r in results) for o in OUTCOMES}
    lines.append("")
    lines.append(f"{len(results)} inputs: " + ", ".join(f"{o} {n}" for o, n in tally.items()))
    bad = [r for r in results if r["outcome"] != ("ok" if r["expected"] == "ok" else "refused")]
    lines.append(f"not as expected: {len(bad)}; refused with a misleading message: "
                 f"{sum(bool(r['misleading']) for r in results if r['outcome'] == 'refused')}")
    for h in HEADINGS:
        rows = [r for r in bad if r["heading"] == h]
        if rows:
            lines.append(f"\n## {h}")
            for r in rows:
                lines.append(f"- [{r['outcome']}] {r['name']} ({r['analysis']}): {shorten(r['reason'], 200)}")
    return "\n".join(lines), tally


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="a subset of about 40 inputs")
    p.add_argument("--json", metavar="PATH", help="write every result as JSON")
    p.add_argument("--only", metavar="TEXT", help="only inputs whose name, kind, analysis, heading or item contain "
                   "TEXT")
    p.add_argument("--list", action="store_true", help="list the inputs and stop")
    p.add_argument("--keep", action="store_true", help="keep the temporary folder")
    args = p.parse_args(argv)
    inputs = all_inputs()
    if args.quick:
        inputs = [i for i in inputs if i.quick]
    if args.only:
        inputs = [i for i in inputs if args.only.lower() in " | ".join((i.name, i.kind, i.analysis, i.heading,
                                                                         i.item)).lower()]
    if args.list:
        for n, i in enumerate(inputs):
            print(f"{n:3d} {i.heading[:14]:<14} {i.analysis:<9} {i.kind:<6} {i.expect:<7} {i.name}")
        print(f"{len(inputs)} inputs")
        return 0
    root = tempfile.mkdtemp(prefix="ancf-hostile-")
    done = subprocess.run([sys.executable, "-c", "import ancf; print(ancf.__file__)"], env=child_env(),
                          capture_output=True, text=True, cwd=root)
    print(f"ancf from {done.stdout.strip()}; folders in {root}", file=sys.stderr)
    try:
        templates = make_templates(root)
        # the valid controls first: they compile the kernels, with the long timeout
        order = sorted(range(len(inputs)), key=lambda k: inputs[k].expect != "ok")
        results = [None] * len(inputs)
        t0 = time.monotonic()
        for n, k in enumerate(order):
            r = run_input(k, inputs[k], root, templates)
            results[k] = r
            print(f"[{n + 1}/{len(inputs)} {time.monotonic() - t0:5.0f} s] {r['outcome']:<9} {r['seconds']:6.1f} s  "
                  f"{inputs[k].name} ({inputs[k].analysis})", file=sys.stderr, flush=True)
        text, tally = report(results)
        print(text)
        if args.json:
            with open(args.json, "w") as fh:
                json.dump({"tally": tally, "results": results}, fh, indent=1)
    finally:
        if not args.keep:
            shutil.rmtree(root, ignore_errors=True)
        else:
            print(f"kept {root}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
