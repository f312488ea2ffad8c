"""A validated case -> mesh, model, constraints and loads. Every failure is a CaseError
naming the file and the table, raised before any analysis runs or any file is written."""
import os

import numpy as np

from ..errors import AncfError, CaseError
from ..materials import Regions, law_from_table
from ..mesh import cylindrical_panel, quad_mesh, rectangle
from ..model import Model
from .predicate import compile_predicate


def build_mesh(g, base="."):
    kind = g["type"]
    if kind == "rectangle":
        return rectangle(g["lx"], g["ly"], g["nx"], g["ny"], g["thickness"], origin=g["origin"])
    if kind == "quad_mesh":
        return quad_mesh(np.array(g["nodes"], dtype=float), np.array(g["elements"], dtype=np.int64), g["thickness"])
    if kind == "cylindrical_panel":
        return cylindrical_panel(g["radius"], g["angle"], g["length"], g["nx"], g["ny"], g["thickness"])
    import meshio
    path = g["file"] if os.path.isabs(g["file"]) else os.path.join(base, g["file"])
    try:
        m = meshio.read(path)
    except Exception as exc:  # meshio raises several kinds
        raise CaseError(f"[geometry] file = {g['file']!r}: cannot read it ({exc})") from None
    quads = [c.data for c in m.cells if c.type == "quad"]
    if not quads:
        raise CaseError(f"[geometry] file = {g['file']!r}: no quadrilateral cells")
    elements = np.vstack(quads)
    used = np.unique(elements)
    renum = -np.ones(len(m.points), dtype=np.int64)
    renum[used] = np.arange(len(used))
    return quad_mesh(m.points[used][:, :3], renum[elements], g["thickness"])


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


def build_model(case):
    """(model, output point nodes) from a validated case; raises CaseError."""
    src = case.get("_path", "<case>")
    base = os.path.dirname(os.path.abspath(src)) if src != "<case>" else "."
    try:
        mesh = build_mesh(case["geometry"], base)
    except CaseError as exc:
        raise CaseError(f"{src}: {exc}") from None
    except AncfError as exc:
        raise CaseError(f"{src}: [geometry]: {exc}") from None
    el = case["element"]
    try:
        model = Model(mesh, build_material(case), element=el["name"], order=el["order"])
    except (AncfError, ValueError) as exc:
        raise CaseError(f"{src}: [element]: {exc}") from None
    for i, con in enumerate(case["constraints"]):
        where = f"{src}: [[constraints]] #{i + 1}"
        try:
            nodes = select_nodes(mesh, con)
            if len(nodes) == 0:
                raise CaseError("the node selection is empty")
            model.fix(nodes, con["fix"], con["value"])
        except (AncfError, ValueError) as exc:
            raise CaseError(f"{where}: {exc}") from None
    for i, load in enumerate(case["loads"]):
        where = f"{src}: [[loads]] #{i + 1} (type = {load['type']!r})"
        try:
            _add_load(model, mesh, load)
        except (AncfError, ValueError) as exc:
            raise CaseError(f"{where}: {exc}") from None
    points = []
    for i, p in enumerate(case["output"]["points"]):
        if len(p) != 3:
            raise CaseError(f"{src}: [output] points[{i}] = {p!r}: expected [x, y, z]")
        points.append(mesh.nearest_node(p))
    if case["analysis"]["type"] == "static":
        from ..solvers.static import check_constrained
        try:
            check_constrained(model)
        except AncfError as exc:
            raise CaseError(f"{src}: [[constraints]]: {exc}") from None
    return model, points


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
