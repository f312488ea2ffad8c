"""Plate meshes: nodes, 4-node elements, thickness and the initial coordinates e0 (Eq. 1-2).

A mesh carries, per element and local node, the 3 x 3 matrix ``J`` that turns the nodal
gradient coordinates (slots r_x, r_y, r_z) into derivatives along the element's parametric
directions: (dr/dxi_a)_node = sum_b e[slot 1 + b] J[b, a]. For a rectangular element of
size l_x x l_y x H this is diag(l_x, l_y, H) / 2, which turns the parametric shape functions
into the S_1 .. S_16 of Eq. 4 exactly. Any initial geometry, distorted or curved, is given by
the initial coordinates e0 (positions and gradients) together with ``J``.
"""
import numpy as np

from .errors import MeshError

_EDGE_NAMES = ("x0", "x1", "y0", "y1")


class Mesh:
    """A mesh of fully-parameterized plate elements.

    nodes: (n_nodes, 3) reference mid-surface positions [m];
    elements: (n_elem, 4) node indices, counter-clockwise from (xi, eta) = (-1, -1);
    thickness: H [m]; e0: (n_nodes, 4, 3) initial nodal coordinates [r, r_x, r_y, r_z];
    J: (n_elem, 4, 3, 3) nodal gradient-to-parametric scaling (see module docstring).
    """

    def __init__(self, nodes, elements, thickness, e0, J):
        nodes = np.asarray(nodes, dtype=float)
        elements = np.asarray(elements)
        if nodes.ndim != 2 or nodes.shape[1] != 3:
            raise MeshError(f"nodes: expected shape (n_nodes, 3), got {nodes.shape}")
        if elements.ndim != 2 or elements.shape[1] != 4 or elements.shape[0] == 0:
            raise MeshError(f"elements: expected shape (n_elem >= 1, 4), got {elements.shape}")
        if not np.issubdtype(elements.dtype, np.integer):
            raise MeshError("elements: node indices must be integers")
        if elements.min() < 0 or elements.max() >= len(nodes):
            raise MeshError(f"elements: node index out of range 0..{len(nodes) - 1}")
        if np.any(np.diff(np.sort(elements, axis=1), axis=1) == 0):
            raise MeshError("elements: an element repeats a node")
        thickness = float(thickness)
        if not np.isfinite(thickness) or thickness <= 0:
            raise MeshError(f"thickness = {thickness}: must be a positive length in m")
        e0 = np.asarray(e0, dtype=float).reshape(len(nodes), 4, 3)
        J = np.asarray(J, dtype=float).reshape(len(elements), 4, 3, 3)
        if not (np.all(np.isfinite(nodes)) and np.all(np.isfinite(e0)) and np.all(np.isfinite(J))):
            raise MeshError("nodes, e0 and J must be finite")
        self.nodes = nodes
        self.elements = elements.astype(np.int64)
        self.thickness = thickness
        self.e0 = e0
        self.J = J

    def subset(self, idx):
        """The elements ``idx`` on the same nodes (same global numbering), for block-wise work."""
        sub = object.__new__(Mesh)
        sub.__dict__.update(self.__dict__)
        sub.elements = self.elements[idx]
        sub.J = self.J[idx]
        return sub

    @property
    def n_nodes(self):
        return len(self.nodes)

    @property
    def n_elements(self):
        return len(self.elements)

    @property
    def n_dof(self):
        return 12 * self.n_nodes

    def __repr__(self):
        lo, hi = self.nodes.min(axis=0), self.nodes.max(axis=0)
        return (f"Mesh({self.n_elements} elements, {self.n_nodes} nodes, {self.n_dof} coordinates, "
                f"H = {self.thickness:g} m, box {np.round(lo, 6).tolist()}..{np.round(hi, 6).tolist()})")

    # -- node selection ---------------------------------------------------------------
    def nodes_where(self, predicate):
        """Indices of the nodes whose reference position satisfies ``predicate(x, y, z)``."""
        x, y, z = self.nodes.T
        mask = np.broadcast_to(np.asarray(predicate(x, y, z), dtype=bool), x.shape)
        return np.flatnonzero(mask)

    def edge(self, name, tol=1e-9):
        """Nodes on a bounding-box edge: ``"x0"`` (x = min), ``"x1"``, ``"y0"``, ``"y1"``."""
        if name not in _EDGE_NAMES:
            raise MeshError(f"edge {name!r}: expected one of {', '.join(_EDGE_NAMES)}")
        axis = 0 if name[0] == "x" else 1
        coord = self.nodes[:, axis]
        target = coord.min() if name[1] == "0" else coord.max()
        scale = max(np.ptp(self.nodes[:, :2]), 1.0)
        return np.flatnonzero(np.abs(coord - target) <= tol * scale)

    def nearest_node(self, point):
        """Index of the node nearest to ``point`` (x, y, z) in the reference configuration."""
        d = np.linalg.norm(self.nodes - np.asarray(point, dtype=float), axis=1)
        return int(np.argmin(d))


def _check_counts(nx, ny):
    for name, n in (("nx", nx), ("ny", ny)):
        if int(n) != n or n < 1:
            raise MeshError(f"{name} = {n!r}: a mesh needs at least one element in each direction")


def _grid_elements(nx, ny):
    """Connectivity of an nx x ny grid, node (i, j) -> j (nx + 1) + i, elements row by row."""
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="xy")
    n0 = (j * (nx + 1) + i).ravel()
    return np.stack([n0, n0 + 1, n0 + nx + 2, n0 + nx + 1], axis=1)


def rectangle(lx, ly, nx, ny, thickness, origin=(0.0, 0.0, 0.0), x=None, y=None):
    """Flat rectangular plate [0, lx] x [0, ly] (shifted by ``origin``) in the xy-plane. [m]

    Node (i, j) at x = i lx/nx, y = j ly/ny has index j (nx + 1) + i; elements are numbered
    row by row with nodes counter-clockwise from (-1, -1). ``x`` / ``y`` optionally give the
    grid lines explicitly (unequal elements); then ``lx``/``nx`` (``ly``/``ny``) are ignored.
    """
    if x is None:
        _check_counts(nx, 1)
        if not lx > 0:
            raise MeshError(f"lx = {lx}: must be a positive length in m")
        x = np.linspace(0.0, lx, int(nx) + 1)
    if y is None:
        _check_counts(1, ny)
        if not ly > 0:
            raise MeshError(f"ly = {ly}: must be a positive length in m")
        y = np.linspace(0.0, ly, int(ny) + 1)
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if len(x) < 2 or len(y) < 2 or np.any(np.diff(x) <= 0) or np.any(np.diff(y) <= 0):
        raise MeshError("grid lines x and y must be strictly increasing with at least 2 entries")
    if not (np.isfinite(thickness) and thickness > 0):
        raise MeshError(f"thickness = {thickness}: must be a positive length in m")
    nx, ny = len(x) - 1, len(y) - 1
    X, Y = np.meshgrid(x, y, indexing="xy")
    nodes = np.stack([X.ravel(), Y.ravel(), np.zeros(X.size)], axis=1) + np.asarray(origin, float)
    elements = _grid_elements(nx, ny)
    e0 = np.zeros((len(nodes), 4, 3))
    e0[:, 0] = nodes
    e0[:, 1:] = np.eye(3)
    dx = np.diff(x)[np.arange(nx * ny) % nx]
    dy = np.diff(y)[np.arange(nx * ny) // nx]
    J = np.zeros((nx * ny, 4, 3, 3))
    J[:, :, 0, 0] = dx[:, None] / 2
    J[:, :, 1, 1] = dy[:, None] / 2
    J[:, :, 2, 2] = thickness / 2
    return Mesh(nodes, elements, thickness, e0, J)


def quad_mesh(nodes, elements, thickness):
    """A general (distorted, possibly warped) quadrilateral mesh from nodes and elements.

    The nodal gradient coordinates are the global frame (r_x = e1, r_y = e2, r_z = e3), and
    each element's ``J`` comes from its bilinear geometry at the node: the parametric edge
    tangents and H/2 times the unit normal. Neighbouring elements then share an edge exactly.
    """
    nodes = np.asarray(nodes, dtype=float)
    if nodes.ndim == 2 and nodes.shape[1] == 2:
        nodes = np.column_stack([nodes, np.zeros(len(nodes))])
    elements = np.asarray(elements)
    if elements.ndim != 2 or elements.shape[1] != 4 or len(elements) == 0:
        raise MeshError(f"elements: expected shape (n_elem >= 1, 4), got {elements.shape}")
    if not (np.isfinite(thickness) and thickness > 0):
        raise MeshError(f"thickness = {thickness}: must be a positive length in m")
    if elements.min() < 0 or elements.max() >= len(nodes):
        raise MeshError(f"elements: node index out of range 0..{len(nodes) - 1}")
    P = nodes[elements]  # (ne, 4, 3)
    # bilinear map X(xi, eta) = sum N_n P_n; derivatives at the 4 nodes
    from .shape import NODE_XI
    J = np.zeros((len(elements), 4, 3, 3))
    for n, (s, t) in enumerate(NODE_XI):
        dN_ds = 0.25 * NODE_XI[:, 0] * (1 + NODE_XI[:, 1] * t)
        dN_dt = 0.25 * NODE_XI[:, 1] * (1 + NODE_XI[:, 0] * s)
        a1 = np.einsum("n,enc->ec", dN_ds, P)
        a2 = np.einsum("n,enc->ec", dN_dt, P)
        normal = np.cross(a1, a2)
        area = np.linalg.norm(normal, axis=1)
        if np.any(area <= 1e-14 * np.linalg.norm(a1, axis=1) ** 2):
            raise MeshError("elements: a degenerate or inverted quadrilateral (zero Jacobian at a node)")
        J[:, n, :, 0] = a1
        J[:, n, :, 1] = a2
        J[:, n, :, 2] = 0.5 * thickness * normal / area[:, None]
    e0 = np.zeros((len(nodes), 4, 3))
    e0[:, 0] = nodes
    e0[:, 1:] = np.eye(3)
    return Mesh(nodes, elements, thickness, e0, J)


def cylindrical_panel(radius, angle, length, n_arc, n_len, thickness):
    """Curved reference: a cylindrical panel of ``radius`` [m], opening ``angle`` [rad] about
    the y-axis, axial ``length`` [m]. The curvature lives in the initial nodal gradients:
    r_x is the unit arc tangent, r_y = e2, r_z the unit outward normal (x = arc length)."""
    _check_counts(n_arc, n_len)
    if not (radius > 0 and angle > 0 and length > 0):
        raise MeshError("radius, angle and length must be positive")
    flat = rectangle(radius * angle, length, n_arc, n_len, thickness)
    s = flat.nodes[:, 0]
    phi = s / radius - angle / 2
    nodes = np.column_stack([radius * np.sin(phi), flat.nodes[:, 1], radius * np.cos(phi)])
    e0 = np.zeros_like(flat.e0)
    e0[:, 0] = nodes
    e0[:, 1] = np.column_stack([np.cos(phi), 0 * phi, -np.sin(phi)])
    e0[:, 2] = [0.0, 1.0, 0.0]
    e0[:, 3] = np.column_stack([np.sin(phi), 0 * phi, np.cos(phi)])
    return Mesh(nodes, flat.elements, thickness, e0, flat.J)


def annular_plate(inner_radius, outer_radius, n_radial, n_angle, thickness, angle=2 * np.pi):
    """Curved reference: an annular sector ``inner_radius`` <= r <= ``outer_radius`` [m],
    0 <= theta <= ``angle`` [rad] in the xy-plane, ``n_radial`` x ``n_angle`` elements. The
    polar directions live in the initial nodal gradients: r_x = e_r, r_y = e_theta, r_z = e3,
    scaled in ``J`` by the element's radial and local arc lengths (x: radius, y: arc). With
    ``angle`` = 2 pi the edges theta = 0 and 2 pi coincide but stay unconnected (a slit plate).
    Node (i, j) at r_i, theta_j has index j (n_radial + 1) + i."""
    _check_counts(n_radial, n_angle)
    if not (0 < inner_radius < outer_radius and 0 < angle <= 2 * np.pi + 1e-12):
        raise MeshError("annular plate: need 0 < inner_radius < outer_radius and 0 < angle <= 2 pi")
    flat = rectangle(outer_radius - inner_radius, angle, n_radial, n_angle, thickness)
    r = inner_radius + flat.nodes[:, 0]
    theta = flat.nodes[:, 1]
    c, s = np.cos(theta), np.sin(theta)
    nodes = np.column_stack([r * c, r * s, 0 * r])
    e0 = np.zeros_like(flat.e0)
    e0[:, 0] = nodes
    e0[:, 1] = np.column_stack([c, s, 0 * c])
    e0[:, 2] = np.column_stack([-s, c, 0 * c])
    e0[:, 3] = [0.0, 0.0, 1.0]
    J = flat.J.copy()
    J[:, :, 1, 1] *= r[flat.elements]  # arc length of the element at each node: r d theta
    return Mesh(nodes, flat.elements, thickness, e0, J)
