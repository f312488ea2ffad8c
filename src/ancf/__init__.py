"""ancf: fully-parameterized ANCF plate elements (Matikainen, Mikkola & Schwab 2009).

Build a mesh, pick an element and a material, constrain, load, solve:

>>> import ancf
>>> mesh = ancf.rectangle(1.0, 0.1, 8, 1, thickness=0.01)
>>> model = ancf.Model(mesh, ancf.Material(E=2.1e11, nu=0.0), element="P48")
>>> _ = model.fix(mesh.edge("x0"), "all")
>>> _ = model.add_point_force(mesh.nearest_node((1.0, 0.0, 0.0)), (0.0, 0.0, -1.0))
>>> result = model.solve_static(linear=True)
>>> bool(result.displacement(mesh.nearest_node((1.0, 0.0, 0.0)))[2] < 0)
True
"""
__version__ = "0.1.0"

#: the public names and the module of each ("": the submodule of that name); they are imported
#: on first use, so that ``import ancf`` (and with it the ``ancf`` command, which handles Ctrl-C
#: from its first line on) starts without loading NumPy, SciPy and Numba
_PUBLIC = {
    "postprocess": "",
    **dict.fromkeys(("ElementSet", "ElementVariant", "element_names", "get_element"), ".elements"),
    **dict.fromkeys(("AncfError", "CaseError", "ConstraintError", "ConvergenceError", "InputError",
                     "InstabilityError", "LoadError", "MaterialError", "MeshError", "SolverError",
                     "StabilityWarning"), ".errors"),
    **dict.fromkeys(("Laminate", "Material", "MooneyRivlin", "NeoHookean", "Orthotropic", "Ply", "Regions"),
                    ".materials"),
    **dict.fromkeys(("Mesh", "cylindrical_panel", "quad_mesh", "rectangle", "surface_mesh"), ".mesh"),
    "Model": ".model",
    **dict.fromkeys(("GROUND", "RigidBody", "join_meshes", "place_mesh"), ".multibody"),
}

__all__ = [
    "AncfError", "CaseError", "ConstraintError", "ConvergenceError", "ElementSet", "ElementVariant", "GROUND",
    "InputError", "InstabilityError", "Laminate", "LoadError", "Material", "MaterialError", "Mesh", "MeshError",
    "Model", "MooneyRivlin", "NeoHookean", "Orthotropic", "Ply", "Regions", "RigidBody", "SolverError",
    "StabilityWarning", "cylindrical_panel", "element_names", "get_element", "join_meshes", "place_mesh",
    "postprocess", "quad_mesh", "rectangle", "surface_mesh",
]


def __getattr__(name):
    """Import a public name on first use (PEP 562)."""
    import importlib
    where = _PUBLIC.get(name)
    if where is None:
        raise AttributeError(f"module 'ancf' has no attribute {name!r}")
    value = importlib.import_module(f".{name}" if where == "" else where, __name__)
    if where:
        value = getattr(value, name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_PUBLIC))
