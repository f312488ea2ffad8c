"""Bad input in case files and through the Python API: each is refused before anything runs, with
one line naming the file and the key (exit status 2) or the documented exception naming the
argument; nothing is written."""
import math
import os

import numpy as np
import pytest

import ancf
from ancf.case.predicate import _FUNCS, compile_predicate
from ancf.cli.main import main
from conftest import SMALL_STATIC

PLATE = SMALL_STATIC

MECHANISM = """
[geometry]
type = "rectangle"
lx = 1.0
ly = 0.1
nx = 4
ny = 1
thickness = 0.01
[material]
E = 2.1e11
nu = 0.0
rho = 7850
[[bodies]]
name = "hub"
mass = 5.0
inertia = [0.05, 0.05, 0.05]
position = [0.0, 0.05, 0.0]
[[joints]]
kind = "revolute"
a = "ground"
b = "hub"
axis = [0, 0, 1]
name = "motor"
angle = "0.1 * t"
[[joints]]
kind = "fixed"
a = "hub"
b = {at = [0.0, 0.0, 0.0]}
[[joints]]
kind = "fixed"
a = "hub"
b = {at = [0.0, 0.1, 0.0]}
[analysis]
type = "dynamic"
t_end = 0.02
dt = 0.005
"""

SOFT = '[materials.soft]\nE = 1e6\nnu = 0.3\nrho = 10\n'
BOWTIE = ('type = "rectangle"\nlx = 1.0\nly = 0.5\nnx = 2\nny = 1',
          'type = "quad_mesh"\nnodes = [[0, 0], [1, 0], [0, 0.5], [1, 0.5]]\nelements = [[0, 1, 2, 3]]')

#: (name, base text, [(old, new), ...], a fragment of the one-line message)
CASES = [
    # a path whose steps cannot reach its target
    ("path steps 1e9", PLATE, [('type = "static"', 'type = "path"\ncontrol = "load"\nsteps = 1000000000')],
     "[analysis] steps = 1000000000: more than max_steps = 200"),
    # more modes than coordinates
    ("modes 1e9, modal", PLATE, [('type = "static"', 'type = "modal"\nmodes = 1000000000')],
     "[analysis] modes = 1000000000: the model has"),
    # a mechanism where only a plate fits
    ("mechanism, path", MECHANISM, [('[analysis]\ntype = "dynamic"\nt_end = 0.02\ndt = 0.005',
                                   '[[loads]]\ntype = "gravity"\n[analysis]\ntype = "path"')],
     "path following and buckling take a plate without bodies"),
    ("mechanism, buckling", MECHANISM, [('[analysis]\ntype = "dynamic"\nt_end = 0.02\ndt = 0.005',
                                   '[[loads]]\ntype = "gravity"\n[analysis]\ntype = "buckling"')],
     "path following and buckling take a plate without bodies"),
    # where expressions
    ("where sqrt with out=", PLATE, [('edge = "x0"', 'where = "sqrt(x, y) < 1e-9"')],
     "where = 'sqrt(x, y) < 1e-9': sqrt() takes 1 argument, got 2"),
    ("where abs with out=", PLATE, [('edge = "x0"', 'where = "abs(x, y) < 1e-9"')], "abs() takes 1 argument, got 2"),
    ("where abs()", PLATE, [('edge = "x0"', 'where = "abs() < 1"')], "abs() takes 1 argument, got 0"),
    ("where keyword", PLATE, [('edge = "x0"', 'where = "abs(x, out=y) < 1"')], "no keywords"),
    ("where 100000 minus signs", PLATE, [('edge = "x0"', 'where = "' + "-" * 100_000 + 'x < 1"')],
     "at most 1000 are allowed"),
    ("where nested 500 deep", PLATE, [('edge = "x0"', 'where = "' + "-" * 500 + 'x < 1"')], "nested too deeply"),
    ("where function as a value", PLATE, [('edge = "x0"', 'where = "abs < 1"')], "call it as abs(...)"),
    ("where minus a comparison", PLATE, [('edge = "x0"', 'where = "-(x < 1)"')], "cannot evaluate it"),
    ("where without a comparison", PLATE, [('edge = "x0"', 'where = "x - 1"')], "is a number, not a condition"),
    ("region where abs()", PLATE, [("[analysis]", SOFT + '[[regions]]\nwhere = "abs() < 1"\nmaterial = "soft"\n'
                                                      "[analysis]")], "[[regions]] #1 where = 'abs() < 1'"),
    # drivers
    ("driver max()", MECHANISM, [('angle = "0.1 * t"', 'angle = "max()"')],
     "[[joints]] #1 angle = 'max()': max() takes at least 2 arguments, got 0"),
    ("driver sqrt(1, 2)", MECHANISM, [('angle = "0.1 * t"', 'angle = "sqrt(t, 2)"')], "sqrt() takes 1 argument"),
    ("driver fails at t > 0.01", MECHANISM, [('angle = "0.1 * t"', 'angle = "sqrt(0.01 - t)"')],
     "[[joints]] #1 (revolute, 'motor') angle = 'sqrt(0.01 - t)': cannot be evaluated at t = 0.01"),
    ("driver infinite at t = 0.01", MECHANISM, [('angle = "0.1 * t"', 'angle = "1 / (t - 0.01)"')],
     "[[joints]] #1 (revolute, 'motor') angle = '1 / (t - 0.01)': cannot be evaluated at t = 0.01 s"),
    ("driver name only in a branch", MECHANISM, [('angle = "0.1 * t"', 'angle = "t if t < 1 else foo"')],
     "unknown name 'foo'"),
    ("driver chained comparison", MECHANISM, [('angle = "0.1 * t"', 'angle = "t if 0 < t < 1 else 0"')],
     "write a < t and t < b"),
    ("driver 100000 minus signs", MECHANISM, [('angle = "0.1 * t"', 'angle = "' + "-" * 100_000 + 't"')],
     "at most 1000 are allowed"),
    # keys that do not apply
    ("k_s with P48", PLATE, [("nu = 0.3", "nu = 0.3\nk_s = 0.8")], "[material] k_s: element P48 uses the full 3D law"),
    ("k_s with P48ans", PLATE, [("nu = 0.3", "nu = 0.3\nk_s = 0.8"), ("[material]", '[element]\nname = "P48ans"\n'
                                                                                   "[material]")],
     "[material] k_s: element P48ans uses the full 3D law"),
    ("k_s with P48ans-eas", PLATE, [("nu = 0.3", "nu = 0.3\nk_s = 0.8"),
                                    ("[material]", '[element]\nname = "P48ans-eas"\n[material]')],
     "[material] k_s: element P48ans-eas uses the full 3D law"),
    ("k_s of a ply with P48", PLATE, [("E = 1e9\nnu = 0.3\nrho = 1000", 'law = "laminate"\nplies = [{material = "a", '
                                      'thickness = 0.01}]\n[materials.a]\nE = 1e9\nnu = 0.3\nrho = 1000\nk_s = 0.9')],
     "[materials.a] k_s: element P48 uses the full 3D law"),
    ("k_s with neo-hooke", PLATE, [("nu = 0.3", 'nu = 0.3\nlaw = "neo-hooke"\nk_s = 0.8')],
     "[material] k_s: does not apply to law = 'neo-hooke'"),
    ("E with mooney-rivlin", PLATE, [("nu = 0.3\n", 'law = "mooney-rivlin"\nc10 = 1e6\nc01 = 0\nkappa = 1e8\n')],
     "[material] E: does not apply to law = 'mooney-rivlin'"),
    ("E with a laminate", PLATE, [("nu = 0.3\nrho = 1000", 'law = "laminate"\nplies = [{material = "soft", '
                                   'thickness = 0.01}]\n' + SOFT)], "[material] E: does not apply to law = 'laminate'"),
    ("c10 with svk", PLATE, [("nu = 0.3", "nu = 0.3\nc10 = 1e6")], "[material] c10: does not apply to law = 'svk'"),
    ("G of a named svk", PLATE, [("[analysis]", SOFT + 'G = [1, 1, 1]\n[[regions]]\nwhere = "x > 0.5"\n'
                                                       'material = "soft"\n[analysis]')],
     "[materials.soft] G: does not apply to law = 'svk'"),
    # points that would snap to a distant node
    ("joint 49 m from the plate", MECHANISM, [("b = {at = [0.0, 0.0, 0.0]}", "b = {at = [50.0, 0.0, 0.0]}")],
     "[[joints]] #2 (fixed): b = {at = [50.0, 0.0, 0.0]}: not on the plate; the nearest node 4"),
    ("joint above the plate", MECHANISM, [("b = {at = [0.0, 0.0, 0.0]}", "b = {at = [0.0, 0.0, 0.2]}")],
     "is 0.2 m away"),
    ("spring far from the plate", MECHANISM, [("[analysis]", '[[springs]]\nkind = "translational"\na = "hub"\n'
                                               "b = {at = [3.0, 0.0, 0.0]}\nstiffness = 1.0\n[analysis]")],
     "[[springs]] #1 (translational): b = {at = [3.0, 0.0, 0.0]}: not on the plate"),
    ("path node far from the plate", PLATE, [('type = "static"', 'type = "path"\nat = [40.0, 0.0, 0.0]')],
     "[analysis] at = [40.0, 0.0, 0.0]: not on the plate; the nearest node 2"),
    # regions and selections that match nothing
    ("region matching no element", PLATE, [("[analysis]", SOFT + '[[regions]]\nwhere = "x > 5"\nmaterial = "soft"\n'
                                                                 "[analysis]")],
     "[[regions]] #1 where = 'x > 5': matches no element"),
    ("region taken by an earlier one", PLATE,
     [("[analysis]", SOFT + '[[regions]]\nwhere = "x > 0"\nmaterial = "soft"\n[[regions]]\nwhere = "x > 0.5"\n'
                            'material = "soft"\n[analysis]')],
     "[[regions]] #2 where = 'x > 0.5': matches no element that an earlier region has not taken"),
    ("constraint selecting no node", PLATE, [('edge = "x0"', 'where = "x < -1"')],
     "[[constraints]] #1: where = 'x < -1': selects no node"),
    # absurd but finite values
    ("thickness 1e-300", PLATE, [("thickness = 0.01", "thickness = 1e-300")], "[geometry]: thickness = 1e-300 m"),
    ("thickness 50 m", PLATE, [("thickness = 0.01", "thickness = 50.0")], "thickness = 50 m: too thick"),
    ("E = 1e308", PLATE, [("E = 1e9", "E = 1e308")], "[material]: E = 1e+308: must lie in [1e-06, 1e+15] Pa"),
    ("rho = 1e300", PLATE, [("rho = 1000", "rho = 1e300")], "rho = 1e+300: must be >= 0 and at most 1e+08"),
    ("ply angle 1e300", PLATE, [("nu = 0.3\nrho = 1000", 'law = "laminate"\nplies = [{material = "soft", '
                                 'thickness = 0.01, angle = 1e300}]\n' + SOFT), ("E = 1e9\n", "")],
     "ply angle_deg = 1e+300: must lie in [-360, 360]"),
    # self-intersecting quadrilaterals
    ("bow-tie quad", PLATE, [BOWTIE], "[geometry]: element 0 (nodes [0, 1, 2, 3]): self-intersecting (bow-tie)"),
]


@pytest.mark.parametrize("name, base, edits, fragment", CASES, ids=[c[0] for c in CASES])
def test_a_bad_case_file_is_refused_in_one_line_and_writes_nothing(name, base, edits, fragment, tmp_path, capsys):
    text = base
    for old, new in edits:
        assert old in text
        text = text.replace(old, new, 1)
    path = tmp_path / "bad.toml"
    path.write_text(text)
    before = sorted(os.listdir(tmp_path))
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.count("error:") == 1, err
    assert str(path) in err and fragment in err, err
    assert sorted(os.listdir(tmp_path)) == before  # no output folder, no staging folder


def _mesh():
    return ancf.rectangle(1.0, 0.5, 2, 1, 0.01)


def _model(element="P48", material=None):
    return ancf.Model(_mesh(), material or ancf.Material(1e9, 0.3), element=element)


def _ply_law(**kw):
    return ancf.Laminate([ancf.Ply(ancf.Material(1e9, 0.3, **kw), 0.01, 0.0)])


SQUARE = [[0, 0], [1, 0], [0, 1], [1, 1]]

#: (name, call, exception, a fragment of its message)
API = [
    ("Laminate(None)", lambda: ancf.Laminate(None), ancf.MaterialError, "Laminate: plies = None"),
    ("Laminate(3)", lambda: ancf.Laminate(3), ancf.MaterialError, "plies = 3"),
    ("RigidBody inertia text", lambda: ancf.RigidBody(1, "x", position=(0, 0, 0)), ancf.InputError,
     "rigid body inertia = 'x'"),
    ("RigidBody mass text", lambda: ancf.RigidBody("heavy", [1, 1, 1], position=(0, 0, 0)), ancf.InputError,
     "rigid body mass = 'heavy'"),
    ("RigidBody position text", lambda: ancf.RigidBody(1, [1, 1, 1], position="origin"), ancf.InputError,
     "rigid body position = 'origin'"),
    ("RigidBody orientation text", lambda: ancf.RigidBody(1, [1, 1, 1], (0, 0, 0), "identity"), ancf.InputError,
     "rigid body orientation = 'identity'"),
    ("joint point text", lambda: _model().add_joint("spherical", ancf.GROUND, 0, point="here"), ancf.InputError,
     "joint point = 'here'"),
    ("Ply angle 1e300", lambda: ancf.Ply(ancf.Material(1e9, 0.3), 1e-3, 1e300), ancf.MaterialError,
     "ply angle_deg = 1e+300"),
    ("Ply angle 400", lambda: ancf.Ply(ancf.Material(1e9, 0.3), 1e-3, 400.0), ancf.MaterialError,
     "ply angle_deg = 400"),
    ("Material E = 1e308", lambda: ancf.Material(1e308, 0.3), ancf.MaterialError, "E = 1e+308"),
    ("Material E = 1e-100", lambda: ancf.Material(1e-100, 0.3), ancf.MaterialError, "E = 1e-100: must lie in"),
    ("MooneyRivlin c10 + c01 = 1e-100", lambda: ancf.MooneyRivlin(1e-100, 0.0, 1e6), ancf.MaterialError, "c10 = 1e-100"),
    ("NeoHookean E = 1e20", lambda: ancf.NeoHookean(1e20, 0.3), ancf.MaterialError, "E = 1e+20"),
    ("Orthotropic G = 1e20", lambda: ancf.Orthotropic((1e9,) * 3, (0.0,) * 3, (1e20, 1e9, 1e9)), ancf.MaterialError,
     "shear moduli"),
    ("MooneyRivlin kappa = 1e300", lambda: ancf.MooneyRivlin(1e6, 0.0, 1e300), ancf.MaterialError, "kappa = 1e+300"),
    ("Material rho = 1e300", lambda: ancf.Material(1e9, 0.3, 1e300), ancf.MaterialError, "rho = 1e+300"),
    ("Material k_s = 1e300", lambda: ancf.Material(1e9, 0.3, k_s=1e300), ancf.MaterialError, "k_s = 1e+300"),
    ("rectangle H = 1e-300", lambda: ancf.rectangle(1, 1, 2, 2, 1e-300), ancf.MeshError, "thickness = 1e-300"),
    ("rectangle H = 50", lambda: ancf.rectangle(1, 1, 2, 2, 50.0), ancf.MeshError, "thickness = 50 m: too thick"),
    ("quad_mesh H = 1e-300", lambda: ancf.quad_mesh(SQUARE, [[0, 1, 3, 2]], 1e-300), ancf.MeshError,
     "thickness = 1e-300"),
    # k_s where it is not used
    ("k_s with P48", lambda: _model("P48", ancf.Material(1e9, 0.3, k_s=0.8)), ancf.MaterialError,
     "k_s = 0.8 of Material(E=1e+09, nu=0.3, rho=0, k_s=0.8): element P48 uses the full 3D law"),
    ("k_s with P48ans", lambda: _model("P48ans", ancf.Material(1e9, 0.3, k_s=0.8)), ancf.MaterialError,
     "element P48ans uses the full 3D law"),
    ("k_s with P48ans-eas", lambda: _model("P48ans-eas", ancf.Material(1e9, 0.3, k_s=0.8)), ancf.MaterialError,
     "element P48ans-eas uses the full 3D law"),
    ("orthotropic k_s with P48", lambda: _model("P48", ancf.Orthotropic((1e9,) * 3, (0.0,) * 3, (4e8,) * 3, k_s=0.8)),
     ancf.MaterialError, "k_s = 0.8 of Orthotropic"),
    ("k_s of a ply with P48", lambda: _model("P48", _ply_law(k_s=0.8)), ancf.MaterialError, "k_s = 0.8"),
    ("k_s of a region with P48", lambda: _model("P48", ancf.Regions((lambda x, y, z: x > 0.5, ancf.Material(
        1e9, 0.3, k_s=0.8)), default=ancf.Material(1e9, 0.3))), ancf.MaterialError, "k_s = 0.8"),
    ("NeoHookean k_s", lambda: ancf.NeoHookean(1e6, 0.3, k_s=0.8), ancf.MaterialError, "NeoHookean: k_s = 0.8"),
    ("MooneyRivlin k_s", lambda: ancf.MooneyRivlin(1e6, 0.0, 1e8, k_s=0.8), ancf.MaterialError,
     "MooneyRivlin: k_s = 0.8"),
    # regions that give no element its law
    ("region matching nothing", lambda: _model("P48", ancf.Regions((lambda x, y, z: x > 5, ancf.Material(1e6, 0.3)),
                                                                   default=ancf.Material(1e9, 0.3))),
     ancf.MaterialError, "region 0 (Material(E=1e+06"),
    ("region shadowed", lambda: _model("P48", ancf.Regions((lambda x, y, z: x > 0, ancf.Material(1e6, 0.3)),
                                                           (lambda x, y, z: x > 0.5, ancf.Material(1e7, 0.3)))),
     ancf.MaterialError, "region 1 (Material(E=1e+07, nu=0.3, rho=0, k_s=1)) matches no element that an earlier"),
    # points off the plate
    ("node_at far", lambda: _mesh().node_at((50.0, 0.0, 0.0)), ancf.MeshError,
     "point (50.0, 0.0, 0.0): not on the plate; the nearest node 2 at [1.0, 0.0, 0.0] is 49 m away"),
    # self-intersecting quadrilaterals
    ("bow-tie", lambda: ancf.quad_mesh(SQUARE, [[0, 1, 2, 3]], 0.01), ancf.MeshError,
     "element 0 (nodes [0, 1, 2, 3]): self-intersecting (bow-tie) or non-convex"),
    ("dart", lambda: ancf.quad_mesh([[0, 0], [2, 0], [0.5, 0.5], [0, 2]], [[0, 1, 2, 3]], 0.01), ancf.MeshError,
     "changes sign at its node 2"),
    ("bow-tie beside a good element", lambda: ancf.quad_mesh([[0, 0], [1, 0], [2, 0], [0, 1], [1, 1], [2, 1]],
                                                             [[0, 1, 4, 3], [1, 2, 4, 5]], 0.01), ancf.MeshError,
     "element 1 (nodes [1, 2, 4, 5])"),
    # where expressions
    ("predicate out=", lambda: compile_predicate("sqrt(x, y) < 1"), ancf.InputError, "sqrt() takes 1 argument"),
    ("predicate huge integer", lambda: compile_predicate("x < " + "9" * 400), ancf.InputError, "too large"),
]


@pytest.mark.parametrize("name, call, exc, fragment", API, ids=[a[0] for a in API])
def test_a_bad_api_argument_raises_the_documented_error_naming_it(name, call, exc, fragment):
    with pytest.raises(exc) as info:
        call()
    assert fragment in str(info.value) and "\n" not in str(info.value)


# -- where expressions never touch the mesh ------------------------------------------------------
#: predicate forms and their NumPy meaning, for a function f
FORMS = {"{f}(x - 0.5) < 0.3": lambda f, x, y, z: f(x - 0.5) < 0.3,
         "{f}(y) >= 0.25 or {f}(-x) > 0.9": lambda f, x, y, z: (f(y) >= 0.25) | (f(-x) > 0.9),
         "{f}({f}(z - 1) + x) > 0.5": lambda f, x, y, z: f(f(z - 1) + x) > 0.5}


@pytest.mark.parametrize("func", sorted(_FUNCS))
@pytest.mark.parametrize("form", FORMS)
def test_every_allowed_function_leaves_the_mesh_nodes_unchanged(func, form):
    mesh = _mesh()
    before = mesh.nodes.copy()
    with np.errstate(invalid="ignore"):
        want = np.flatnonzero(FORMS[form]({"abs": np.abs, "sqrt": np.sqrt}[func], *before.T))
    got = mesh.nodes_where(compile_predicate(form.format(f=func)))
    np.testing.assert_array_equal(got, want)
    np.testing.assert_array_equal(mesh.nodes, before)


def test_a_predicate_cannot_write_into_the_arrays_it_is_given():
    x, y, z = np.array([0.0, 0.5, 1.0]), np.array([0.1, 0.2, 0.3]), np.zeros(3)
    keep = [a.copy() for a in (x, y, z)]
    for text in ("abs(x - 1) < 0.6", "sqrt(y) > 0.4", "-x < -0.2 and not y > 0.25"):
        compile_predicate(text)(x, y, z)
    for a, b in zip((x, y, z), keep):
        np.testing.assert_array_equal(a, b)
    for text in ("abs(x, y) < 1", "sqrt(x, y) < 1", "sqrt(x, out=y) < 1"):
        with pytest.raises(ancf.InputError):
            compile_predicate(text)


def test_numbers_in_a_predicate_are_floats():
    mesh = ancf.rectangle(1.0, 0.5, 20, 1, 0.01)
    got = mesh.nodes_where(compile_predicate("x < 10 ** -1"))
    np.testing.assert_array_equal(got, np.flatnonzero(mesh.nodes[:, 0] < 0.1))
    assert len(got) == 4  # x = 0 and 0.05 on both rows


# -- drivers ---------------------------------------------------------------------------------
def test_a_driver_failing_during_the_run_names_its_joint_and_the_time():
    mesh = ancf.rectangle(0.2, 0.1, 1, 1, 0.01)
    model = ancf.Model(mesh, ancf.Material(2e9, 0.3, 1000.0))
    hub = model.add_body(ancf.RigidBody(1.0, [0.01, 0.01, 0.01], (0.0, 0.05, 0.0)))
    hinge = model.add_joint("revolute", ancf.GROUND, hub, axis=(0, 0, 1), name="motor")
    model.add_joint("fixed", hub, 0)
    model.add_driver(hinge, angle=lambda t: 0.1 * (math.sqrt(0.004) - math.sqrt(0.004 - t)))
    with pytest.raises(ancf.InputError) as info:
        model.integrate(0.01, 0.002)
    message = str(info.value)
    assert "Joint 'motor'" in message and "angle driver" in message and "math domain error" in message
    t = float(message.split("at t = ")[1].split(" s")[0])
    assert 0.004 <= t <= 0.004 + 2e-5  # the first instant past the end of the square root's domain


def test_a_case_driver_is_checked_over_the_whole_time_range():
    """A driver valid at t = 0 that fails at t = 0.4 t_end is refused before the run; the same
    driver in a shorter run, where it never fails, is accepted."""
    import tomllib

    from ancf.case.build import build_model
    from ancf.case.schema import validate
    text = MECHANISM.replace('angle = "0.1 * t"', 'angle = "log(0.008 - t)"')
    with pytest.raises(ancf.CaseError, match=r"angle = 'log\(0.008 - t\)': cannot be evaluated at t = 0.008"):
        build_model(validate(tomllib.loads(text), "mech.toml"))
    build_model(validate(tomllib.loads(text.replace("t_end = 0.02", "t_end = 0.005")), "mech.toml"))


# -- what stays accepted -------------------------------------------------------------------------
def test_what_the_checks_keep_accepting():
    # k_s where P48ps's plane-stress law uses it; a clockwise element (renumbered on purpose)
    ancf.Model(_mesh(), ancf.Material(1e9, 0.3, k_s=5 / 6), element="P48ps")
    ancf.Model(_mesh(), _ply_law(k_s=5 / 6), element="P48ps")
    assert ancf.quad_mesh(SQUARE, [[0, 2, 3, 1]], 0.01).reoriented.tolist() == [0]
    # a joint point on the plate snaps to the node within half an element diagonal
    mesh = _mesh()
    assert mesh.node_at((0.74, 0.24, 0.0)) == 1
    assert mesh.node_at((1.0, 0.5, 0.004)) == 5
    # thickness and moduli at the ends of their ranges
    ancf.rectangle(1, 1, 1, 1, 1e-6)
    ancf.rectangle(1, 1, 1, 1, 10.0)
    ancf.Material(1e15, 0.3, 1e8)
    ancf.Material(1e-6, 0.3, 7.8e-9)  # any unit system: MPa and t/mm^3 too
    ancf.MooneyRivlin(0.0, 1e-6, 1e-6)
    ancf.Ply(ancf.Material(1e9, 0.3), 1e-3, -360.0)
