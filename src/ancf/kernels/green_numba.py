"""Shared helpers of the compiled kernels: the fused multiply-add setting, the gradient of a
field along shape-function derivatives, and the symmetric finish of an element tangent."""
import numba as nb

#: Fused multiply-add only: a*b + c in one rounding, no reordering of sums (IEEE otherwise).
FMA = {"contract"}


def inlined(fn):
    """``fn`` compiled once as a function of its own that LLVM inlines into each kernel calling
    it (``forceinline``). numba's own inlining (``inline="always"``) types and lowers the body
    again at every call site of every kernel; for the assumed-shear and director stages that
    was most of the kernels' compile time, and the LLVM-inlined form runs as fast (measured)."""
    return nb.njit(forceinline=True, fastmath=FMA)(fn)


@nb.njit(fastmath=FMA, cache=True)
def solve_small(A, B):
    """X = A^-1 B (n, m) for a small square A (n, n), by Gaussian elimination with partial
    pivoting; A and B are left unchanged. For the n_a x n_a systems of the enhanced modes:
    numba's np.linalg.solve wraps LAPACK with checks and copies that took about 10 s to compile
    in each kernel using it (measured). Returns X and False for an exactly singular A (a raise
    inside a parallel loop does not reach Python intact: the callers set a status instead)."""
    n, m = B.shape
    M = A.copy()
    X = B.copy()
    for k in range(n):
        p = k
        for i in range(k + 1, n):
            if abs(M[i, k]) > abs(M[p, k]):
                p = i
        if M[p, k] == 0.0:
            return X, False
        if p != k:
            for j in range(n):
                M[k, j], M[p, j] = M[p, j], M[k, j]
            for j in range(m):
                X[k, j], X[p, j] = X[p, j], X[k, j]
        for i in range(k + 1, n):
            g = M[i, k] / M[k, k]
            for j in range(k, n):
                M[i, j] -= g * M[k, j]
            for j in range(m):
                X[i, j] -= g * X[k, j]
    for k in range(n - 1, -1, -1):
        for j in range(m):
            acc = X[k, j]
            for i in range(k + 1, n):
                acc -= M[k, i] * X[i, j]
            X[k, j] = acc / M[k, k]
    return X, True


@nb.njit(inline="always")
def gradient(u, T, el, q, out):
    """out[c, j] = sum_k u[el, k, c] T[el, q, k, j]: the gradient of the displacement u along
    the three directions of the shape-function derivatives T (dS/dX, or dS/dxi)."""
    for c in range(3):
        for j in range(3):
            acc = 0.0
            for k in range(16):
                acc += u[el, k, c] * T[el, q, k, j]
            out[c, j] = acc


@nb.njit(inline="always")
def finish_tangent(K, Kg, el):
    """K[el] += Kg (x) I_3, then mirror the upper triangle."""
    for k in range(16):
        for m in range(k, 16):
            g = Kg[k, m]
            for c in range(3):
                K[el, 3 * k + c, 3 * m + c] += g
    for a in range(48):
        for b in range(a + 1, 48):
            K[el, b, a] = K[el, a, b]
