"""A validated case -> mesh, model, constraints and loads. Every failure is a CaseError
naming the file and the table, raised before any analysis runs or any file is written."""
import os

import numpy as np

from ..errors import AncfError, CaseError
from ..materials import Regions, law_from_table
from ..mesh import cylindrical_panel, quad_mesh, rectangle
from ..model import Model
from .predicate import compile_predicate


class ReportPoint:
    """A reference point on the plate: its element and parametric coordinates, and the row of
    shape functions that gives its position from the element coordinates."""

    def __init__(self, model, point):
        from ..basis import effective_shape
        from ..postprocess import locate
        self.reference = [float(x) for x in point]
        self.element, *xi = locate(model, self.reference)
        self.parametric = [float(x) for x in xi]
        S, _ = effective_shape(model.mesh.subset([self.element]), np.array([self.parametric]))
        self.S = S[0, 0]  # (16,)
        self.dofs = model.dofmap.dofs[self.element]  # (48,)
        self.r0 = self.position(model.e0)

    def position(self, e):
        """Position of the material point in configuration(s) e (n_dof,) or (n, n_dof). [m]"""
        e = np.asarray(e)
        return np.einsum("k,...kc->...c", self.S, e[..., self.dofs].reshape(e.shape[:-1] + (16, 3)))

    def displacement(self, e):
        return self.position(e) - self.r0

    def describe(self, e):
        return {"reference": self.reference, "element": int(self.element), "parametric": self.parametric,
                "displacement": self.displacement(e).tolist()}


def _on_plate(model, point, where):
    from ..errors import InputError
    try:
        return ReportPoint(model, point)
    except InputError:
        size = float(np.ptp(model.mesh.nodes, axis=0).max())
        d = float(np.linalg.norm(model.mesh.nodes - np.asarray(point, float), axis=1).min())
        raise CaseError(f"{where} = {list(point)!r}: not on the plate (no element holds it, thickness included; "
                        f"the nearest node is {d:.3g} m away, the plate spans {size:.3g} m)") from None


def build_mesh(g, base=".", check_memory=True):
    kind = g["type"]
    if kind == "rectangle":
        return rectangle(g["lx"], g["ly"], g["nx"], g["ny"], g["thickness"], origin=g["origin"],
                         check_memory=check_memory)
    if kind == "quad_mesh":
        return quad_mesh(np.array(g["nodes"], dtype=float), np.array(g["elements"], dtype=np.int64), g["thickness"],
                         normal=g["normal"], check_memory=check_memory)
    if kind == "cylindrical_panel":
        return cylindrical_panel(g["radius"], g["angle"], g["length"], g["nx"], g["ny"], g["thickness"],
                                 check_memory=check_memory)
    import contextlib
    import io

    import meshio
    path = g["file"] if os.path.isabs(g["file"]) else os.path.join(base, g["file"])
    key = f"[geometry] file = {g['file']!r}"
    if not os.path.exists(path):
        raise CaseError(f"{key}: cannot read it: no such file ({path})")
    if os.path.isdir(path):
        raise CaseError(f"{key}: cannot read it: is a folder; give a .msh file")
    said = io.StringIO()
    try:  # meshio prints blank lines, and on a file no reader accepts an error and sys.exit(1)
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(said):
            m = meshio.read(path)
    except (Exception, SystemExit) as exc:  # meshio raises several kinds
        why = " ".join(said.getvalue().split()).removeprefix("Error: ") or f"{type(exc).__name__}: {exc}"
        raise CaseError(f"{key}: not a readable Gmsh/meshio mesh ({why})") from None
    quads = [c.data for c in m.cells if c.type == "quad"]
    if not quads:
        raise CaseError(f"[geometry] file = {g['file']!r}: no quadrilateral cells")
    elements = np.vstack(quads)
    used = np.unique(elements)
    renum = -np.ones(len(m.points), dtype=np.int64)
    renum[used] = np.arange(len(used))
    return quad_mesh(m.points[used][:, :3], renum[elements], g["thickness"], normal=g["normal"],
                     check_memory=check_memory)


def select_nodes(mesh, item):
    if item.get("edge") is not None:
        return mesh.edge(item["edge"])
    if item.get("nodes") is not None:
        nodes = np.asarray(item["nodes"], dtype=np.int64)
        bad = nodes[(nodes < 0) | (nodes >= mesh.n_nodes)]
        if bad.size:
            raise CaseError(f"node(s) {bad.tolist()} do not exist (the mesh has nodes 0..{mesh.n_nodes - 1})")
        return nodes
    return mesh.nodes_where(compile_predicate(item["where"]))


def build_model(case, check_memory=True, model_memory=True):
    """(model, report points) from a validated case; raises CaseError. ``check_memory=False``
    skips the memory estimates; ``model_memory=False`` only the model's (PETSc: each process
    holds its share)."""
    src = case.get("_path", "<case>")
    base = os.path.dirname(os.path.abspath(src)) if src != "<case>" else "."
    g = case["geometry"]
    if check_memory and model_memory and g["type"] in ("rectangle", "cylindrical_panel"):
        from ..mesh import check_memory as check_bytes
        from ..mesh import model_bytes
        ne, nn = g["nx"] * g["ny"], (g["nx"] + 1) * (g["ny"] + 1)
        try:  # before the mesh is built
            check_bytes(model_bytes(nn, ne, int(np.prod(case["element"]["order"]))),
                        f"a model of {ne} elements ({12 * nn} coordinates)")
        except AncfError as exc:
            raise CaseError(f"{src}: [geometry]: {exc}") from None
    try:
        mesh = build_mesh(case["geometry"], base, check_memory)
    except CaseError as exc:
        raise CaseError(f"{src}: {exc}") from None
    except AncfError as exc:
        raise CaseError(f"{src}: [geometry]: {exc}") from None
    _check_regions(mesh, case.get("regions", []), src)
    el = case["element"]
    try:
        material = build_material(case)
    except (AncfError, ValueError) as exc:
        raise CaseError(f"{src}: [material]: {exc}") from None
    try:
        model = Model(mesh, material, element=el["name"], order=el["order"],
                      check_memory=check_memory and model_memory)
    except (AncfError, ValueError) as exc:
        raise CaseError(f"{src}: [element]: {exc}") from None
    for i, con in enumerate(case["constraints"]):
        where = f"{src}: [[constraints]] #{i + 1}"
        try:
            nodes = select_nodes(mesh, con)
            if len(nodes) == 0:
                key = next(k for k in ("edge", "nodes", "where") if con[k] is not None)
                raise CaseError(f"{key} = {con[key]!r}: selects no node")
            model.fix(nodes, con["fix"], con["value"])
        except (AncfError, ValueError) as exc:
            raise CaseError(f"{where}: {exc}") from None
    for i, load in enumerate(case["loads"]):
        where = f"{src}: [[loads]] #{i + 1} (type = {load['type']!r})"
        if load["at"] is not None:
            _on_plate(model, load["at"], f"{where} at")
        try:
            _add_load(model, mesh, load)
        except (AncfError, ValueError) as exc:
            raise CaseError(f"{where}: {exc}") from None
    if any(case.get(sec) for sec in ("bodies", "joints", "springs")):
        from ..multibody.case import build_multibody
        build_multibody(model, case, src)
    points = [_on_plate(model, p, f"{src}: [output] points[{i}]") for i, p in enumerate(case["output"]["points"])]
    if case["analysis"].get("at") is not None:  # the node a path analysis controls or monitors
        try:
            mesh.node_at(case["analysis"]["at"], f"[analysis] at = {case['analysis']['at']!r}")
        except AncfError as exc:
            raise CaseError(f"{src}: {exc}") from None
    if case["analysis"]["type"] in ("static", "path", "buckling") and not model.multibody:  # mechanisms: checked by their solver
        from ..solvers.static import check_constrained
        try:
            check_constrained(model)
        except AncfError as exc:
            raise CaseError(f"{src}: [[constraints]]: {exc}") from None
    return model, points


def _check_regions(mesh, regions, src):
    """CaseError for a [[regions]] table whose predicate holds at no element centre, or only at
    centres an earlier region has taken."""
    centre = mesh.nodes[mesh.elements].mean(axis=1)
    taken = np.zeros(mesh.n_elements, dtype=bool)
    for i, r in enumerate(regions):
        try:
            match = np.broadcast_to(np.asarray(compile_predicate(r["where"])(*centre.T), dtype=bool), taken.shape)
        except AncfError as exc:
            raise CaseError(f"{src}: [[regions]] #{i + 1} where = {r['where']!r}: {exc}") from None
        if not (match & ~taken).any():
            raise CaseError(f"{src}: [[regions]] #{i + 1} where = {r['where']!r}: matches no element"
                            + (" that an earlier region has not taken" if match.any() else "")
                            + " (the predicate is tested at the element centres)")
        taken |= match


def build_material(case):
    """The law of [material], or Regions of the [[regions]] laws with [material] the default."""
    named = case.get("materials", {})
    m = dict(case["material"])
    if m.get("law") == "laminate":
        m["rho"] = None  # the plies' densities (validate() put their mean in [material] rho)
    default = law_from_table(m, named)
    if not case.get("regions"):
        return default
    laws = {k: law_from_table(named[k], named, f"[materials.{k}]") for k in {r["material"] for r in case["regions"]}}
    return Regions(*[(compile_predicate(r["where"]), laws[r["material"]]) for r in case["regions"]], default=default)


def _add_load(model, mesh, load):
    kind = load["type"]
    if kind == "body":
        model.add_body_force(load["b"])
    elif kind == "gravity":
        model.add_gravity(load["g"])
    elif kind == "pressure":
        model.add_pressure(load["q"])
    elif kind == "edge":
        model.add_edge_load(mesh.edge(load["edge"]), load["force"])
    elif kind == "point":
        node = load["node"] if load["node"] is not None else mesh.nearest_node(load["at"])
        model.add_point_force(node, load["force"])
    elif kind == "end_moment":
        model.add_end_moment(mesh.edge(load["edge"]), load["M"], load["axis"])
