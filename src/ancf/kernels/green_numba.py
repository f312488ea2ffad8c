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
