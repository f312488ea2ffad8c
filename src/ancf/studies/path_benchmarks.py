"""Classic references for path following and buckling: builders, exact and published values.

- the clamped-free strip under an axial tip load: Euler's P_cr = pi^2 EI / (4 L^2) and the
  elastica, P / P_cr = (2 K(k) / pi)^2 with k = sin(alpha / 2), alpha the tip rotation and K
  the complete elliptic integral of the first kind (Timoshenko & Gere 1961, sect. 2.7);
- the simply supported square plate under uniform uniaxial edge compression: N_cr = k pi^2 D
  / b^2 with k = (m b / a + a / (m b))^2, 4 for the square (Timoshenko & Gere);
- the hinged cylindrical roof under a central point load (Sabir & Lock 1972): R = 2540 mm,
  axial length 2 x 254 mm, opening 2 x 0.1 rad, E = 3102.75 N/mm^2, nu = 0.3, h = 12.7 mm
  (snap-through) or 6.35 mm (snap-through and snap-back), straight edges hinged, curved edges
  free, P_max = 3000 N on the whole roof; a quarter is modelled (symmetry planes x = 0, y = 0);
- the slit annular plate under a lifting line force (Sze, Liu & Lo 2004, sect. 3.3): inner radius 6,
  outer 10, h = 0.03, E = 21e6, nu = 0, clamped along one side of the slit, line force 0.8 per
  unit length on the other;
- the pinched hemispherical shell with an 18-degree hole (MacNeal & Harder 1985; Sze, Liu & Lo
  2004, sect. 3.4): R = 10, h = 0.04, E = 6.825e7, nu = 0.3, four alternating radial forces on
  the equator; linear displacement under forces of 2 (1 on each load point of the quarter) 0.094
  (MacNeal & Harder); Sze's path to P = 400 (16 x 16 S4R: 4.067 outwards, 8.178
  inwards at P = 400); a quarter is modelled (symmetry planes x = 0, y = 0, one equator point
  held in z);
- the cantilever under an end shear force (Sze, Liu & Lo 2004, sect. 3.1): length 10, width 1,
  h = 0.1, E = 1.2e6, nu = 0, P_max = 4 on the free end;
- the pulled-out open cylinder (sect. 3.5): radius 4.953, length 10.35, h = 0.094,
  E = 10.5e6, nu = 0.3125, two opposite radial forces P_max = 40000 pulling at mid-length; an
  eighth is modelled (symmetry planes x = 0, z = 0, y = 0).

Published paths: Sze, Liu & Lo (2004), "Popular benchmark problems for geometric nonlinear
analysis of shells", Finite Elements in Analysis and Design 40, 1551-1569: Table 4a (slit
plate, 10 x 80 S4R elements), Tables 9a and 9d (roof, 16 x 16 and 24 x 24 S4R elements on a
quarter, Riks' method). The numbers below are those tables' (load fractions P / P_max with the
deflections they list), as transcribed in the test suite of pyfe3d
(github.com/saullocastro/pyfe3d, tests/test_nonlinear_benchmarks_sze2004.py).
"""
import numpy as np

from ..materials import Material
from ..mesh import Mesh, annular_plate, cylindrical_panel, rectangle, surface_mesh
from ..model import Model

# -- exact solutions ---------------------------------------------------------------------


def elastica_load(alpha):
    """P / P_cr of the clamped-free elastica whose tip has rotated by ``alpha`` [rad]."""
    from scipy.special import ellipk
    k = np.sin(np.asarray(alpha, dtype=float) / 2.0)
    return (2.0 * ellipk(k * k) / np.pi) ** 2


def elastica_tip(alpha):
    """Tip displacements (axial shortening, deflection) / L of the elastica at tip rotation
    ``alpha``: 2 - 2 E(k) / K(k) and 2 k / K(k)."""
    from scipy.special import ellipe, ellipk
    k = np.sin(np.asarray(alpha, dtype=float) / 2.0)
    K, E = ellipk(k * k), ellipe(k * k)
    return 2.0 - 2.0 * E / K, 2.0 * k / K


def plate_buckling_k(m, aspect=1.0):
    """k of N_cr = k pi^2 D / b^2 for m half-waves along a plate of a / b = ``aspect``."""
    return (m / aspect + aspect / m) ** 2


# -- published paths (Sze, Liu & Lo 2004) -------------------------------------------------

#: Table 9a: 12.7 mm roof, P / P_max and the deflection -W_C [mm] at the load point, along the path
SZE_ROOF_127 = np.array([
    [0.0877, 0.693], [0.1980, 1.638], [0.3473, 3.087], [0.4686, 4.477], [0.5647, 5.802], [0.6381, 7.057],
    [0.6908, 8.237], [0.7246, 9.339], [0.7412, 10.358], [0.7421, 11.293], [0.7286, 12.141], [0.7023, 12.903],
    [0.6649, 13.583], [0.6182, 14.188], [0.5643, 14.728], [0.5055, 15.217], [0.4442, 15.676], [0.3830, 16.125],
    [0.3245, 16.590], [0.2717, 17.094], [0.2272, 17.657], [0.1940, 18.299], [0.1750, 19.028], [0.1729, 19.852],
    [0.1905, 20.771], [0.2303, 21.780], [0.2950, 22.875], [0.3871, 24.049], [0.4443, 24.663], [0.5093, 25.293],
    [0.5826, 25.940], [0.6644, 26.601], [0.7551, 27.276], [0.8549, 27.964], [0.9643, 28.663], [1.0835, 29.374]])
#: Table 9d: 6.35 mm roof, P / P_max and -W_C [mm] along the path (snap-back)
SZE_ROOF_635 = np.array([
    [0.0517, 1.846], [0.1182, 5.271], [0.1583, 8.257], [0.1837, 10.799], [0.1914, 11.904], [0.1953, 12.892],
    [0.1950, 13.752], [0.1901, 14.472], [0.1806, 15.050], [0.1671, 15.501], [0.1323, 16.145], [0.0923, 16.602],
    [0.0504, 16.915], [0.0083, 17.008], [-0.0312, 16.697], [-0.0622, 15.780], [-0.0739, 15.206],
    [-0.0861, 14.767], [-0.1001, 14.520], [-0.1142, 14.451], [-0.1247, 14.862], [-0.1288, 15.778],
    [-0.1271, 16.961], [-0.1196, 18.320], [-0.1055, 19.817], [-0.0825, 21.420], [-0.0484, 23.100],
    [-0.0006, 24.824], [0.0626, 26.565], [0.1427, 28.302], [0.2403, 30.023], [0.3559, 31.720],
    [0.4898, 33.388], [0.6417, 35.024], [0.8114, 36.626], [1.0313, 38.450]])
#: Table 4a: slit annular plate, P / P_max and the lifts W_A (inner) and W_B (outer) of the loaded edge
SZE_SLIT = np.array([
    [0.025, 1.305, 1.789], [0.05, 2.455, 3.370], [0.075, 3.435, 4.720], [0.10, 4.277, 5.876],
    [0.125, 5.007, 6.872], [0.15, 5.649, 7.736], [0.20, 6.725, 9.160], [0.25, 7.602, 10.288],
    [0.30, 8.340, 11.213], [0.35, 8.974, 11.992], [0.40, 9.529, 12.661], [0.45, 10.023, 13.247],
    [0.50, 10.468, 13.768], [0.55, 10.876, 14.240], [0.60, 11.257, 14.674], [0.65, 11.620, 15.081],
    [0.70, 11.970, 15.469], [0.75, 12.310, 15.842], [0.80, 12.642, 16.202], [0.85, 12.966, 16.550],
    [0.90, 13.282, 16.886], [0.95, 13.590, 17.212], [1.00, 13.891, 17.528]])

# -- models --------------------------------------------------------------------------------


def strip(n=16, element="P48ans", L=1.0, b=0.1, H=0.01, E=2.1e11, imperfection=0.0):
    """Clamped-free strip (n x 1 elements, nu = 0) under a dead axial tip load of P_cr (edge
    load) and a dead lateral one of ``imperfection`` P_cr. Returns (model, tip nodes, P_cr)."""
    mesh = rectangle(L, b, n, 1, H)
    model = Model(mesh, Material(E, 0.0), element=element)
    model.fix(mesh.edge("x0"), "all")
    EI = E * b * H ** 3 / 12
    P = np.pi ** 2 * EI / (4 * L ** 2)
    tip = mesh.edge("x1")
    model.add_edge_load(tip, (-P / b, 0.0, imperfection * P / b))
    return model, tip, P


def tip_rotation(states, node):
    """Rotation [rad] of the mid-line tangent r_x at ``node`` from the x-axis, per state."""
    rx = np.atleast_2d(states)[:, 12 * node + 3:12 * node + 6]
    return np.arccos(np.clip(rx[:, 0] / np.linalg.norm(rx, axis=1), -1.0, 1.0))


def ss_plate(n=16, element="P48ans-eas", a=1.0, b=1.0, H=0.01, E=2.1e11, nu=0.3):
    """Simply supported plate a x b (n x n elements) under a uniform compression of 1 N/m on
    the edge x = a (the edge x = 0 held in x, one node in y; all edges w = 0, the fibres
    free). Returns (model, N_cr of the square's k = 4 [N/m])."""
    mesh = rectangle(a, b, n, n, H)
    model = Model(mesh, Material(E, nu), element=element)
    for edge in ("x0", "x1", "y0", "y1"):
        model.fix(mesh.edge(edge), "r3")
    model.fix(mesh.edge("x0"), "r1")
    model.fix([mesh.nearest_node((0.0, b / 2, 0.0))], "r2")
    model.add_edge_load(mesh.edge("x1"), (-1.0, 0.0, 0.0))
    D = E * H ** 3 / (12 * (1 - nu ** 2))
    return model, plate_buckling_k(1, a / b) * np.pi ** 2 * D / b ** 2


ROOF = {"R": 2540.0, "L": 254.0, "theta": 0.1, "E": 3102.75, "nu": 0.3, "P": 3000.0}


def roof(h=12.7, n=8, element="P48ans-eas"):
    """A quarter of the hinged cylindrical roof, n x n elements (arc x axis): the crown line
    x = 0 and the mid-section y = 0 are symmetry planes, the straight edge at the opening
    angle is hinged (positions fixed), the curved edge y = L free; a quarter of P_max
    downwards at the centre C. Returns (model, C)."""
    R, L, th = ROOF["R"], ROOF["L"], ROOF["theta"]
    panel = cylindrical_panel(R, th, L, n, n, h)  # centred on the crown: turn it by th / 2
    c, s = np.cos(th / 2), np.sin(th / 2)
    e0 = panel.e0 @ np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]).T
    mesh = Mesh(e0[:, 0], panel.elements, h, e0, panel.J)
    model = Model(mesh, Material(ROOF["E"], ROOF["nu"]), element=element)
    X = mesh.nodes
    crown = np.flatnonzero(np.abs(X[:, 0]) < 1e-9 * R)
    mid = np.flatnonzero(np.abs(X[:, 1]) < 1e-9 * R)
    hinge = np.flatnonzero(np.abs(X[:, 0] - R * np.sin(th)) < 1e-9 * R)
    model.fix(crown, ["r1", "ry1", "rz1", "rx2", "rx3"])  # coordinates odd under x -> -x
    model.fix(mid, ["r2", "rx2", "rz2", "ry1", "ry3"])  # odd under y -> -y
    model.fix(hinge, "r")
    C = int(np.intersect1d(crown, mid)[0])
    model.add_point_force(C, (0.0, 0.0, -ROOF["P"] / 4))
    return model, C


HEMISPHERE = {"R": 10.0, "h": 0.04, "E": 6.825e7, "nu": 0.3, "linear": 0.094}


def hemisphere(n=8, element="P48ans-eas", P=2.0):
    """A quarter of the pinched hemisphere on n x n elements of the exact sphere (polar angle 18
    to 90 degrees x azimuth 0 to 90 degrees, :func:`~ancf.mesh.surface_mesh`): symmetry planes
    y = 0 and x = 0, the equator node at 45 degrees held in z. ``P`` is each of the whole
    shell's four forces (MacNeal & Harder's linear test: 2; Sze's path: up to 400); the quarter
    carries half of each, outwards (+x) at A = (R, 0, 0) and inwards (-y) at B = (0, R, 0),
    which lie on its symmetry planes. Returns (model, A, B)."""
    R = HEMISPHERE["R"]

    def X(t, p):
        return R * np.sin(t) * np.cos(p), R * np.sin(t) * np.sin(p), R * np.cos(t)

    def dX(t, p):
        return ((R * np.cos(t) * np.cos(p), R * np.cos(t) * np.sin(p), -R * np.sin(t)),
                (-R * np.sin(t) * np.sin(p), R * np.sin(t) * np.cos(p), 0 * t))
    grid = np.radians(np.linspace(18.0, 90.0, n + 1)), np.radians(np.linspace(0.0, 90.0, n + 1))
    mesh = surface_mesh(X, *grid, HEMISPHERE["h"], derivatives=dX)
    model = Model(mesh, Material(HEMISPHERE["E"], HEMISPHERE["nu"]), element=element)
    model.fix_symmetry(mesh.edge("v0"), (0, 1, 0))
    model.fix_symmetry(mesh.edge("v1"), (1, 0, 0))
    equator = mesh.edge("u1")
    model.fix([int(equator[len(equator) // 2])], ["r3"])  # no net vertical force: the reaction is zero
    A, B = int(equator[0]), int(equator[-1])
    model.add_point_force(A, (P / 2, 0.0, 0.0))
    model.add_point_force(B, (0.0, -P / 2, 0.0))
    return model, A, B


def end_shear_cantilever(n=7, element="P48ans-eas", P=4.0):
    """Sze's cantilever under an end shear force P (z), n x 1 elements, clamped at x = 0, P
    shared equally by the end nodes. Returns (model, tip node)."""
    mesh = rectangle(10.0, 1.0, n, 1, 0.1)
    model = Model(mesh, Material(1.2e6, 0.0), element=element)
    model.fix(mesh.edge("x0"), "all")
    end = mesh.edge("x1")
    for node in end:
        model.add_point_force(int(node), (0.0, 0.0, P / len(end)))
    return model, int(end[0])


def pullout_cylinder(n=8, element="P48ans-eas", P=40000.0):
    """An eighth of the pulled-out open cylinder on n x n elements (arc x axis): the arc from the
    load line (x = 0, z = R) to z = 0 and the half length from the mid-section y = 0 to the free
    end; a quarter of P pulling outwards (+z) at the load point. Returns (model, load node)."""
    R, L, h = 4.953, 10.35, 0.094
    panel = cylindrical_panel(R, np.pi / 2, L / 2, n, n, h)  # centred on the crown: turn it by pi / 4
    c = s = np.sqrt(0.5)
    e0 = panel.e0 @ np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]).T
    mesh = Mesh(e0[:, 0], panel.elements, h, e0, panel.J)
    model = Model(mesh, Material(10.5e6, 0.3125), element=element)
    X = mesh.nodes
    top = np.flatnonzero(np.abs(X[:, 0]) < 1e-9 * R)  # plane x = 0: r_x along x, r_z along z
    side = np.flatnonzero(np.abs(X[:, 2]) < 1e-9 * R)  # plane z = 0: r_x along -z, r_z along x (slots turned)
    mid = np.flatnonzero(np.abs(X[:, 1]) < 1e-9 * R)
    model.fix_symmetry(top, (1, 0, 0))
    model.fix_symmetry(side, (0, 0, 1))
    model.fix_symmetry(mid, (0, 1, 0))
    C = int(np.intersect1d(top, mid)[0])
    model.add_point_force(C, (0.0, 0.0, P / 4))
    return model, C


def slit_annulus(n_radial=6, n_angle=30, element="P48ans"):
    """The slit annular plate: clamped along theta = 0, 0.8 per unit length upwards along
    theta = 2 pi. Returns (model, A, B): the inner and outer nodes of the loaded edge."""
    mesh = annular_plate(6.0, 10.0, n_radial, n_angle, 0.03)
    model = Model(mesh, Material(21e6, 0.0), element=element)
    model.fix(np.arange(n_radial + 1), "all")
    loaded = n_angle * (n_radial + 1) + np.arange(n_radial + 1)
    model.add_edge_load(loaded, (0.0, 0.0, 0.8))
    return model, int(loaded[0]), int(loaded[-1])


# -- reading a traced path -----------------------------------------------------------------


def extrema(y, x, refine=True):
    """Local extrema of y along a sampled path: [(y, x at it), ...]; ``refine``: by the
    parabola through each sampled extremum and its neighbours in the path's chord length
    (else the sampled values, e.g. of a published table)."""
    y, x = np.asarray(y, float), np.asarray(x, float)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x) / np.ptp(x), np.diff(y) / np.ptp(y)))])
    out = []
    for i in range(1, len(y) - 1):
        if (y[i] - y[i - 1]) * (y[i + 1] - y[i]) < 0:
            if not refine:
                out.append((float(y[i]), float(x[i])))
                continue
            cy = np.polyfit(s[i - 1:i + 2], y[i - 1:i + 2], 2)
            cx = np.polyfit(s[i - 1:i + 2], x[i - 1:i + 2], 2)
            t = -cy[1] / (2 * cy[0])
            out.append((float(np.polyval(cy, t)), float(np.polyval(cx, t))))
    return out
