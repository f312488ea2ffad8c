"""Case-file sections of mechanisms: ``[[bodies]]``, ``[[joints]]`` (with their drivers) and
``[[springs]]``; validated with the rest of the case (``validate_multibody``), built onto the
model after the loads (``build_multibody``), reported in result.json and VTK
(``multibody_summary``).

A joint or spring side (``a``, ``b``) is ``"ground"``, the ``name`` of a body, a plate node
index, or ``{at = [x, y, z]}`` (the plate node nearest to that reference position). Drivers
are expressions of the time ``t`` ("0.5 * pi * (1 - cos(pi * t / 2)) / 2", with sin cos tan
exp log sqrt abs tanh atan of one argument, min max of two or more, pi, + - * / **, comparisons
and "a if t < 1 else b"), checked before a case runs at t = 0 and, for a dynamic analysis, at 33
instants up to t_end. A side ``{at = [x, y, z]}`` must lie within half an element diagonal of its
node.
"""
import ast
import math

import numpy as np

from ..case.schema import REQUIRED as _REQ
from ..errors import AncfError, CaseError

SECTIONS = ("bodies", "joints", "springs")
_NUM, _VEC, _TEXT = "number", "3 numbers", "string"
BODY = [
    ("name", _TEXT, _REQ, "the body's name (joints and springs refer to it)", None),
    ("mass", _NUM, _REQ, "mass [kg], > 0", None),
    ("inertia", "3 numbers or 3 x 3", _REQ, "inertia about the centre of mass in the body frame [kg m^2]", None),
    ("position", _VEC, _REQ, "centre of mass [m]", None),
    ("orientation", "3 x 3", None, "rotation matrix, columns the body axes (default the global axes)", None),
    ("velocity", _VEC, None, "initial velocity [m/s]", None),
    ("angular_velocity", _VEC, None, "initial angular velocity [rad/s]", None),
    ("size", _VEC, None, "edge lengths of the box drawn in VTK [m] (default: the box of the same inertia)", None),
    ("force", _VEC, None, "a constant force at the centre of mass [N]", None),
    ("torque", _VEC, None, "a constant torque [N m]", None),
]
JOINT = [
    ("kind", _TEXT, _REQ, "joint kind", ("fixed", "spherical", "revolute", "prismatic", "cylindrical", "universal")),
    ("a", "side", _REQ, "side a: \"ground\", a body name, a node index or {at = [x, y, z]}", None),
    ("b", "side", _REQ, "side b (as a)", None),
    ("point", _VEC, None, "joint point [m] (default the plate node's position, else b's centre of mass)", None),
    ("axis", "3 numbers or 2 x 3", None, "hinge / slide axis; universal: [[axis on a], [axis on b]]", None),
    ("name", _TEXT, None, "a label for the results", None),
    ("angle", "expression of t", None, "driver: prescribed angle [rad] (revolute, cylindrical)", None),
    ("angular_velocity", "expression of t", None, "driver: prescribed angular velocity [rad/s]", None),
    ("translation", "expression of t", None, "driver: prescribed translation [m] (prismatic, cylindrical)", None),
]
SPRING = [
    ("kind", _TEXT, _REQ, "spring kind", ("translational", "rotational")),
    ("a", "side", _REQ, "side a (as for joints)", None),
    ("b", "side", _REQ, "side b", None),
    ("stiffness", _NUM, _REQ, "k [N/m] or [N m/rad], >= 0", None),
    ("damping", _NUM, 0.0, "c [N s/m] or [N m s/rad], >= 0", None),
    ("point_a", _VEC, None, "translational: point on a [m] (default its node / centre of mass)", None),
    ("point_b", _VEC, None, "translational: point on b [m]", None),
    ("length", _NUM, None, "translational: rest length [m] (default the initial distance)", None),
    ("axis", _VEC, None, "rotational: the axis it twists about", None),
    ("angle", _NUM, 0.0, "rotational: rest angle [rad]", None),
    ("name", _TEXT, None, "a label", None),
]
SPECS = {"bodies": BODY, "joints": JOINT, "springs": SPRING}

_FUNCS = {"sin": math.sin, "cos": math.cos, "tan": math.tan, "exp": math.exp, "log": math.log, "sqrt": math.sqrt,
          "abs": abs, "tanh": math.tanh, "atan": math.atan, "min": min, "max": max}
#: the number of arguments of each function: one, or (at least 2, any) for min and max
_ARITY = {**{k: 1 for k in _FUNCS}, "min": (2, None), "max": (2, None)}
_CONSTS = {"pi": math.pi}
_OPS = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b, ast.Mult: lambda a, b: a * b,
        ast.Div: lambda a, b: a / b, ast.Pow: lambda a, b: a ** b}
_CMP = {ast.Lt: lambda a, b: a < b, ast.LtE: lambda a, b: a <= b, ast.Gt: lambda a, b: a > b,
        ast.GtE: lambda a, b: a >= b}
#: the syntax an expression of t may use
_NODES = (ast.Expression, ast.Constant, ast.Name, ast.Load, ast.UnaryOp, ast.USub, ast.UAdd, ast.BinOp, ast.Call,
          ast.Compare, ast.IfExp, *_OPS, *_CMP)


def compile_time_function(text):
    """A function f(t) from an expression of t (see the module docstring; each function with its
    number of arguments); InputError (a ValueError) for anything else. f raises InputError
    naming the time t [s] where it cannot be evaluated (the logarithm of a negative number, a
    complex power) or is not finite."""
    from ..case.predicate import check_call, parse_expression
    from ..errors import InputError
    tree = parse_expression(str(text))
    called = {id(n.func) for n in ast.walk(tree) if isinstance(n, ast.Call)}
    for n in ast.walk(tree):
        if isinstance(n, ast.Call):
            if not (isinstance(n.func, ast.Name) and n.func.id in _FUNCS):
                raise InputError(f"only the functions {', '.join(_FUNCS)} may be called")
            check_call(n, _ARITY[n.func.id])
        elif isinstance(n, ast.Name) and id(n) not in called and n.id not in ("t", *_CONSTS):
            raise InputError(f"unknown name {n.id!r} (the time is t)" if n.id not in _FUNCS
                             else f"{n.id} is a function: call it as {n.id}(...)")
        elif not isinstance(n, _NODES) or (isinstance(n, ast.Compare) and len(n.ops) != 1):
            raise InputError(f"{type(n).__name__} is not allowed in an expression of t"
                             + (" (compare two values: write a < t and t < b)" if isinstance(n, ast.Compare) else ""))
        elif isinstance(n, ast.Constant) and (isinstance(n.value, bool) or not isinstance(n.value, (int, float))):
            raise InputError(f"{n.value!r}: only numbers are allowed as constants")

    def ev(n, t):
        if isinstance(n, ast.Expression):
            return ev(n.body, t)
        if isinstance(n, ast.Constant) and isinstance(n.value, (int, float)) and not isinstance(n.value, bool):
            return float(n.value)
        if isinstance(n, ast.Name):
            if n.id == "t":
                return t
            if n.id in _CONSTS:
                return _CONSTS[n.id]
            raise InputError(f"unknown name {n.id!r} (the time is t)")
        if isinstance(n, ast.UnaryOp) and isinstance(n.op, (ast.USub, ast.UAdd)):
            v = ev(n.operand, t)
            return -v if isinstance(n.op, ast.USub) else v
        if isinstance(n, ast.BinOp) and type(n.op) in _OPS:
            return _OPS[type(n.op)](ev(n.left, t), ev(n.right, t))
        if isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id in _FUNCS and not n.keywords:
            return _FUNCS[n.func.id](*[ev(a, t) for a in n.args])
        if isinstance(n, ast.Compare) and len(n.ops) == 1 and type(n.ops[0]) in _CMP:
            return _CMP[type(n.ops[0])](ev(n.left, t), ev(n.comparators[0], t))
        if isinstance(n, ast.IfExp):
            return ev(n.body, t) if ev(n.test, t) else ev(n.orelse, t)
        raise InputError(f"{type(n).__name__} is not allowed in an expression of t")

    def f(t):
        try:
            v = ev(tree, float(t))
            if isinstance(v, complex):
                raise ValueError("a complex number")
            v = float(v)
        except InputError:
            raise
        except (ValueError, ArithmeticError, TypeError) as exc:
            raise InputError(f"cannot be evaluated at t = {float(t):g} s ({exc})") from None
        if not math.isfinite(v):
            raise InputError(f"is {v} at t = {float(t):g} s (not finite)")
        return v

    f(0.0)  # checks the names and operations once
    return f


def _is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _is_matrix(v, rows):
    return isinstance(v, list) and len(v) == rows and all(
        isinstance(r, list) and len(r) == 3 and all(_is_number(x) for x in r) for r in v)


def _check_value(kind, v):
    if kind == _NUM:
        return _is_number(v)
    if kind == _TEXT:
        return isinstance(v, str)
    if kind == _VEC:
        return isinstance(v, list) and len(v) == 3 and all(_is_number(x) for x in v)
    if kind == "3 x 3":
        return _is_matrix(v, 3)
    if kind == "3 numbers or 3 x 3":
        return _check_value(_VEC, v) or _is_matrix(v, 3)
    if kind == "3 numbers or 2 x 3":
        return _check_value(_VEC, v) or _is_matrix(v, 2)
    if kind == "side":
        return (isinstance(v, str) or (isinstance(v, int) and not isinstance(v, bool))
                or (isinstance(v, dict) and set(v) == {"at"} and _check_value(_VEC, v["at"])))
    if kind == "expression of t":
        return isinstance(v, str) or _is_number(v)
    raise AssertionError(kind)


def validate_multibody(data, source):
    """The validated ``[[bodies]]``, ``[[joints]]``, ``[[springs]]`` of a parsed case (lists of
    tables with defaults), or CaseError naming the file, the table and the key."""
    out = {}
    for sec, spec in SPECS.items():
        raw = data.get(sec, [])
        if not isinstance(raw, list):
            raise CaseError(f"{source}: [[{sec}]]: expected an array of tables")
        items = []
        for i, item in enumerate(raw):
            where = f"{source}: [[{sec}]] #{i + 1}"
            if not isinstance(item, dict):
                raise CaseError(f"{where}: expected a table of keys")
            known = {k for k, *_ in spec}
            for key in item:
                if key not in known:
                    raise CaseError(f"{where}: unknown key {key!r}; expected one of {', '.join(sorted(known))}")
            table = {}
            for key, kind, default, _, choices in spec:
                if key not in item:
                    if default is _REQ:
                        raise CaseError(f"{where}: missing key {key!r} ({kind})")
                    table[key] = default
                    continue
                v = item[key]
                if not _check_value(kind, v):
                    raise CaseError(f"{where} {key} = {v!r}: expected {kind}")
                if choices and v not in choices:
                    raise CaseError(f"{where} {key} = {v!r}: expected one of {', '.join(choices)}")
                if kind == "expression of t" and isinstance(v, str):
                    try:
                        compile_time_function(v)
                    except ValueError as exc:
                        raise CaseError(f"{where} {key} = {v!r}: {exc}") from None
                table[key] = v
            items.append(table)
        out[sec] = items
    names = [b["name"] for b in out["bodies"]]
    if len(set(names)) != len(names):
        raise CaseError(f"{source}: [[bodies]]: body names must be unique, got {names}")
    for sec in ("joints", "springs"):
        for i, item in enumerate(out[sec]):
            for side in ("a", "b"):
                v = item[side]
                if isinstance(v, str) and v != "ground" and v not in names:
                    raise CaseError(f"{source}: [[{sec}]] #{i + 1} {side} = {v!r}: no body of that name (bodies: "
                                    f"{', '.join(names) or 'none'}; or \"ground\", a node index, {{at = [x, y, z]}})")
            if sec == "joints":
                drivers = [k for k in ("angle", "angular_velocity", "translation") if item[k] is not None]
                if len(drivers) > 1:
                    raise CaseError(f"{source}: [[joints]] #{i + 1}: give at most one driver, got {drivers}")
    return out


def _side(model, bodies, v, what):
    from .bodies import GROUND
    if isinstance(v, dict):
        return model.mesh.node_at(v["at"], f"{what} = {{at = {list(v['at'])}}}")
    if isinstance(v, str):
        return GROUND if v == "ground" else bodies[v]
    return int(v)


def driver_times(analysis):
    """The times [s] at which a case's drivers are checked before it runs: t = 0 (static,
    modal, path, buckling), or 33 instants over [0, t_end] of a dynamic analysis."""
    if analysis.get("type") == "dynamic" and analysis.get("t_end"):
        return np.linspace(0.0, analysis["t_end"], 33)
    return np.zeros(1)


def build_multibody(model, case, source="<case>"):
    """Add the case's bodies, joints (and drivers) and springs to ``model``; CaseError names
    the table on failure. Drivers are evaluated, with their derivatives, at
    :func:`driver_times` first, so a driver that fails at some time is refused before the run."""
    from .bodies import RigidBody
    bodies = {}
    for i, b in enumerate(case.get("bodies", [])):
        try:
            body = RigidBody(b["mass"], b["inertia"], b["position"], b["orientation"] and np.array(b["orientation"]),
                             velocity=b["velocity"], angular_velocity=b["angular_velocity"], size=b["size"],
                             name=b["name"])
            if b["force"] is not None:
                body.add_force(b["force"])
            if b["torque"] is not None:
                body.add_torque(b["torque"])
            bodies[b["name"]] = model.add_body(body)
        except (AncfError, ValueError) as exc:
            raise CaseError(f"{source}: [[bodies]] #{i + 1} ({b['name']!r}): {exc}") from None
    times = driver_times(case.get("analysis", {}))
    for i, j in enumerate(case.get("joints", [])):
        where = f"{source}: [[joints]] #{i + 1} ({j['kind']}{'' if j['name'] is None else ', ' + repr(j['name'])})"
        try:
            joint = model.add_joint(j["kind"], _side(model, bodies, j["a"], "a"), _side(model, bodies, j["b"], "b"),
                                    j["point"], j["axis"], j["name"])
            for key in ("angle", "angular_velocity", "translation"):
                if j[key] is not None:
                    f = compile_time_function(j[key])
                    model.add_driver(joint, **{key: f})
                    joint.driver.label = f"{where} {key} = {j[key]!r}"
        except (AncfError, ValueError) as exc:
            raise CaseError(f"{where}: {exc}") from None
        if joint.driver is not None:
            try:
                joint.driver.check(times)
            except AncfError as exc:
                raise CaseError(str(exc)) from None
    for i, s in enumerate(case.get("springs", [])):
        try:
            model.add_spring(s["kind"], _side(model, bodies, s["a"], "a"), _side(model, bodies, s["b"], "b"),
                             s["stiffness"], s["damping"], s["point_a"], s["point_b"], s["length"], s["axis"],
                             s["angle"], s["name"])
        except (AncfError, ValueError) as exc:
            raise CaseError(f"{source}: [[springs]] #{i + 1} ({s['kind']}): {exc}") from None


def multibody_summary(result, stage=None, every=1):
    """Bodies and joint reactions of a static result or a time history (its last state) for
    result.json; with ``stage``, static states also get the bodies' VTK (a time history's
    ``to_vtk`` writes them with the plate)."""
    import os

    mech = result.mechanism
    q = result.e if result.e.ndim == 1 else result.e[-1]
    lam = result.lam if result.lam.ndim == 1 else result.lam[-1]
    t = getattr(result, "time", None)
    t = float(result.t[-1]) if t is None else t
    reactions = mech.reactions(q, lam, t)
    out = {"bodies": [{"name": b.name, "position": mech.body_coordinates(b, q)[:3].tolist(),
                       "orientation": mech.body_coordinates(b, q)[3:].reshape(3, 3).T.tolist()} for b in mech.bodies],
           "joints": [{"name": j.name, "kind": j.kind, "reaction_force": reactions[j][0].tolist(),
                       "reaction_torque": reactions[j][1].tolist()} for j in mech.joints]}
    res = result.constraint_residual
    out["constraint_residual"] = float(np.max(res)) if np.size(res) else 0.0
    if hasattr(result, "velocity_residual") and np.size(result.velocity_residual):
        out["velocity_residual"] = float(np.max(result.velocity_residual))
    if stage is not None and result.e.ndim == 1:
        from ..io.vtk_bodies import write_mechanism_series
        write_mechanism_series(mech, os.path.join(stage, "vtk"), "mechanism", [t], [q], [lam],
                               linear=getattr(result, "linear", False))
    return out


def reference_notes():
    """Lines of the case-file reference that introduce the mechanism sections."""
    return ["## Mechanisms: [[bodies]], [[joints]], [[springs]]", "",
            "Rigid bodies, joints with their drivers, and spring-dampers (docs/multibody.md). A side `a` / `b` is "
            '`"ground"`, a body `name`, a plate node index or `{at = [x, y, z]}` (the nearest node, which must lie '
            "within half the largest diagonal of its elements); drivers are expressions of `t` (sin cos tan exp log "
            "sqrt abs tanh atan of one argument, min max of two or more, pi, comparisons, `a if t < 1 else b`), "
            "evaluated before the run at t = 0 and (dynamic) at 33 instants up to `t_end`.", ""]
