"""Shape functions of Eq. 4: Hermite property, the printed formulas, Eq. 3 basis, derivatives."""
import numpy as np
import pytest

from ancf.shape import NODE_XI, shape_functions

LX, LY, LZ = 0.7, 0.3, 0.05


def eq4_as_printed(s, t, z, lx=LX, ly=LY, lz=LZ):
    """S1..S16 typed in from the paper (Eq. 4)."""
    return np.array([
        (-1 + s) * (1 - t) * (s**2 + s + t**2 + t - 2) / 8, lx * (1 - t) * (1 + s) * (-1 + s) ** 2 / 16,
        ly * (1 - s) * (t + 1) * (-1 + t) ** 2 / 16, lz * z * (-1 + s) * (-1 + t) / 8,
        (1 + s) * (-1 + t) * (s**2 - s + t**2 + t - 2) / 8, lx * (1 - s) * (-1 + t) * (1 + s) ** 2 / 16,
        ly * (1 + s) * (t + 1) * (-1 + t) ** 2 / 16, lz * z * (1 + s) * (1 - t) / 8,
        (1 + s) * (-t - 1) * (s**2 - s + t**2 - t - 2) / 8, lx * (-1 + s) * (t + 1) * (1 + s) ** 2 / 16,
        ly * (1 + s) * (-1 + t) * (t + 1) ** 2 / 16, lz * z * (1 + s) * (t + 1) / 8,
        (-1 + s) * (t + 1) * (s**2 + s + t**2 - t - 2) / 8, lx * (1 + s) * (t + 1) * (-1 + s) ** 2 / 16,
        ly * (-1 + s) * (1 - t) * (t + 1) ** 2 / 16, lz * z * (t + 1) * (1 - s) / 8,
    ])


def test_shape_functions_equal_eq4_as_printed():
    rng = np.random.default_rng(1)
    s, t, z = rng.uniform(-1, 1, (3, 50))
    S, _ = shape_functions(s, t, z, (LX, LY, LZ))
    np.testing.assert_allclose(S, eq4_as_printed(s, t, z).T, atol=1e-14)


def test_hermite_property_at_the_nodes():
    """S_{4n+s} gives 1 for slot s of node n and 0 otherwise, with d/dx = (2/l_x) d/dxi."""
    s, t = NODE_XI.T
    S, dS = shape_functions(s, t, np.zeros(4), (LX, LY, LZ))
    scale = np.array([2 / LX, 2 / LY, 2 / LZ])
    for n in range(4):
        expected = np.zeros(16)
        expected[4 * n] = 1.0
        np.testing.assert_allclose(S[n], expected, atol=1e-14)
        for a in range(3):
            expected = np.zeros(16)
            expected[4 * n + 1 + a] = 1.0
            np.testing.assert_allclose(dS[n, :, a] * scale[a], expected, atol=1e-14)


def test_derivatives_match_central_differences():
    rng = np.random.default_rng(2)
    p = rng.uniform(-1, 1, (3, 20))
    _, dS = shape_functions(*p, (LX, LY, LZ))
    h = 1e-6
    for a in range(3):
        dp = np.zeros((3, 1))
        dp[a] = h
        fd = (shape_functions(*(p + dp), (LX, LY, LZ))[0] - shape_functions(*(p - dp), (LX, LY, LZ))[0]) / (2 * h)
        np.testing.assert_allclose(dS[..., a], fd, atol=1e-8)


def test_span_is_the_polynomial_basis_of_eq3():
    rng = np.random.default_rng(3)
    x, y, z = rng.uniform(-1, 1, (3, 60))
    basis = np.stack([np.ones_like(x), x, y, z, x * z, y * z, y * x, x**2, y**2, x**3, y**3,
                      x**2 * y, y**2 * x, x * y * z, x**3 * y, x * y**3], axis=1)
    S, _ = shape_functions(x, y, z)
    assert np.linalg.matrix_rank(basis) == 16
    assert np.linalg.matrix_rank(S) == 16
    assert np.linalg.matrix_rank(np.hstack([basis, S])) == 16  # same 16-dimensional space


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_gauss_rule_is_exact_to_degree_2n_minus_1(n):
    from ancf.quadrature import gauss_legendre, tensor_rule
    x, w = gauss_legendre(n)
    for k in range(2 * n):
        assert np.dot(w, x**k) == pytest.approx((1 - (-1) ** (k + 1)) / (k + 1), abs=1e-14)
    pts, wts = tensor_rule((n, n, n))
    assert wts.sum() == pytest.approx(8.0)
