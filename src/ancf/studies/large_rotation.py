"""Large rotation on coarse meshes: the cases, their exact answers, and the elements a variant
needs for a given accuracy.

- roll-up: a strip L = 12, b = 1, h = 0.1, E = 1.2e6, nu = 0 clamped at x = 0, a conservative end
  moment M = f 2 pi EI / L bends it into an arc of radius EI / M (f = 1: a full circle);
- end-force elastica: the strip L = 10 under a dead end force P L^2 / EI = 4 (Mattiasson 1981:
  w / L = 0.66996), the exact answer by shooting;
- quarter ring: a quarter circle R = 10 (curved reference) straightened by M = EI / R;
- wide plate under its weight: 500 x 500 x 1 mm, E = 10.8e3 MPa, nu = 0, rho = 7.8e-9 t/mm^3,
  g = 9810 mm/s^2, clamped on one edge (tip rotation about 62 degrees), n x 1 elements each wider
  than long; with nu = 0 it bends cylindrically, the elastica of a cantilever under its weight.

Each case function returns the error of the model's headline quantity against the exact answer
(relative, or a distance over a length, as stated)."""
import time

import numpy as np

from ..materials import Material
from ..mesh import cylindrical_panel, rectangle
from ..model import Model

STRIP = {"L": 12.0, "b": 1.0, "h": 0.1, "E": 1.2e6}
PLATE = {"L": 500.0, "h": 1.0, "E": 10.8e3, "rho": 7.8e-9, "g": 9810.0}


def end_force_elastica(k):
    """Tip deflection w / L and shortening u / L of the inextensible cantilever under a dead end
    force P L^2 / EI = k perpendicular to it: theta'' = -k cos(theta), theta(0) = 0,
    theta'(1) = 0, by shooting on the end angle."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    def shoot(theta_end):  # from the tip (s = 1, theta = theta_end, theta' = 0) back to the clamp
        return solve_ivp(lambda s, y: [y[1], -k * np.cos(y[0])], (1.0, 0.0), [theta_end, 0.0], rtol=1e-12,
                         atol=1e-12, dense_output=True)
    theta_end = brentq(lambda t: shoot(t).y[0, -1], 1e-6, np.pi / 2 - 1e-9, xtol=1e-14)
    s = np.linspace(0.0, 1.0, 20001)
    th = shoot(theta_end).sol(s)[0]
    return _trapezoid(np.sin(th), s), 1.0 - _trapezoid(np.cos(th), s)


def weight_elastica(EI, q, L):
    """Tip deflection of an inextensible cantilever under its weight q per length (dead load),
    EI theta'' = q (L - s) cos theta, theta(0) = 0, theta'(L) = 0: int_0^L sin theta ds
    (theta < 0: downwards)."""
    from scipy.integrate import simpson, solve_bvp

    def rhs(s, y, f):
        return np.vstack([y[1], f * q * (L - s) * np.cos(y[0]) / EI])
    s = np.linspace(0, L, 401)
    y = np.zeros((2, s.size))
    for f in np.linspace(0.1, 1.0, 10):  # continuation in the load
        sol = solve_bvp(lambda s, y: rhs(s, y, f), lambda a, b: np.array([a[0], b[1]]), s, y, tol=1e-12,
                        max_nodes=200000)
        if sol.status != 0:
            raise RuntimeError(f"the elastica's boundary-value problem did not converge: {sol.message}")
        s, y = sol.x, sol.y
    ss = np.linspace(0, L, 40001)
    return simpson(np.sin(sol.sol(ss)[0]), x=ss)


def _trapezoid(y, x):
    return np.trapezoid(y, x) if hasattr(np, "trapezoid") else np.trapz(y, x)


def edge_mean(mesh, e, edge="x1"):
    """Mean position of the nodes of ``edge`` in the coordinates e (3,)."""
    return np.mean([e[12 * k:12 * k + 3] for k in mesh.edge(edge)], axis=0)


def _strip(nx, element, length=None):
    length = STRIP["L"] if length is None else length
    mesh = rectangle(length, STRIP["b"], nx, 1, STRIP["h"])
    model = Model(mesh, Material(STRIP["E"], 0.0), element=element)
    model.fix(mesh.edge("x0"), "all")
    return mesh, model


def strip_EI():
    return STRIP["E"] * STRIP["b"] * STRIP["h"] ** 3 / 12


def roll_up(nx, element="P48ans-eas", fraction=1.0):
    """Distance of the tip from the exact arc's end / L at M = fraction 2 pi EI / L."""
    mesh, model = _strip(nx, element)
    L, EI = STRIP["L"], strip_EI()
    M = fraction * 2 * np.pi * EI / L
    model.add_end_moment(mesh.edge("x1"), M, (0, -1, 0))
    r = model.solve_static(steps=max(8, int(24 * fraction)))
    R = EI / M
    exact = np.array([R * np.sin(L / R), STRIP["b"] / 2, R * (1 - np.cos(L / R))])
    return float(np.linalg.norm(edge_mean(mesh, r.e) - exact) / L)


def elastica(nx, element="P48ans-eas", k=4.0, length=10.0):
    """End-force elastica: (w / L, u / L) of the model and the exact (w / L, u / L)."""
    mesh, model = _strip(nx, element, length)
    P = k * strip_EI() / length ** 2
    for n in mesh.edge("x1"):
        model.add_point_force(n, (0, 0, -P / 2))
    r = model.solve_static(steps=8)
    d = edge_mean(mesh, r.e) - edge_mean(mesh, model.e0)
    return (-d[2] / length, -d[0] / length), end_force_elastica(k)


def elastica_error(nx, element="P48ans-eas"):
    """Relative error of the end-force elastica's tip deflection."""
    (w, _), (w_exact, _) = elastica(nx, element)
    return float(abs(w / w_exact - 1.0))


def quarter_ring(nx, element="P48ans-eas", R=10.0):
    """Distance of the tip from the straight strip's end / arc length at M = EI / R."""
    mesh = cylindrical_panel(R, np.pi / 2, STRIP["b"], nx, 1, STRIP["h"])
    model = Model(mesh, Material(STRIP["E"], 0.0), element=element)
    model.fix(mesh.edge("x0"), "all")
    model.add_end_moment(mesh.edge("x1"), strip_EI() / R, (0, -1, 0))
    r = model.solve_static(steps=8)
    p0 = edge_mean(mesh, model.e0, "x0")
    t0 = np.array([np.cos(-np.pi / 4), 0.0, -np.sin(-np.pi / 4)])  # the tangent at the clamped end
    exact = p0 + R * np.pi / 2 * t0
    return float(np.linalg.norm(edge_mean(mesh, r.e) - exact) / (R * np.pi / 2))


def wide_plate(nx, element="P48ans-eas", thickness=1.0, ny=1):
    """The plate under its weight (g scaled by H^2, the same elastica for every H): the model's
    result, the tip z at the free edge's corners and middle (3,), and the elastica's tip z."""
    from ..basis import effective_shape
    P = PLATE
    mesh = rectangle(P["L"], P["L"], nx, ny, thickness)
    model = Model(mesh, Material(P["E"], 0.0, P["rho"]), element=element)
    model.fix(mesh.edge("x0"), "all")
    g = P["g"] * thickness ** 2
    model.add_gravity((0, 0, -g))
    r = model.solve_static()
    S, _ = effective_shape(mesh, np.array([[1.0, -1.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]))
    x = model.dofmap.gather(r.e)
    last = np.flatnonzero(np.isclose(mesh.nodes[mesh.elements].max(axis=1)[:, 0], P["L"]))
    z = np.concatenate([np.einsum("pk,kc->pc", S[el], x[el])[:, 2] for el in last])
    exact = weight_elastica(P["E"] * P["L"] * thickness ** 3 / 12, P["rho"] * g * thickness * P["L"], P["L"])
    return r, z, exact


def wide_plate_error(nx, element="P48ans-eas"):
    """Relative error of the plate's tip deflection (the worst point across the width)."""
    _, z, exact = wide_plate(nx, element)
    return float(np.abs(z / exact - 1.0).max())


CASES = {
    "roll-up, full circle": (roll_up, "tip miss / L"),
    "end-force elastica k = 4": (elastica_error, "tip deflection, relative"),
    "quarter ring straightened": (quarter_ring, "tip miss / arc"),
    "wide plate under its weight": (wide_plate_error, "tip deflection, relative"),
}


def elements_for(case, element, tol=0.01, meshes=(4, 8, 16, 32, 64, 128)):
    """The coarsest n (n x 1 elements) of ``meshes`` whose error is below ``tol``: a list of
    (n, error, seconds) for each mesh tried, up to and including that one (errors that did not
    converge: inf)."""
    from ..errors import ConvergenceError
    fn = CASES[case][0]
    tried = []
    for n in meshes:
        t0 = time.perf_counter()
        try:
            err = fn(n, element)
        except ConvergenceError:
            err = float("inf")
        tried.append((n, err, time.perf_counter() - t0))
        if err < tol:
            break
    return tried
