"""Degree-of-freedom map, gather/scatter and the CSR pattern, built once per mesh.

The global matrix is stored in CSR with 12 x 12 node blocks: the pattern and the map from
every element-matrix row and node block to its place in ``data`` are computed once, and
re-assembly only writes values (a compiled scatter, or one ``bincount`` without numba).
"""
import numpy as np
import scipy.sparse as sp

try:
    from .kernels.csr_numba import fill_indices, scatter_blocks, scatter_kron3
except ImportError:  # pragma: no cover - depends on the installation
    fill_indices = scatter_blocks = scatter_kron3 = None


#: elements per block where a model is processed in pieces (loads of large models, PETSc ranks)
BLOCK = 16384


def element_blocks(indices):
    """Consecutive pieces of ``indices`` (element numbers) of at most BLOCK elements each."""
    indices = np.asarray(indices)
    return [b for b in np.array_split(indices, max(1, -(-len(indices) // BLOCK))) if len(b)]


def node_pairs(elements, n_nodes):
    """Sorted keys i n_nodes + j of every node pair (i, j) that shares an element (i = j included)."""
    return np.unique((np.repeat(elements, 4, axis=1) * n_nodes + np.tile(elements, (1, 4))).ravel())


class DofMap:
    """Element-to-global coordinate map for a mesh (global index 12 node + 3 slot + c)."""

    def __init__(self, mesh):
        self.n_dof = mesh.n_dof
        self.elements = mesh.elements
        local = np.arange(12)
        self.dofs = (12 * mesh.elements[:, :, None] + local).reshape(-1, 48)  # (e, 48)
        self._pattern = None

    def gather(self, e):
        """Element coordinates from the global vector. Shape: (n_dof,) -> (e, 16, 3)."""
        return np.asarray(e)[self.dofs].reshape(-1, 16, 3)

    def scatter_vector(self, f_el):
        """Sum element vectors (e, 16, 3) or (e, 48) into a global vector (n_dof,)."""
        return np.bincount(self.dofs.ravel(), weights=np.asarray(f_el).ravel(), minlength=self.n_dof)

    def _build_pattern(self):
        el = self.elements
        n_nodes = self.n_dof // 12
        key = node_pairs(el, n_nodes)  # node adjacency: sorted unique neighbours of each node
        ni, nj = key // n_nodes, key % n_nodes
        node_ptr = np.zeros(n_nodes + 1, dtype=np.int64)
        np.add.at(node_ptr, ni + 1, 1)
        node_ptr = np.cumsum(node_ptr)
        deg = np.diff(node_ptr)
        # full CSR: rows 12 i + r have 12 deg_i entries, block p of row i covers node nj[p]
        row_ptr = (144 * node_ptr[:-1, None] + 12 * deg[:, None] * np.arange(12)).ravel()
        indptr = np.append(row_ptr, 144 * node_ptr[-1])
        p_local = np.arange(len(key)) - node_ptr[ni]  # position of block within its node row
        index_type = np.int32 if 144 * len(key) < 2**31 else np.int64
        indices = np.empty(144 * len(key), dtype=index_type)
        if fill_indices is not None:
            fill_indices(node_ptr, nj.astype(index_type), indices)
        else:
            cols_block = (12 * nj[:, None] + np.arange(12)).astype(index_type)  # (blocks, 12)
            rows_of_block = np.repeat(np.arange(n_nodes), deg)
            for r in range(12):
                start = (row_ptr.reshape(n_nodes, 12)[rows_of_block, r] + 12 * p_local)[:, None] + np.arange(12)
                indices[start] = cols_block
        # element row (e, a, r) and node block b -> data index of the block's first column
        blk = np.searchsorted(key, (el[:, :, None] * n_nodes + el[:, None, :]).ravel()).reshape(-1, 4, 4)
        pos_b = p_local[blk]  # (e, 4, 4)
        base = row_ptr.reshape(n_nodes, 12)[el]  # (e, 4 a, 12 r)
        bslot = base[:, :, :, None] + 12 * pos_b[:, :, None, :]  # (e, a, r, b)
        self._pattern = (indptr, indices, bslot)

    @property
    def pattern(self):
        """(indptr, indices, bslot) of the global CSR matrix; entry (12 a + r, 12 b + c) of element
        e sits at data index bslot[e, a, r, b] + c. Shape of bslot: (e, 4, 12, 4)."""
        if self._pattern is None:
            self._build_pattern()
        return self._pattern

    def _csr(self, data):
        indptr, indices, _ = self.pattern
        return sp.csr_matrix((data, indices, indptr), shape=(self.n_dof, self.n_dof))

    def scatter_matrix(self, K_el):
        """Assemble element matrices (e, 48, 48) into a global CSR matrix (n_dof x n_dof)."""
        _, indices, bslot = self.pattern
        K_el = np.ascontiguousarray(K_el, dtype=float)
        if scatter_blocks is None:
            slot = bslot[..., None] + np.arange(12)  # (e, a, r, b, c)
            return self._csr(np.bincount(slot.ravel(), weights=K_el.ravel(), minlength=len(indices)))
        data = np.zeros(len(indices))
        scatter_blocks(bslot, K_el, data)
        return self._csr(data)

    def block_matrix(self, K16):
        """Assemble (e, 16, 16) matrices that act as K16 (x) I_3 (the mass matrix)."""
        K16 = np.ascontiguousarray(K16, dtype=float)
        if scatter_kron3 is not None:
            data = np.zeros(len(self.pattern[1]))
            scatter_kron3(self.pattern[2], K16, data)
            return self._csr(data)
        ne = len(K16)
        K = np.zeros((ne, 16, 3, 16, 3))
        for c in range(3):
            K[:, :, c, :, c] = K16
        return self.scatter_matrix(K.reshape(ne, 48, 48))
