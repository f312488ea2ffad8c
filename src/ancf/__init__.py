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
from . import postprocess
from .elements import ElementSet, ElementVariant, element_names, get_element
from .errors import (AncfError, CaseError, ConstraintError, ConvergenceError, InputError, InstabilityError,
                     LoadError, MaterialError, MeshError, SolverError, StabilityWarning)
from .materials import Laminate, Material, MooneyRivlin, NeoHookean, Orthotropic, Ply, Regions
from .mesh import Mesh, cylindrical_panel, quad_mesh, rectangle
from .model import Model
from .multibody import GROUND, RigidBody, join_meshes, place_mesh

__version__ = "0.1.0"

__all__ = [
    "AncfError", "CaseError", "ConstraintError", "ConvergenceError", "ElementSet", "ElementVariant", "GROUND",
    "InputError", "InstabilityError", "Laminate", "LoadError", "Material", "MaterialError", "Mesh", "MeshError",
    "Model", "MooneyRivlin", "NeoHookean", "Orthotropic", "Ply", "Regions", "RigidBody", "SolverError",
    "StabilityWarning", "cylindrical_panel", "element_names", "get_element", "join_meshes", "place_mesh",
    "postprocess", "quad_mesh", "rectangle",
]
