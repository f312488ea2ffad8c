"""Safe node predicates on the coordinate names x, y, z ("x < 1e-9 and y > 0.2")."""
import ast

import numpy as np

from ..errors import InputError

_ALLOWED = (ast.Expression, ast.BoolOp, ast.And, ast.Or, ast.UnaryOp, ast.Not, ast.USub, ast.UAdd, ast.Compare,
            ast.Lt, ast.LtE, ast.Gt, ast.GtE, ast.Eq, ast.NotEq, ast.BinOp, ast.Add, ast.Sub, ast.Mult, ast.Div,
            ast.Pow, ast.Name, ast.Load, ast.Constant, ast.Call)
#: the functions a predicate may call, each with one argument (never an ``out=``)
_FUNCS = {"abs": lambda v: np.abs(v), "sqrt": lambda v: np.sqrt(v)}
#: longest expression text [characters] and deepest nesting of its syntax tree
MAX_LENGTH, MAX_DEPTH = 1000, 100


def parse_expression(text):
    """The syntax tree of ``text`` (mode "eval"), refused with an InputError when it is not an
    expression, longer than MAX_LENGTH characters or nested deeper than MAX_DEPTH."""
    if not isinstance(text, str):
        raise InputError(f"{text!r}: expected the text of an expression")
    if len(text) > MAX_LENGTH:
        raise InputError(f"the expression is {len(text)} characters long; at most {MAX_LENGTH} are allowed")
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError:
        raise InputError("not a valid expression") from None
    except (RecursionError, MemoryError):
        raise InputError(f"the expression is nested too deeply (at most {MAX_DEPTH} levels)") from None
    stack = [(tree, 1)]
    while stack:
        node, depth = stack.pop()
        if depth > MAX_DEPTH:
            raise InputError(f"the expression is nested too deeply (at most {MAX_DEPTH} levels)")
        stack.extend((child, depth + 1) for child in ast.iter_child_nodes(node))
    return tree


def check_call(node, n_args):
    """Refuse a call of a function that does not take ``n_args`` positional arguments (an int,
    or (min, None) for at least min) or that passes keywords."""
    name = node.func.id
    lo, hi = (n_args, n_args) if isinstance(n_args, int) else n_args
    n = len(node.args)
    if node.keywords or any(isinstance(a, ast.Starred) for a in node.args):
        raise InputError(f"{name}() takes plain arguments only (no keywords, no *)")
    if n < lo or (hi is not None and n > hi):
        want = f"{lo} argument{'s' if lo > 1 else ''}" if lo == hi else f"at least {lo} arguments"
        raise InputError(f"{name}() takes {want}, got {n}")


def compile_predicate(text):
    """A function (x, y, z) -> bool array from an expression of x, y, z, numbers, comparisons,
    and/or/not, + - * / **, abs() and sqrt() (one argument each). Numbers are floats; the
    coordinates are evaluated on copies. Raises InputError for anything else, and for an
    expression that fails on the coordinates or gives numbers instead of true/false (checked
    once here on x = y = z = 0)."""
    tree = parse_expression(text)
    called = {id(n.func) for n in ast.walk(tree) if isinstance(n, ast.Call)}
    for node in ast.walk(tree):
        if not isinstance(node, _ALLOWED):
            raise InputError(f"{type(node).__name__} is not allowed (use x, y, z, numbers, comparisons, and/or)")
        if isinstance(node, ast.Name) and node.id not in ("x", "y", "z") and node.id not in _FUNCS:
            raise InputError(f"unknown name {node.id!r} (coordinates are x, y, z)")
        if isinstance(node, ast.Call):
            if not (isinstance(node.func, ast.Name) and node.func.id in _FUNCS):
                raise InputError("only abs() and sqrt() may be called")
            check_call(node, 1)
        elif isinstance(node, ast.Name) and node.id in _FUNCS and id(node) not in called:
            raise InputError(f"{node.id} is a function: call it as {node.id}(...)")
        if isinstance(node, ast.Constant) and not isinstance(node.value, (int, float)):
            raise InputError("only numbers are allowed as constants")
        if isinstance(node, ast.Constant):
            try:
                float(node.value)
            except OverflowError:
                raise InputError(f"the number {node.value} is too large") from None

    def ev(n, env):
        if isinstance(n, ast.Expression):
            return ev(n.body, env)
        if isinstance(n, ast.Constant):  # integers as floats: 10 ** -1 is 0.1
            return n.value if isinstance(n.value, bool) else float(n.value)
        if isinstance(n, ast.Name):
            return env[n.id]
        if isinstance(n, ast.BoolOp):
            vals = [np.asarray(ev(v, env), dtype=bool) for v in n.values]
            out = vals[0]
            for v in vals[1:]:
                out = (out & v) if isinstance(n.op, ast.And) else (out | v)
            return out
        if isinstance(n, ast.UnaryOp):
            v = ev(n.operand, env)
            if isinstance(n.op, ast.Not):
                return ~np.asarray(v, dtype=bool)
            return -v if isinstance(n.op, ast.USub) else v
        if isinstance(n, ast.BinOp):
            a, b = ev(n.left, env), ev(n.right, env)
            return {ast.Add: np.add, ast.Sub: np.subtract, ast.Mult: np.multiply, ast.Div: np.divide,
                    ast.Pow: np.power}[type(n.op)](a, b)
        if isinstance(n, ast.Compare):
            left = ev(n.left, env)
            out = True
            for op, comp in zip(n.ops, n.comparators):
                right = ev(comp, env)
                out = out & {ast.Lt: np.less, ast.LtE: np.less_equal, ast.Gt: np.greater,
                             ast.GtE: np.greater_equal, ast.Eq: np.equal, ast.NotEq: np.not_equal}[type(op)](left, right)
                left = right
            return out
        if isinstance(n, ast.Call):
            return _FUNCS[n.func.id](ev(n.args[0], env))
        raise InputError(type(n).__name__)

    def predicate(x, y, z):
        env = {"x": np.array(x, dtype=float), "y": np.array(y, dtype=float), "z": np.array(z, dtype=float)}
        try:
            with np.errstate(all="ignore"):
                return ev(tree, env)
        except (TypeError, ValueError, ArithmeticError) as exc:
            raise InputError(f"cannot evaluate it ({exc})") from None

    if np.asarray(predicate(np.zeros(1), np.zeros(1), np.zeros(1))).dtype != bool:
        raise InputError("is a number, not a condition; compare it (e.g. x < 0.5)")
    return predicate
