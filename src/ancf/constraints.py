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
