"""The case-file schema: every key with its type, default, admissible values and meaning.

``validate(data, source)`` checks a parsed TOML document completely before anything runs and
returns it with defaults filled in; the first problem raises :class:`ancf.errors.CaseError`
naming the file, the key and what was expected. ``reference_markdown()`` renders this schema
as the case-file reference of the docs (a test keeps the committed page equal to it).
"""
import math
import tomllib

from ..errors import CaseError

NUMBER, INTEGER, STRING, BOOL, VECTOR3, NAMES, MATRIX, INTLIST = (
    "number", "integer", "string", "boolean", "3 numbers", "list of names", "list of lists of numbers",
    "list of integers")
NUMBER_OR_3, TABLES = "number or 3 numbers", "list of tables"

# section -> list of (key, type, default or REQUIRED, description, choices)
REQUIRED = object()
SECTIONS = {
    "geometry": [
        ("type", STRING, "rectangle", "mesh kind", ("rectangle", "quad_mesh", "gmsh", "cylindrical_panel")),
        ("thickness", NUMBER, REQUIRED, "plate thickness H [m], at least 1e-6 times the plate's size and at most 10 "
         "times its longest element edge", None),
        ("lx", NUMBER, None, "rectangle: length in x [m]", None),
        ("ly", NUMBER, None, "rectangle: length in y [m]", None),
        ("nx", INTEGER, None, "rectangle / cylindrical_panel: elements along x (arc)", None),
        ("ny", INTEGER, None, "rectangle / cylindrical_panel: elements along y (axis)", None),
        ("origin", VECTOR3, [0.0, 0.0, 0.0], "rectangle: position of the corner (x0, y0) [m]", None),
        ("nodes", MATRIX, None, "quad_mesh: node coordinates [[x, y] or [x, y, z], ...] [m]", None),
        ("elements", MATRIX, None, "quad_mesh: 4 node indices per element, counter-clockwise", None),
        ("file", STRING, None, "gmsh: path of a .msh file with quadrilaterals (relative to the case)", None),
        ("radius", NUMBER, None, "cylindrical_panel: radius [m]", None),
        ("angle", NUMBER, None, "cylindrical_panel: opening angle [rad]", None),
        ("length", NUMBER, None, "cylindrical_panel: axial length [m]", None),
        ("normal", VECTOR3, [0.0, 0.0, 1.0], "quad_mesh / gmsh: reference normal; every element is oriented "
         "consistently and each connected piece made to face it", None),
    ],
    "element": [
        ("name", STRING, "P48", "element variant (see `ancf.element_names()`)", "registry"),
        ("order", INTLIST, [4, 4, 2], "Gauss points (n_xi, n_eta, n_zeta) for forces and tangent", None),
    ],
    "material": [  # also the spec of every [materials.NAME] table (docs/materials.md)
        ("law", STRING, "svk", "material law (svk: isotropic St. Venant-Kirchhoff)", ("svk", "orthotropic",
                                                                                   "neo-hooke", "mooney-rivlin",
                                                                                   "laminate")),
        ("E", NUMBER_OR_3, None, "Young's modulus [Pa], in [1e-6, 1e15] (svk, neo-hooke); orthotropic: (E1, E2, E3)",
         None),
        ("nu", NUMBER_OR_3, None, "Poisson's ratio, in (-1, 0.5) (svk, neo-hooke); orthotropic: (nu12, nu13, nu23)",
         None),
        ("G", VECTOR3, None, "orthotropic: shear moduli (G12, G13, G23) [Pa]", None),
        ("c10", NUMBER, None, "mooney-rivlin: c10 [Pa]", None),
        ("c01", NUMBER, None, "mooney-rivlin: c01 [Pa]", None),
        ("kappa", NUMBER, None, "mooney-rivlin: bulk modulus [Pa]", None),
        ("plies", TABLES, None, "laminate: plies bottom to top, {material = NAME of [materials.NAME], "
         "thickness [m], angle [deg] from r_x}", None),
        ("rho", NUMBER, None, "density [kg/m^3], in [0, 1e8], default 0 (> 0 for modal and dynamic analyses; a "
         "laminate takes its plies')", None),
        ("k_s", NUMBER, None, "svk, orthotropic: shear correction factor of the plane-stress law of P48ps, in "
         "(0, 10], default 1 (the other elements use the 3D law and refuse it)", None),
    ],
    "analysis": [
        ("type", STRING, REQUIRED, "what to solve", ("static", "modal", "dynamic", "path", "buckling")),
        ("steps", INTEGER, 1, "static, path: load steps (the first is 1/steps of the target); static: at most "
                              "1e8 (a smaller step lies below Newton's tolerance)", None),
        ("linear", BOOL, False, "static: solve K0 u = F instead of Newton; result.vtu then holds the linearised "
                                 "strain and the stress D_0 E_lin", None),
        ("modes", INTEGER, 10, "modal: number of elastic modes; buckling: number of buckling modes", None),
        ("t_end", NUMBER, None, "dynamic: end time [s], >= 0", None),
        ("dt", NUMBER, None, "dynamic: time step [s], > 0", None),
        ("method", STRING, "generalized-alpha", "dynamic: integrator",
         ("generalized-alpha", "hht", "central-difference", "rk45")),
        ("rho_inf", NUMBER, 1.0, "dynamic: spectral radius of generalized-alpha, in [0, 1]", None),
        ("rayleigh", INTLIST + "/numbers", None, "dynamic: Rayleigh damping (alpha [1/s], beta [s])", None),
        ("initial_spin", VECTOR3, None, "dynamic: initial angular velocity about the plate centre [rad/s]",
         None),
        ("checkpoint_every", INTEGER, None, "dynamic: write a checkpoint every n steps to OUT.checkpoint.npz "
         "beside the output folder (`ancf run CASE --resume` continues from it)", None),
        ("control", STRING, "arc-length", "path: what a step prescribes", ("arc-length", "displacement", "load")),
        ("constraint", STRING, "cylindrical", "path: arc-length constraint", ("cylindrical", "spherical")),
        ("load_factor", NUMBER, None, "path: target load factor (default 1; none under displacement control)",
         None),
        ("displacement", NUMBER, None, "path: target change of the monitored coordinate [m]", None),
        ("at", VECTOR3, None, "path: reference position of the controlled or monitored node (the nearest "
         "node; default the first output point) [m]", None),
        ("coordinate", STRING, "r3", "path: the controlled or monitored coordinate (r1 .. rz3)", None),
        ("max_steps", INTEGER, 200, "path: at most this many steps", None),
    ],
    "output": [
        ("vtk", BOOL, True, "write VTK files (.vtu / .pvd) for ParaView", None),
        ("plots", BOOL, True, "write PNG plots", None),
        ("points", MATRIX, [], "static / dynamic: reference points [[x, y, z], ...] on the plate whose "
         "displacement is reported (and plotted)", None),
        ("every", INTEGER, 10, "dynamic: keep every n-th step (VTK series, history.npz, energies), >= 1", None),
    ],
}
# list sections: [[constraints]], [[loads]], [[regions]]; [materials.NAME] tables as [material]
REGION = [
    ("where", STRING, REQUIRED, "elements whose reference centre satisfies this predicate on x, y, z (as for "
     "[[constraints]]; it must give some element its law)", None),
    ("material", STRING, REQUIRED, "the NAME of a [materials.NAME] table (elements in no region: [material])", None),
]
CONSTRAINT = [
    ("edge", STRING, None, "select the nodes of a bounding-box edge", ("x0", "x1", "y0", "y1")),
    ("nodes", INTLIST, None, "select nodes by index", None),
    ("where", STRING, None, "select nodes by a predicate on x, y, z, e.g. \"x < 1e-9 and y > 0.2\" (numbers, "
     "+ - * / **, comparisons, and/or/not, abs() and sqrt() of one argument; at most 1000 characters)", None),
    ("fix", NAMES, REQUIRED, "coordinate names (r1 .. rz3) or groups (r, rx, ry, rz, all)", None),
    ("value", NUMBER, None, "prescribed value of every named coordinate (default: the initial one)", None),
]
LOAD = [
    ("type", STRING, REQUIRED, "load kind", ("body", "gravity", "pressure", "edge", "point", "end_moment")),
    ("b", VECTOR3, None, "body: force per volume [N/m^3]", None),
    ("g", VECTOR3, [0.0, 0.0, -9.81], "gravity: acceleration [m/s^2]", None),
    ("q", NUMBER, None, "pressure: dead pressure along the reference normal [N/m^2]", None),
    ("edge", STRING, None, "edge / end_moment: the loaded edge", ("x0", "x1", "y0", "y1")),
    ("force", VECTOR3, None, "point: force [N]; edge: force per length [N/m]", None),
    ("node", INTEGER, None, "point: node index", None),
    ("at", VECTOR3, None, "point: reference position on the plate (the nearest node is loaded) [m]", None),
    ("M", NUMBER, None, "end_moment: conservative moment [N m]", None),
    ("axis", VECTOR3, None, "end_moment: moment axis", None),
]


#: (section, key) -> the types (of [geometry], [analysis], [[loads]], or the analysis type for
#: [output]) the key applies to; given for any other type it is an error
APPLIES = {
    ("geometry", "lx"): ("rectangle",), ("geometry", "ly"): ("rectangle",),
    ("geometry", "origin"): ("rectangle",),
    ("geometry", "nx"): ("rectangle", "cylindrical_panel"), ("geometry", "ny"): ("rectangle", "cylindrical_panel"),
    ("geometry", "nodes"): ("quad_mesh",), ("geometry", "elements"): ("quad_mesh",),
    ("geometry", "file"): ("gmsh",), ("geometry", "normal"): ("quad_mesh", "gmsh"),
    ("geometry", "radius"): ("cylindrical_panel",), ("geometry", "angle"): ("cylindrical_panel",),
    ("geometry", "length"): ("cylindrical_panel",),
    ("analysis", "steps"): ("static", "path"), ("analysis", "linear"): ("static",),
    ("analysis", "modes"): ("modal", "buckling"),
    **{("analysis", k): ("path",) for k in ("control", "constraint", "load_factor", "displacement", "at",
                                            "coordinate", "max_steps")},
    **{("analysis", k): ("dynamic",) for k in ("t_end", "dt", "method", "rho_inf", "rayleigh", "initial_spin",
                                               "checkpoint_every")},
    ("output", "every"): ("dynamic",), ("output", "points"): ("static", "dynamic", "path"),
    ("loads", "b"): ("body",), ("loads", "g"): ("gravity",), ("loads", "q"): ("pressure",),
    ("loads", "edge"): ("edge", "end_moment"), ("loads", "force"): ("point", "edge"),
    ("loads", "node"): ("point",), ("loads", "at"): ("point",), ("loads", "M"): ("end_moment",),
    ("loads", "axis"): ("end_moment",),
    **{("material", k): ("svk", "orthotropic", "neo-hooke") for k in ("E", "nu")},
    ("material", "G"): ("orthotropic",), ("material", "plies"): ("laminate",),
    **{("material", k): ("mooney-rivlin",) for k in ("c10", "c01", "kappa")},
    ("material", "k_s"): ("svk", "orthotropic"),
}


def _nonfinite(v):
    if isinstance(v, float):
        return not math.isfinite(v)
    if isinstance(v, list):
        return any(_nonfinite(x) for x in v)
    return False


def _type_ok(kind, v):
    num = isinstance(v, (int, float)) and not isinstance(v, bool)
    if kind == NUMBER:
        return num and math.isfinite(v)
    if kind == INTEGER:
        return isinstance(v, int) and not isinstance(v, bool)
    if kind == STRING:
        return isinstance(v, str)
    if kind == BOOL:
        return isinstance(v, bool)
    if kind == VECTOR3:
        return isinstance(v, list) and len(v) == 3 and all(_type_ok(NUMBER, x) for x in v)
    if kind == NAMES:
        return (isinstance(v, str) or (isinstance(v, list) and v and all(isinstance(x, str) for x in v)))
    if kind == NUMBER_OR_3:
        return _type_ok(NUMBER, v) or _type_ok(VECTOR3, v)
    if kind == TABLES:
        return isinstance(v, list) and all(isinstance(x, dict) for x in v)
    if kind == MATRIX:
        return isinstance(v, list) and all(isinstance(r, list) and all(_type_ok(NUMBER, x) for x in r) for r in v)
    if kind.startswith(INTLIST):
        elem = NUMBER if kind.endswith("numbers") else INTEGER
        return isinstance(v, list) and all(_type_ok(elem, x) for x in v)
    raise AssertionError(kind)


class _Checker:
    def __init__(self, source):
        self.source = source

    def fail(self, where, message):
        raise CaseError(f"{self.source}: {where}: {message}")

    def table(self, data, spec, where):
        """The keys of ``spec`` from ``data`` with defaults filled in; ``out["_given"]`` lists
        the keys the file gave."""
        if not isinstance(data, dict):
            self.fail(where, "expected a table of keys")
        known = {k for k, *_ in spec}
        for key in data:
            if key not in known:
                self.fail(where, f"unknown key {key!r}; expected one of {', '.join(sorted(known))}")
        out = {}
        for key, kind, default, _, choices in spec:
            if key not in data:
                if default is REQUIRED:
                    self.fail(where, f"missing key {key!r} ({kind})")
                out[key] = default
                continue
            v = data[key]
            if not _type_ok(kind, v):
                self.fail(f"{where} {key} = {v!r}", "must be finite" if _nonfinite(v) else f"expected {kind}")
            if choices == "registry":
                from ..elements import element_names
                choices = tuple(element_names())
            if choices and v not in choices:
                self.fail(f"{where} {key} = {v!r}", f"expected one of {', '.join(choices)}")
            out[key] = v
        out["_given"] = [k for k, *_ in spec if k in data]
        return out

    def applies(self, table, section, kind, where, what="type"):
        """Fail for a key the file gave that does not apply to ``kind``."""
        for key in table["_given"]:
            allowed = APPLIES.get((section, key))
            if allowed is not None and kind not in allowed:
                self.fail(f"{where} {key}", f"does not apply to {what} = {kind!r} (only to {', '.join(allowed)}); "
                          "remove it")

    def positive(self, table, key, where, strict=True):
        v = table[key]
        if v is None:
            return
        if (strict and not v > 0) or (not strict and v < 0):
            self.fail(f"{where} {key} = {v!r}", f"must be {'>' if strict else '>='} 0")


def validate(data, source="<case>"):
    """Check a parsed case document; returns it normalised (defaults filled in)."""
    c = _Checker(source)
    if not isinstance(data, dict):
        c.fail("document", "expected TOML tables")
    from ..multibody.case import SECTIONS as MULTIBODY, validate_multibody
    known = set(SECTIONS) | {"constraints", "loads", "title", "materials", "regions"} | set(MULTIBODY)
    for key in data:
        if key not in known:
            c.fail(f"[{key}]", f"unknown section; expected {', '.join(sorted(known))}")
    for sec in ("geometry", "material", "analysis"):
        if sec not in data:
            c.fail(f"[{sec}]", "missing section")
    case = {"title": data.get("title", "")}
    if not isinstance(case["title"], str):
        c.fail("title", "expected a string")
    for sec, spec in SECTIONS.items():
        case[sec] = c.table(data.get(sec, {}), spec, f"[{sec}]")
    c.applies(case["geometry"], "geometry", case["geometry"]["type"], "[geometry]")
    c.applies(case["analysis"], "analysis", case["analysis"]["type"], "[analysis]")
    c.applies(case["output"], "output", case["analysis"]["type"], "[output]", what="[analysis] type")
    _check_output(c, case["output"])
    _check_geometry(c, case["geometry"])
    _check_materials(c, case, data)
    _check_analysis(c, case["analysis"], case["material"])
    el = case["element"]
    if len(el["order"]) != 3 or min(el["order"]) < 1:
        c.fail(f"[element] order = {el['order']!r}", "expected three positive integers")
    case["constraints"] = []
    raw = data.get("constraints", [])
    if not isinstance(raw, list):
        c.fail("[[constraints]]", "expected an array of tables")
    for i, item in enumerate(raw):
        where = f"[[constraints]] #{i + 1}"
        con = c.table(item, CONSTRAINT, where)
        chosen = [k for k in ("edge", "nodes", "where") if con[k] is not None]
        if len(chosen) != 1:
            c.fail(where, "give exactly one node selection: edge, nodes or where")
        if con["where"] is not None:
            from .predicate import compile_predicate
            try:
                compile_predicate(con["where"])
            except ValueError as exc:
                c.fail(f"{where} where = {con['where']!r}", str(exc))
        from ..constraints import coordinate_offsets
        try:
            coordinate_offsets(con["fix"])
        except ValueError as exc:
            c.fail(f"{where} fix = {con['fix']!r}", str(exc))
        case["constraints"].append(con)
    case["loads"] = []
    raw = data.get("loads", [])
    if not isinstance(raw, list):
        c.fail("[[loads]]", "expected an array of tables")
    for i, item in enumerate(raw):
        where = f"[[loads]] #{i + 1}"
        load = c.table(item, LOAD, where)
        c.applies(load, "loads", load["type"], where)
        need = {"body": ["b"], "gravity": [], "pressure": ["q"], "edge": ["edge", "force"],
                "point": ["force"], "end_moment": ["edge", "M", "axis"]}[load["type"]]
        for key in need:
            if load[key] is None:
                c.fail(where, f"type = {load['type']!r} needs key {key!r}")
        if load["type"] == "point" and (load["node"] is None) == (load["at"] is None):
            c.fail(where, "type = 'point' needs exactly one of 'node' or 'at'")
        if load["type"] == "gravity" and case["material"]["rho"] <= 0:
            c.fail(where, "gravity needs [material] rho > 0")
        case["loads"].append(load)
    case.update(validate_multibody(data, source))  # [[bodies]], [[joints]], [[springs]]
    if case["analysis"]["type"] in ("static", "path", "buckling") and not case["loads"] and not any(
            con["value"] is not None for con in case["constraints"]):
        c.fail("[[loads]]", f"a {case['analysis']['type']} analysis needs at least one load or prescribed value")
    return case


def _check_output(c, o):
    if o["every"] < 1:
        c.fail(f"[output] every = {o['every']}", "must be >= 1 (1 writes every step)")
    for i, p in enumerate(o["points"]):
        if len(p) != 3:
            c.fail(f"[output] points[{i}] = {p!r}", "expected [x, y, z]")


def _check_geometry(c, g):
    c.positive(g, "thickness", "[geometry]")
    need = {"rectangle": ("lx", "ly", "nx", "ny"), "quad_mesh": ("nodes", "elements"), "gmsh": ("file",),
            "cylindrical_panel": ("radius", "angle", "length", "nx", "ny")}[g["type"]]
    for key in need:
        if g[key] is None:
            c.fail("[geometry]", f"type = {g['type']!r} needs key {key!r}")
    for key in ("lx", "ly", "radius", "angle", "length"):
        c.positive(g, key, "[geometry]")
    for key in ("nx", "ny"):
        if g[key] is not None and g[key] < 1:
            c.fail(f"[geometry] {key} = {g[key]}", "the mesh needs at least one element in each direction "
                   "(an empty mesh has nothing to solve)")
    if g["type"] == "quad_mesh":
        if not g["elements"]:
            c.fail("[geometry] elements", "empty mesh: give at least one element")
        if any(len(r) not in (2, 3) for r in g["nodes"]):
            c.fail("[geometry] nodes", "each node needs 2 or 3 coordinates")
        n = len(g["nodes"])
        for i, row in enumerate(g["elements"]):
            if len(row) != 4 or any(int(x) != x or not 0 <= x < n for x in row):
                c.fail(f"[geometry] elements[{i}] = {row!r}", f"expected 4 node indices in 0..{n - 1}")


def _check_materials(c, case, data):
    """[material], the named [materials.NAME] tables and [[regions]]; every law is built once
    here (errors name the table and key); an unset [material] rho becomes the law's density."""
    from ..errors import MaterialError
    from ..materials import law_from_table
    named = data.get("materials", {})
    if not isinstance(named, dict):
        c.fail("[materials]", "expected tables [materials.NAME]")
    case["materials"] = {k: c.table(v, SECTIONS["material"], f"[materials.{k}]") for k, v in named.items()}
    for where, t in [("[material]", case["material"])] + [(f"[materials.{k}]", t) for k, t in case["materials"].items()]:
        c.applies(t, "material", t["law"], where, what="law")
    raw = data.get("regions", [])
    if not isinstance(raw, list):
        c.fail("[[regions]]", "expected an array of tables")
    case["regions"] = [c.table(r, REGION, f"[[regions]] #{i + 1}") for i, r in enumerate(raw)]
    from .predicate import compile_predicate
    for i, r in enumerate(case["regions"]):
        if r["material"] not in case["materials"]:
            c.fail(f"[[regions]] #{i + 1} material = {r['material']!r}", "no such [materials.NAME] table")
        try:
            compile_predicate(r["where"])
        except ValueError as exc:
            c.fail(f"[[regions]] #{i + 1} where = {r['where']!r}", str(exc))
    used = [("[material]", case["material"])] + [(f"[materials.{r['material']}]", case["materials"][r["material"]])
                                                 for r in case["regions"]]
    for where, t in used:
        try:
            rho = law_from_table(t, case["materials"], where).rho
        except MaterialError as exc:
            c.fail(where, str(exc))
        if t is case["material"] and t["rho"] is None:
            t["rho"] = rho  # 0, or a laminate's mean ply density
    _check_shear_factor(c, case, used)


def _check_shear_factor(c, case, used):
    """Refuse k_s in a material table (or a ply's) that an element without a plane-stress law uses."""
    from ..elements import get_element
    name = case["element"]["name"]
    if get_element(name).uses_k_s():
        return
    seen, todo = set(), list(used)
    while todo:
        where, t = todo.pop(0)
        if where in seen:
            continue
        seen.add(where)
        if "k_s" in t["_given"]:
            c.fail(f"{where} k_s", f"element {name} uses the full 3D law, which has no shear correction factor "
                   "(only the plane-stress law of P48ps uses k_s); remove it or use element P48ps")
        for p in t["plies"] or []:
            if isinstance(p, dict) and p.get("material") in case["materials"]:
                todo.append((f"[materials.{p['material']}]", case["materials"][p["material"]]))


def _check_analysis(c, a, m):
    if a["type"] in ("path", "buckling"):
        return _check_stability(c, a)
    if a["type"] == "static":
        if a["steps"] < 1:
            c.fail(f"[analysis] steps = {a['steps']}", "must be >= 1")
    elif a["type"] == "modal":
        if a["modes"] < 1:
            c.fail(f"[analysis] modes = {a['modes']}", "must be >= 1")
        if m["rho"] <= 0:
            c.fail("[material] rho", "a modal analysis needs rho > 0")
    else:
        for key in ("t_end", "dt"):
            if a[key] is None:
                c.fail("[analysis]", f"type = 'dynamic' needs key {key!r}")
        c.positive(a, "dt", "[analysis]")
        c.positive(a, "t_end", "[analysis]", strict=False)
        if not 0 <= a["rho_inf"] <= 1:
            c.fail(f"[analysis] rho_inf = {a['rho_inf']}", "must lie in [0, 1]")
        if "rho_inf" in a["_given"] and a["method"] not in ("generalized-alpha", "hht"):
            c.fail("[analysis] rho_inf", f"does not apply to method = {a['method']!r} (only to generalized-alpha, "
                   "hht); remove it")
        if a["method"] == "hht" and a["rho_inf"] < 0.5:
            c.fail(f"[analysis] rho_inf = {a['rho_inf']}", "HHT needs rho_inf in [0.5, 1]")
        if a["checkpoint_every"] is not None and a["checkpoint_every"] < 1:
            c.fail(f"[analysis] checkpoint_every = {a['checkpoint_every']}", "must be >= 1 (steps)")
        if a["rayleigh"] is not None and (len(a["rayleigh"]) != 2 or min(a["rayleigh"]) < 0):
            c.fail(f"[analysis] rayleigh = {a['rayleigh']!r}", "expected two numbers >= 0 (alpha, beta)")
        if m["rho"] <= 0:
            c.fail("[material] rho", "a dynamic analysis needs rho > 0")


def _check_stability(c, a):
    """[analysis] of type path or buckling."""
    for key in ("steps", "modes", "max_steps"):
        if a[key] < 1:
            c.fail(f"[analysis] {key} = {a[key]}", "must be >= 1")
    if a["type"] == "buckling":
        return
    if a["steps"] > a["max_steps"]:
        c.fail(f"[analysis] steps = {a['steps']}", f"more than max_steps = {a['max_steps']}: no step is larger than "
               "1/steps of the target, so the path could not reach it")
    from ..constraints import NAMES
    if a["coordinate"] not in NAMES:
        c.fail(f"[analysis] coordinate = {a['coordinate']!r}", f"expected one of {' '.join(NAMES)}")
    for key in ("load_factor", "displacement"):
        if a[key] == 0:
            c.fail(f"[analysis] {key} = 0", "a target must be non-zero")
    if a["control"] == "displacement" and a["displacement"] is None:
        c.fail("[analysis]", "control = 'displacement' needs key 'displacement' (the target) and 'at'")


def load_case(path):
    """Read and validate a case file (UTF-8, a byte-order mark allowed); CaseError names the
    file, the key and the expectation."""
    path = str(path)
    try:
        with open(path, "rb") as fh:
            raw = fh.read()
    except FileNotFoundError:
        raise CaseError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise CaseError(f"{path}: is a folder; give a case file (.toml)") from None
    except OSError as exc:
        raise CaseError(f"{path}: cannot read it ({exc.strerror})") from None
    if raw.startswith(b"\xef\xbb\xbf"):
        raw = raw[3:]
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise CaseError(f"{path}: not UTF-8 text (byte 0x{raw[exc.start]:02x} on line {line}); "
                        "save the file as UTF-8") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{path}: not valid TOML ({exc})") from None
    case = validate(data, path)
    case["_path"] = path
    return case


def reference_markdown():
    """The case-file reference, generated from this schema."""
    lines = ["# Case-file reference", "",
             "Generated from `ancf.case.schema`; `tests/test_docs.py` keeps this page equal to it.", "",
             "A case file is TOML (UTF-8, a byte-order mark allowed) with the tables below; `[[constraints]]` and "
             "`[[loads]]` may repeat. A key marked for some types only (\"rectangle: ...\", \"dynamic: ...\", "
             "\"point: ...\") is an error for any other type; numbers must be finite.",
             "Named materials `[materials.NAME]` (for laminate plies and `[[regions]]`) take the keys of "
             "`[material]` (docs/materials.md).", ""]

    def table(title, spec):
        lines.extend([f"## {title}", "", "| key | type | default | meaning |", "|---|---|---|---|"])
        for key, kind, default, doc, choices in spec:
            d = "required" if default is REQUIRED else ("" if default is None else f"`{default!r}`")
            extra = ""
            if choices == "registry":
                extra = " (a registered element variant)"
            elif choices:
                extra = " (" + ", ".join(f"`{x}`" for x in choices) + ")"
            lines.append(f"| `{key}` | {kind} | {d} | {doc}{extra} |")
        lines.append("")

    for sec, spec in SECTIONS.items():
        table(f"[{sec}]", spec)
    table("[[constraints]]", CONSTRAINT)
    table("[[loads]]", LOAD)
    table("[[regions]]", REGION)
    from ..multibody.case import SPECS, reference_notes
    lines.extend(reference_notes())
    for sec, spec in SPECS.items():
        table(f"[[{sec}]]", spec)
    return "\n".join(lines)
