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
        check_thickness(thickness, nodes, elements)
        self.nodes = nodes
        self.elements = elements.astype(np.int64)
        self.thickness = thickness
        self.e0 = e0
        self.J = J
        #: elements whose node order :func:`quad_mesh` reversed to orient the mesh consistently
        self.reoriented = np.zeros(0, dtype=np.int64)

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
        """Nodes on a bounding-box edge: ``"x0"`` (x = min), ``"x1"``, ``"y0"``, ``"y1"``; on a
        :func:`surface_mesh`, also the grid edges ``"u0"`` (u = u[0]), ``"u1"``, ``"v0"``, ``"v1"``."""
        grid = getattr(self, "grid", None)
        if grid is not None and name in ("u0", "u1", "v0", "v1"):
            n_u, n_v = grid
            if name[0] == "u":
                return np.arange(n_v) * n_u + (0 if name[1] == "0" else n_u - 1)
            return np.arange(n_u) + (0 if name[1] == "0" else (n_v - 1) * n_u)
        if name not in _EDGE_NAMES:
            extra = ", u0, u1, v0, v1 (a surface_mesh)" if grid is None else ", u0, u1, v0, v1"
            raise MeshError(f"edge {name!r}: expected one of {', '.join(_EDGE_NAMES)}{extra}")
        axis = 0 if name[0] == "x" else 1
        coord = self.nodes[:, axis]
        target = coord.min() if name[1] == "0" else coord.max()
        scale = max(np.ptp(self.nodes[:, :2]), 1.0)
        return np.flatnonzero(np.abs(coord - target) <= tol * scale)

    def nearest_node(self, point):
        """Index of the node nearest to ``point`` (x, y, z) in the reference configuration."""
        d = np.linalg.norm(self.nodes - np.asarray(point, dtype=float), axis=1)
        return int(np.argmin(d))

    def node_at(self, point, what=None):
        """Index of the node nearest to ``point`` (x, y, z) [m], refused with a MeshError naming
        ``what`` (default "point [x, y, z]"), the node and its distance when that is more than
        half the largest diagonal of the elements at the node (the point is then not on the plate)."""
        try:
            p = np.asarray(point, dtype=float)
        except (TypeError, ValueError):
            p = np.zeros(0)
        what = what or f"point {point!r}"
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise MeshError(f"{what}: expected three finite numbers [m]")
        node = self.nearest_node(p)
        d = float(np.linalg.norm(self.nodes[node] - p))
        P = self.nodes[self.elements]
        diag = np.maximum(np.linalg.norm(P[:, 2] - P[:, 0], axis=1), np.linalg.norm(P[:, 3] - P[:, 1], axis=1))
        tol = 0.5 * float(diag[np.any(self.elements == node, axis=1)].max())
        if d > tol:
            raise MeshError(f"{what}: not on the plate; the nearest node {node} at "
                            f"{np.round(self.nodes[node], 6).tolist()} is {d:.3g} m away, more than half the largest "
                            f"diagonal of its elements ({tol:.3g} m)")
        return node


#: the admissible plate thickness: at least THIN times the plate's extent, at most THICK times
#: its longest element edge
THIN, THICK = 1e-6, 10.0


def check_thickness(thickness, nodes, elements):
    """MeshError unless THIN * (the plate's extent) <= H <= THICK * (its longest element edge):
    a thinner plate has a singular stiffness in double precision, a thicker one is a block,
    not a plate. [m]"""
    size = float(np.ptp(nodes, axis=0).max())
    P = nodes[elements]
    edge = float(np.linalg.norm(P - np.roll(P, -1, axis=1), axis=2).max())
    if thickness < THIN * size:
        raise MeshError(f"thickness = {thickness:g} m: too thin for a plate {size:g} m across (at least "
                        f"{THIN:g} times its size, {THIN * size:.3g} m)")
    if thickness > THICK * edge:
        raise MeshError(f"thickness = {thickness:g} m: too thick for elements of at most {edge:g} m (at most "
                        f"{THICK:g} times the longest element edge, {THICK * edge:.3g} m)")


# -- memory ------------------------------------------------------------------------
def available_memory():
    """Bytes of memory available to this process (MemAvailable, capped by a cgroup limit),
    or None when the system does not say."""
    avail = None
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    avail = int(line.split()[1]) * 1024
                    break
    except (OSError, ValueError):
        pass
    if avail is None:
        try:
            import os
            avail = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        except (ValueError, OSError, AttributeError):
            return None
    for path in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            with open(path, encoding="ascii") as fh:
                text = fh.read().strip()
            if text.isdigit():
                avail = min(avail, int(text))
        except OSError:
            pass
    return avail


def mesh_bytes(n_nodes, n_elements):
    """Memory of a mesh's own arrays: nodes, e0, connectivity and J. [bytes]"""
    return 8 * (15 * n_nodes + 40 * n_elements)


def model_bytes(n_nodes, n_elements, n_points=32):
    """A lower bound of the memory a serial model needs to assemble and solve: the mesh, the
    quadrature tables (141 numbers per point), the element-to-coordinate map, the CSR tangent
    (about 9 neighbouring nodes per node, 12 x 12 values and column indices per pair) with its
    scatter map, and a few coordinate vectors. The factorisation comes on top. [bytes]"""
    tables = 8 * n_elements * (141 * n_points + 48)
    dofs = 8 * n_elements * (48 + 4 * 12 * 4)
    matrix = 9 * n_nodes * 144 * 12
    vectors = 10 * 8 * 12 * n_nodes
    return mesh_bytes(n_nodes, n_elements) + tables + dofs + matrix + vectors


def _gb(n):
    return f"{n / 1e9:.3g} GB"


def check_memory(needed, what, available=None, remedy="use a coarser mesh"):
    """Raise MeshError when ``needed`` bytes exceed the available memory."""
    available = available_memory() if available is None else available
    if available is not None and needed > available:
        raise MeshError(f"{what} needs at least {_gb(needed)} of memory but {_gb(available)} are available; "
                        f"{remedy} (or check_memory=False / --no-memory-check to try anyway)")


def check_mesh_memory(n_nodes, n_elements):
    check_memory(mesh_bytes(n_nodes, n_elements), f"a mesh of {n_elements} elements and {n_nodes} nodes")


def _positive(name, v):
    """A finite positive number [m], or MeshError naming it."""
    try:
        f = float(v)
    except (TypeError, ValueError):
        raise MeshError(f"{name} = {v!r}: expected a number in m") from None
    if not np.isfinite(f):
        raise MeshError(f"{name} = {v!r}: must be finite")
    if f <= 0:
        raise MeshError(f"{name} = {v!r}: must be a positive length in m")
    return f


def _check_counts(nx, ny):
    for name, n in (("nx", nx), ("ny", ny)):
        if isinstance(n, bool) or not isinstance(n, (int, float, np.integer, np.floating)) or n != int(n) or n < 1:
            raise MeshError(f"{name} = {n!r}: a mesh needs at least one element in each direction")


def _grid_elements(nx, ny):
    """Connectivity of an nx x ny grid, node (i, j) -> j (nx + 1) + i, elements row by row."""
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="xy")
    n0 = (j * (nx + 1) + i).ravel()
    return np.stack([n0, n0 + 1, n0 + nx + 2, n0 + nx + 1], axis=1)


def rectangle(lx, ly, nx, ny, thickness, origin=(0.0, 0.0, 0.0), x=None, y=None, check_memory=True):
    """Flat rectangular plate [0, lx] x [0, ly] (shifted by ``origin``) in the xy-plane. [m]

    Node (i, j) at x = i lx/nx, y = j ly/ny has index j (nx + 1) + i; elements are numbered
    row by row with nodes counter-clockwise from (-1, -1). ``x`` / ``y`` optionally give the
    grid lines explicitly (unequal elements); then ``lx``/``nx`` (``ly``/``ny``) are ignored.
    A mesh larger than the available memory raises MeshError before anything is allocated
    (``check_memory=False`` skips the check).
    """
    if x is None:
        _check_counts(nx, 1)
        lx = _positive("lx", lx)
    if y is None:
        _check_counts(1, ny)
        ly = _positive("ly", ly)
    if check_memory:
        cx = int(nx) if x is None else len(x) - 1
        cy = int(ny) if y is None else len(y) - 1
        check_mesh_memory((cx + 1) * (cy + 1), cx * cy)
    if x is None:
        x = np.linspace(0.0, lx, int(nx) + 1)
    if y is None:
        y = np.linspace(0.0, ly, int(ny) + 1)
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if len(x) < 2 or len(y) < 2 or np.any(np.diff(x) <= 0) or np.any(np.diff(y) <= 0) or not (
            np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise MeshError("grid lines x and y must be finite and strictly increasing with at least 2 entries")
    thickness = _positive("thickness", thickness)
    if not np.all(np.isfinite(origin)) or np.shape(origin) != (3,):
        raise MeshError(f"origin = {origin!r}: expected three finite numbers")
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


def quad_mesh(nodes, elements, thickness, normal=(0.0, 0.0, 1.0), check_memory=True):
    """A general (distorted, possibly warped) quadrilateral mesh from nodes and elements.

    The nodal gradient coordinates are the global frame (r_x = e1, r_y = e2, r_z = e3), and
    each element's ``J`` comes from its bilinear geometry at the node: the parametric edge
    tangents and H/2 times the unit normal. Neighbouring elements then share an edge exactly.

    Elements are oriented consistently (:func:`orient`): any element given clockwise is
    renumbered (a, b, c, d) -> (a, d, c, b) so that neighbours run through their shared edges in
    opposite directions, and each connected piece faces ``normal`` (default +z; a piece
    perpendicular to it keeps the orientation of its first element). ``mesh.reoriented`` lists
    the renumbered elements. A mesh that cannot be oriented (an edge shared by three or more
    elements, a Moebius strip) raises MeshError naming the elements.
    """
    nodes = np.asarray(nodes, dtype=float)
    if nodes.ndim == 2 and nodes.shape[1] == 2:
        nodes = np.column_stack([nodes, np.zeros(len(nodes))])
    if nodes.ndim != 2 or nodes.shape[1] != 3:
        raise MeshError(f"nodes: expected shape (n_nodes, 2 or 3), got {nodes.shape}")
    elements = np.asarray(elements)
    if elements.ndim != 2 or elements.shape[1] != 4 or len(elements) == 0:
        raise MeshError(f"elements: expected shape (n_elem >= 1, 4), got {elements.shape}")
    if not np.issubdtype(elements.dtype, np.integer):
        raise MeshError("elements: node indices must be integers")
    thickness = _positive("thickness", thickness)
    if elements.min() < 0 or elements.max() >= len(nodes):
        raise MeshError(f"elements: node index out of range 0..{len(nodes) - 1}")
    if not np.all(np.isfinite(nodes)):
        raise MeshError("nodes: coordinates must be finite")
    if check_memory:
        check_mesh_memory(len(nodes), len(elements))
    given = elements.astype(np.int64)
    elements, flipped = orient(nodes, given, normal)
    P = nodes[elements]  # (ne, 4, 3)
    mean_normal = _element_normals(nodes, elements)
    # bilinear map X(xi, eta) = sum N_n P_n; derivatives at the 4 nodes
    from .shape import NODE_XI
    J = np.zeros((len(elements), 4, 3, 3))
    for n, (s, t) in enumerate(NODE_XI):
        dN_ds = 0.25 * NODE_XI[:, 0] * (1 + NODE_XI[:, 1] * t)
        dN_dt = 0.25 * NODE_XI[:, 1] * (1 + NODE_XI[:, 0] * s)
        a1 = np.einsum("n,enc->ec", dN_ds, P)
        a2 = np.einsum("n,enc->ec", dN_dt, P)
        normal_n = np.cross(a1, a2)
        area = np.linalg.norm(normal_n, axis=1)
        bad = area <= 1e-14 * np.linalg.norm(a1, axis=1) ** 2
        if np.any(bad):
            raise MeshError(f"elements {np.flatnonzero(bad)[:5].tolist()}: degenerate or self-intersecting "
                            "quadrilateral (zero Jacobian at a node)")
        folded = np.einsum("ec,ec->e", normal_n, mean_normal) <= 1e-12 * area * np.linalg.norm(mean_normal, axis=1)
        if np.any(folded):
            k = int(np.flatnonzero(folded)[0])
            raise MeshError(f"element {k} (nodes {given[k].tolist()}): self-intersecting (bow-tie) or non-convex "
                            f"quadrilateral: the Jacobian of its map changes sign at its node {int(elements[k, n])}; "
                            "give its nodes in order around the element (a convex quadrilateral)")
        J[:, n, :, 0] = a1
        J[:, n, :, 1] = a2
        J[:, n, :, 2] = 0.5 * thickness * normal_n / area[:, None]
    e0 = np.zeros((len(nodes), 4, 3))
    e0[:, 0] = nodes
    e0[:, 1:] = np.eye(3)
    mesh = Mesh(nodes, elements, thickness, e0, J)
    mesh.reoriented = flipped
    return mesh


def _element_normals(nodes, elements):
    """Area-weighted normals of the bilinear quadrilaterals (diagonal cross product / 2)."""
    P = nodes[elements]
    return 0.5 * np.cross(P[:, 2] - P[:, 0], P[:, 3] - P[:, 1])


def orient(nodes, elements, normal=(0.0, 0.0, 1.0)):
    """Consistently oriented connectivity: (elements, indices of the elements renumbered).

    Neighbours must run through a shared edge in opposite directions; an element that does not
    is renumbered (a, b, c, d) -> (a, d, c, b) (same first node, reversed sense). Each connected
    piece is then turned to face ``normal`` (the sum of its area normals has a positive
    component along it); a piece perpendicular to ``normal`` keeps the sense of its first
    element. Raises MeshError for an edge shared by more than two elements or a piece that
    cannot be oriented (Moebius strip), naming the elements.
    """
    import scipy.sparse as sp
    from scipy.sparse.csgraph import breadth_first_order, connected_components

    elements = np.asarray(elements, dtype=np.int64)
    ne, nn = len(elements), len(nodes)
    a = elements.ravel()
    b = np.roll(elements, -1, axis=1).ravel()
    key = np.minimum(a, b) * nn + np.maximum(a, b)
    forward = a < b
    owner = np.repeat(np.arange(ne), 4)
    order = np.argsort(key, kind="stable")
    key_s, fwd_s, own_s = key[order], forward[order], owner[order]
    starts = np.flatnonzero(np.r_[True, key_s[1:] != key_s[:-1]])
    counts = np.diff(np.r_[starts, len(key_s)])
    if np.any(counts > 2):
        k = starts[np.argmax(counts > 2)]
        els = sorted(set(own_s[k:k + counts[np.argmax(counts > 2)]].tolist()))
        n1, n2 = divmod(int(key_s[k]), nn)
        raise MeshError(f"elements {els}: share the edge between nodes {n1} and {n2} (more than two elements "
                        "on one edge); a plate mesh needs each edge in at most two elements")
    pair = starts[counts == 2]
    e1, e2 = own_s[pair], own_s[pair + 1]
    if np.any(e1 == e2):
        bad = int(e1[np.argmax(e1 == e2)])
        raise MeshError(f"element {bad}: uses one edge twice (folded quadrilateral)")
    same = fwd_s[pair] == fwd_s[pair + 1]  # same direction: exactly one of the two must be renumbered
    flip = np.zeros(ne, dtype=bool)
    if len(pair):
        # graph of neighbours; the value says whether the pair keeps (1) or toggles (2) the sense
        g = sp.coo_matrix((same + 1.0, (e1, e2)), shape=(ne, ne)).tocsr()
        g = (g + g.T).tocsr()
        n_comp, label = connected_components(g, directed=False)
        _, roots = np.unique(label, return_index=True)
        f = [False] * ne
        for root in roots:
            seq, pred = breadth_first_order(g, int(root), directed=False, return_predecessors=True)
            if len(seq) < 2:
                continue
            kids = seq[1:]
            toggle = (np.asarray(g[kids, pred[kids]]).ravel() == 2.0).tolist()
            for node, p, tg in zip(kids.tolist(), pred[kids].tolist(), toggle):
                f[node] = f[p] ^ tg
        flip = np.array(f, dtype=bool)
        bad = flip[e1] ^ flip[e2] != same
        if np.any(bad):
            k = int(np.argmax(bad))
            comp = np.flatnonzero(label == label[e1[k]])
            raise MeshError(f"elements {comp[:8].tolist()}{' ...' if len(comp) > 8 else ''}: cannot be oriented "
                            f"consistently (a Moebius-like strip; conflict at elements {int(e1[k])} and {int(e2[k])})")
    else:
        n_comp, label = ne, np.arange(ne)
    out = elements.copy()
    out[flip] = out[flip][:, [0, 3, 2, 1]]
    ref = np.asarray(normal, dtype=float)
    if ref.shape != (3,) or not np.all(np.isfinite(ref)) or not np.linalg.norm(ref) > 0:
        raise MeshError(f"normal = {normal!r}: expected a non-zero vector of three finite numbers")
    nrm = _element_normals(nodes, out)
    along = np.bincount(label, weights=nrm @ ref, minlength=n_comp)
    size = np.bincount(label, weights=np.linalg.norm(nrm, axis=1), minlength=n_comp) * np.linalg.norm(ref)
    turn = along < -1e-9 * size
    if np.any(turn):
        t = turn[label]
        out[t] = out[t][:, [0, 3, 2, 1]]
        flip ^= t
    return out, np.flatnonzero(flip)


def _surface_values(f, U, V, what):
    """f(U, V) as an array (U.shape + (3,)): f may return that or three arrays."""
    try:
        out = f(U, V)
    except MeshError:
        raise
    except Exception as exc:
        raise MeshError(f"surface_mesh: {what} failed at the grid points: {type(exc).__name__}: {exc}") from None
    return _points(out, U.shape, what)


def _points(out, shape, what):
    """A map's output as an array shape + (3,) of finite numbers, or MeshError naming ``what``."""
    try:
        out = np.asarray(out, dtype=float)
    except (TypeError, ValueError):
        raise MeshError(f"surface_mesh: {what} did not return numbers") from None
    shape = tuple(shape)
    if out.shape == (3,) + shape:
        out = np.moveaxis(out, 0, -1)
    if out.shape != shape + (3,):
        raise MeshError(f"surface_mesh: {what} returned shape {out.shape} for {int(np.prod(shape))} points: "
                        f"expected {shape + (3,)} (x, y, z per point) or three arrays")
    if not np.all(np.isfinite(out)):
        raise MeshError(f"surface_mesh: {what} is not finite at some grid point")
    return out


def surface_mesh(X, u, v, thickness, derivatives=None, check_memory=True):
    """Curved reference from a map: the mid-surface X(u, v) -> (x, y, z) [m] over the grid
    lines ``u`` and ``v`` (1D, strictly increasing). Node (i, j) at X(u_i, v_j) has index
    j len(u) + i; elements are numbered row by row, as in :func:`rectangle`.

    The nodal frames are those of the surface itself: r_x = X_u / |X_u|, r_z the unit normal
    X_u x X_v / |X_u x X_v|, r_y = r_z x r_x. ``J`` carries the metric, so that the element's
    parametric derivatives at each of its nodes are exact: dr/dxi = X_u du / 2 and dr/deta =
    X_v dv / 2 (du, dv the element's grid spacing), i.e. J[0, 0] = |X_u| du / 2, J[0, 1] =
    (X_v . r_x) dv / 2, J[1, 1] = (X_v . r_y) dv / 2, J[2, 2] = H / 2. The parametrisation need
    not be orthogonal. ``derivatives(U, V)`` -> (X_u, X_v) gives the tangents exactly; without
    it they come from fourth-order central differences of X with a step of 1e-3 of the local
    grid spacing (relative error about 1e-11 for smooth maps). A map whose tangents vanish or
    are parallel at a node (a pole) is refused, naming the node."""
    try:
        u = np.asarray(u, dtype=float).ravel()
        v = np.asarray(v, dtype=float).ravel()
    except (TypeError, ValueError):
        raise MeshError("surface_mesh: u and v must be 1D arrays of numbers") from None
    for name, g in (("u", u), ("v", v)):
        if len(g) < 2 or not np.all(np.isfinite(g)) or np.any(np.diff(g) <= 0):
            raise MeshError(f"surface_mesh: {name} must be finite and strictly increasing with at least 2 entries")
    thickness = _positive("thickness", thickness)
    nu, nv = len(u) - 1, len(v) - 1
    if check_memory:
        check_mesh_memory((nu + 1) * (nv + 1), nu * nv)
    U, V = np.meshgrid(u, v, indexing="xy")
    nodes = _surface_values(X, U, V, "X(u, v)").reshape(-1, 3)
    if derivatives is not None:
        try:
            Xu, Xv = derivatives(U, V)
        except (TypeError, ValueError) as exc:
            raise MeshError(f"surface_mesh: derivatives(u, v) must return (X_u, X_v): {exc}") from None
        Xu, Xv = _points(Xu, U.shape, "X_u"), _points(Xv, U.shape, "X_v")
    else:
        du = np.minimum(np.r_[np.diff(u), np.inf], np.r_[np.inf, np.diff(u)])[None, :] * 1e-3 + 0 * V
        dv = np.minimum(np.r_[np.diff(v), np.inf], np.r_[np.inf, np.diff(v)])[:, None] * 1e-3 + 0 * U

        def central(dU, dV, h):
            f = [_surface_values(X, U + k * dU, V + k * dV, "X(u, v)") for k in (-2, -1, 1, 2)]
            return (f[0] - 8 * f[1] + 8 * f[2] - f[3]) / (12 * h[..., None])
        Xu = central(du, 0 * du, du)
        Xv = central(0 * dv, dv, dv)
    Xu, Xv = Xu.reshape(-1, 3), Xv.reshape(-1, 3)
    a = np.linalg.norm(Xu, axis=1)
    n = np.cross(Xu, Xv)
    area = np.linalg.norm(n, axis=1)
    scale = np.maximum(a * np.linalg.norm(Xv, axis=1), 1e-300)
    bad = np.flatnonzero(~(area > 1e-10 * scale))
    if len(bad):
        k = int(bad[0])
        raise MeshError(f"surface_mesh: at node {k} (u = {U.ravel()[k]:.6g}, v = {V.ravel()[k]:.6g}) the tangents "
                        "X_u and X_v vanish or are parallel (a pole or a fold): the map has no normal there")
    rx = Xu / a[:, None]
    rz = n / area[:, None]
    ry = np.cross(rz, rx)
    e0 = np.stack([nodes, rx, ry, rz], axis=1)
    elements = _grid_elements(nu, nv)
    de_u = np.diff(u)[np.arange(nu * nv) % nu][:, None]  # (e, 1): each element's spacing
    de_v = np.diff(v)[np.arange(nu * nv) // nu][:, None]
    J = np.zeros((nu * nv, 4, 3, 3))
    J[:, :, 0, 0] = a[elements] * de_u / 2
    J[:, :, 0, 1] = np.einsum("enk,enk->en", Xv[elements], rx[elements]) * de_v / 2
    J[:, :, 1, 1] = np.einsum("enk,enk->en", Xv[elements], ry[elements]) * de_v / 2
    J[:, :, 2, 2] = thickness / 2
    mesh = Mesh(nodes, elements, thickness, e0, J)
    mesh.grid = (len(u), len(v))
    return mesh


def cylindrical_panel(radius, angle, length, n_arc, n_len, thickness, check_memory=True):
    """Curved reference: a cylindrical panel of ``radius`` [m], opening ``angle`` [rad] about
    the y-axis, axial ``length`` [m]. The curvature lives in the initial nodal gradients:
    r_x is the unit arc tangent, r_y = e2, r_z the unit outward normal (x = arc length)."""
    _check_counts(n_arc, n_len)
    radius, length = _positive("radius", radius), _positive("length", length)
    try:
        angle = float(angle)
    except (TypeError, ValueError):
        raise MeshError(f"angle = {angle!r}: expected a number in rad") from None
    if not (np.isfinite(angle) and 0 < angle <= 2 * np.pi):
        raise MeshError(f"angle = {angle!r}: must lie in (0, 2 pi] rad")
    _check_counts(n_arc, n_len)
    phi = np.linspace(0.0, angle, int(n_arc) + 1) - angle / 2
    return surface_mesh(lambda p, y: (radius * np.sin(p), y, radius * np.cos(p)), phi,
                        np.linspace(0.0, length, int(n_len) + 1), thickness,
                        derivatives=lambda p, y: ((radius * np.cos(p), 0 * p, -radius * np.sin(p)),
                                                  (0 * p, 1 + 0 * p, 0 * p)),
                        check_memory=check_memory)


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
    r = np.linspace(inner_radius, outer_radius, int(n_radial) + 1)
    theta = np.linspace(0.0, angle, int(n_angle) + 1)
    return surface_mesh(lambda a, t: (a * np.cos(t), a * np.sin(t), 0 * a), r, theta, thickness,
                        derivatives=lambda a, t: ((np.cos(t), np.sin(t), 0 * a), (-a * np.sin(t), a * np.cos(t), 0 * a)))
