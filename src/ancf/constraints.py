"""Fixed and prescribed coordinates by name; reduction of the system to the free coordinates."""
import numpy as np
import scipy.sparse as sp

from .errors import ConstraintError

try:
    from .kernels.csr_numba import restrict
except ImportError:  # pragma: no cover - depends on the installation
    restrict = None

#: Coordinate names of one node, in slot order (Eq. 2): offset = 3 slot + component.
NAMES = ("r1", "r2", "r3", "rx1", "rx2", "rx3", "ry1", "ry2", "ry3", "rz1", "rz2", "rz3")
_GROUPS = {"r": NAMES[0:3], "rx": NAMES[3:6], "ry": NAMES[6:9], "rz": NAMES[9:12], "all": NAMES}


def coordinate_offsets(names):
    """Offsets (0..11) of coordinate ``names`` within a node; groups r, rx, ry, rz, all allowed."""
    if isinstance(names, str):
        names = [names]
    out = []
    for n in names:
        for m in _GROUPS.get(n, (n,)):
            if m not in NAMES:
                raise ConstraintError(f"coordinate name {m!r}: expected one of {' '.join(NAMES)} "
                                      f"or a group {', '.join(_GROUPS)}")
            out.append(NAMES.index(m))
    return sorted(set(out))


def node_dofs(nodes, names, n_nodes):
    """Global indices 12 node + offset for every node and named coordinate."""
    nodes = np.atleast_1d(np.asarray(nodes))
    if nodes.size == 0:
        raise ConstraintError("constraint: the node selection is empty")
    if not np.issubdtype(nodes.dtype, np.integer):
        raise ConstraintError("constraint: nodes must be integer indices")
    if nodes.min() < 0 or nodes.max() >= n_nodes:
        bad = nodes[(nodes < 0) | (nodes >= n_nodes)]
        raise ConstraintError(f"constraint: node(s) {bad[:5].tolist()} do not exist (0..{n_nodes - 1})")
    return (12 * nodes[:, None] + np.asarray(coordinate_offsets(names))[None, :]).ravel()


def symmetry_coordinates(e0, nodes, normal, tol=1e-8):
    """The coordinates (global indices) a symmetry plane fixes: the plane through ``nodes`` with
    ``normal`` along a coordinate axis k, in the nodal coordinates e0 (n_nodes, 12). Mirrored
    about the plane the motion is the same, so on it r_k = const, a gradient slot along the
    normal keeps its other two components at zero (its material direction flips), and a slot in
    the plane keeps its component k at zero. ConstraintError for an oblique normal, nodes off
    one plane, or a slot neither along nor across the normal (naming the node): those would
    need linear constraints, which the model does not have."""
    n = np.asarray(normal, dtype=float).ravel()
    if n.shape != (3,) or not np.all(np.isfinite(n)) or not np.linalg.norm(n) > 0:
        raise ConstraintError(f"symmetry plane: normal = {normal!r}: expected three finite numbers, not all zero")
    n = n / np.linalg.norm(n)
    k = int(np.argmax(np.abs(n)))
    if abs(n[k]) < 1.0 - tol:
        raise ConstraintError(f"symmetry plane: normal {np.round(n, 6).tolist()} is oblique to the coordinate axes; "
                              "an oblique plane needs linear constraints between coordinates, which ancf does not "
                              "have: turn the model so that the plane's normal lies along x, y or z")
    nodes = np.atleast_1d(np.asarray(nodes))
    node_dofs(nodes, "r", e0.shape[0])  # the checks of a node selection
    X = e0[nodes, 0:3]
    size = max(float(np.ptp(e0[:, 0:3], axis=0).max()), 1e-300)
    off = np.abs(X[:, k] - X[0, k])
    if off.max() > tol * size:
        i = int(np.argmax(off))
        raise ConstraintError(f"symmetry plane: node {int(nodes[i])} lies {off[i]:.3g} off the plane "
                              f"{'xyz'[k]} = {X[0, k]:.6g} through node {int(nodes[0])}")
    dofs = []
    for node in nodes.tolist():
        dofs.append(12 * node + k)  # the position across the plane
        for slot in range(1, 4):
            g = e0[node, 3 * slot:3 * slot + 3]
            length = float(np.linalg.norm(g))
            c = abs(g[k]) / length if length > 0 else 0.0
            if c >= 1.0 - tol:  # along the normal: the in-plane components
                dofs += [12 * node + 3 * slot + j for j in range(3) if j != k]
            elif c <= tol:  # in the plane: the component across it
                dofs.append(12 * node + 3 * slot + k)
            else:
                raise ConstraintError(
                    f"symmetry plane: at node {node} the gradient {NAMES[3 * slot][:2]} is oblique to the plane "
                    f"({np.degrees(np.arcsin(min(c, 1.0))):.3g} degrees out of it): symmetry would need a linear "
                    "constraint between its components, which ancf does not have")
    return np.array(sorted(set(dofs)), dtype=np.int64)


class Reduction:
    """Restriction of the global CSR pattern to the free coordinates, computed once.

    ``take`` picks the free x free entries of the global ``data`` array in CSR order, so a
    reduced matrix costs one fancy-index per assembly (the pattern never changes).
    """

    def __init__(self, indptr, indices, free, n_dof):
        self.free = np.asarray(free)
        self.n_dof = n_dof
        if len(self.free) == n_dof and np.array_equal(self.free, np.arange(n_dof)):
            self.take, self.indices, self.indptr = None, indices, indptr  # nothing fixed: all of A
            return
        new_index = np.full(n_dof, -1, dtype=np.int32)
        new_index[self.free] = np.arange(len(self.free), dtype=np.int32)
        if restrict is not None:
            self.take, self.indptr, self.indices = restrict(indptr, indices, new_index)
            return
        is_free = new_index >= 0
        counts = np.diff(indptr)
        rows = np.repeat(np.arange(n_dof, dtype=np.int32), counts)
        keep = is_free[indices]
        keep &= is_free[rows]
        self.take = np.flatnonzero(keep)
        r = new_index[rows[self.take]]
        self.indices = new_index[indices[self.take]]
        self.indptr = np.concatenate([[0], np.cumsum(np.bincount(r, minlength=len(self.free)))])

    def matrix(self, A):
        """The free x free block of the global CSR matrix ``A`` (same pattern as assembled)."""
        n = len(self.free)
        data = A.data.copy() if self.take is None else A.data[self.take]
        return sp.csr_matrix((data, self.indices, self.indptr), shape=(n, n))


def rigid_body_modes(e):
    """Six infinitesimal rigid-body motions at configuration ``e``: translations, rotations.

    Shape: (n_dof,) -> (n_dof, 6). A rotation w x acts on positions and on every gradient.
    """
    X = np.asarray(e).reshape(-1, 4, 3)
    modes = np.zeros((X.shape[0], 4, 3, 6))
    for c in range(3):
        modes[:, 0, c, c] = 1.0
    for a in range(3):
        w = np.zeros(3)
        w[a] = 1.0
        modes[:, :, :, 3 + a] = np.cross(w, X)
    return modes.reshape(-1, 6)


def free_rigid_modes(e, fixed):
    """Number of rigid-body motions that the ``fixed`` coordinates leave unconstrained."""
    R = rigid_body_modes(e)
    sub = R[np.asarray(fixed, dtype=np.int64)]
    if sub.size == 0:
        return 6
    scale = np.linalg.norm(R, axis=0)
    s = np.linalg.svd(sub / scale, compute_uv=False)
    return 6 - int(np.sum(s > 1e-8 * max(s[0], 1e-300)))
