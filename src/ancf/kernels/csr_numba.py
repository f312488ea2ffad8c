"""Compiled helpers of the fixed CSR pattern: its column indices, the scatter of element
matrices into its ``data``, and its restriction to the free coordinates.

``bslot[e, a, r, b]`` is the data index of row ``12 a + r`` of element ``e`` at the first column
of node block ``b``; the 12 columns of a node block are consecutive in CSR, so one index per
(row, block) replaces one per entry (12x less index memory than a full slot map).
Serial, in element order: the same sums in the same order as ``bincount`` over a full slot map.
"""
import numba as nb
import numpy as np


@nb.njit(cache=True)
def scatter_blocks(bslot, K_el, data):
    """data[bslot[e, a, r, b] + c] += K_el[e, 12 a + r, 12 b + c]. Shapes: (e, 4, 12, 4), (e, 48, 48)."""
    for e in range(K_el.shape[0]):
        for a in range(4):
            for r in range(12):
                row = 12 * a + r
                for b in range(4):
                    s = bslot[e, a, r, b]
                    for c in range(12):
                        data[s + c] += K_el[e, row, 12 * b + c]


@nb.njit(cache=True)
def scatter_kron3(bslot, K16, data):
    """Scatter K16 (x) I_3: entry (3 k + c, 3 m + c) of element e gets K16[e, k, m] (k = 4 a + s)."""
    for e in range(K16.shape[0]):
        for a in range(4):
            for r in range(12):
                k = 4 * a + r // 3
                c = r % 3
                for b in range(4):
                    s = bslot[e, a, r, b] + c
                    for sm in range(4):
                        data[s + 3 * sm] += K16[e, k, 4 * b + sm]


@nb.njit(cache=True)
def fill_indices(node_ptr, nj, indices):
    """CSR column indices of the 12 x 12 node-block pattern: the 12 rows of node i all list the
    columns 12 nj[p] + c of its blocks p = node_ptr[i] .. node_ptr[i + 1] - 1 in order."""
    for i in range(len(node_ptr) - 1):
        p0 = node_ptr[i]
        deg = node_ptr[i + 1] - p0
        pos = 144 * p0
        for r in range(12):
            for p in range(p0, p0 + deg):
                col = 12 * nj[p]
                for c in range(12):
                    indices[pos] = col + c
                    pos += 1


@nb.njit(cache=True)
def restrict(indptr, indices, new_index):
    """The entries of CSR (indptr, indices) whose row and column both have new_index >= 0:
    their positions ``take`` in data, and the restricted pattern in the new numbering."""
    n_new = 0
    for i in range(len(indptr) - 1):
        if new_index[i] >= 0:
            n_new += 1
    ptr = np.zeros(n_new + 1, dtype=np.int64)
    count = 0
    for i in range(len(indptr) - 1):
        if new_index[i] >= 0:
            for p in range(indptr[i], indptr[i + 1]):
                if new_index[indices[p]] >= 0:
                    count += 1
            ptr[new_index[i] + 1] = count
    take = np.empty(count, dtype=np.int64)
    out = np.empty(count, dtype=new_index.dtype)
    pos = 0
    for i in range(len(indptr) - 1):
        if new_index[i] >= 0:
            for p in range(indptr[i], indptr[i + 1]):
                j = new_index[indices[p]]
                if j >= 0:
                    take[pos] = p
                    out[pos] = j
                    pos += 1
    return take, ptr, out


@nb.njit(cache=True)
def upper_triangle(indptr, indices, data):
    """The upper triangle (diagonal included) of a CSR matrix with sorted indices, as CSR arrays."""
    n = len(indptr) - 1
    ptr = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        c = 0
        for p in range(indptr[i], indptr[i + 1]):
            if indices[p] >= i:
                c += 1
        ptr[i + 1] = ptr[i] + c
    out_i = np.empty(ptr[n], dtype=indices.dtype)
    out_d = np.empty(ptr[n], dtype=data.dtype)
    pos = 0
    for i in range(n):
        for p in range(indptr[i], indptr[i + 1]):
            if indices[p] >= i:
                out_i[pos] = indices[p]
                out_d[pos] = data[p]
                pos += 1
    return ptr, out_i, out_d
