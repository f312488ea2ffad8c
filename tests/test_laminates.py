"""Laminates: classical lamination theory's A, B, D reproduced by the element, the extension-
bending coupling of an unsymmetric [0/90] plate, and the laminated cantilever plates of Liu,
Tian & Hu (2011) against their ABAQUS deflections and an inextensible elastica."""
import numpy as np
import pytest

import ancf
from ancf.studies.large_rotation import weight_elastica as elastica_tip

# T300/5208-like carbon-epoxy ply [Pa], with a Poisson coupling (CLT's B and D then involve nu12)
CFRP = ancf.Orthotropic((1.81e11, 1.03e10, 1.03e10), (0.28, 0.28, 0.49), (7.17e9, 7.17e9, 3.46e9), rho=1600.0)
CROSS_PLY = ancf.Laminate([ancf.Ply(CFRP, 0.0005, 0.0), ancf.Ply(CFRP, 0.0005, 90.0)])


def kirchhoff_field(mesh, eps0, kappa):
    """Nodal coordinates (n_dof,) of the linear Kirchhoff field with mid-plane strains eps0 =
    (exx, eyy, gxy) and curvatures kappa = (kxx, kyy, kxy) about the plate centre: u = eps0 . X
    + z (kxx x + kxy y/2, kyy y + kxy x/2), w = -(kxx x^2 + kyy y^2 + kxy x y)/2."""
    x, y = (mesh.nodes[:, :2] - mesh.nodes[:, :2].mean(axis=0)).T
    (ex, ey, g), (kx, ky, kxy) = eps0, kappa
    phi = np.zeros((mesh.n_nodes, 4, 3))
    phi[:, 0] = np.column_stack([ex * x + g / 2 * y, g / 2 * x + ey * y, -(kx * x ** 2 + ky * y ** 2 + kxy * x * y) / 2])
    phi[:, 1] = np.column_stack([ex + 0 * x, g / 2 + 0 * x, -(kx * x + kxy * y / 2)])
    phi[:, 2] = np.column_stack([g / 2 + 0 * x, ey + 0 * x, -(ky * y + kxy * x / 2)])
    phi[:, 3] = np.column_stack([kx * x + kxy * y / 2, ky * y + kxy * x / 2, 0 * x])
    return phi.ravel()


def element_abd(model):
    """The element's A, B, D: stress resultants int S [1, z] dz per area of the six unit
    Kirchhoff fields, from its linearised strains and the reference stiffness of each point."""
    s = model.element_set
    z = model.tables.points[:, 2] * model.mesh.thickness / 2
    area = model.tables.dV.sum() / model.mesh.thickness
    D = s.laws.reference_stiffness()
    ABD = np.zeros((6, 6))
    ip = [0, 1, 5]
    for j in range(6):
        g = np.zeros(6)
        g[j] = 1.0
        phi = model.dofmap.gather(kirchhoff_field(model.mesh, g[:3], g[3:]))
        d = s.strain_increment(model.dofmap.gather(model.e0), phi)
        S = np.einsum("eqIJ,eqJ->eqI", D, d)[..., ip]
        ABD[:3, j] = np.einsum("eqI,eq->I", S, model.tables.dV) / area
        ABD[3:, j] = np.einsum("eqI,eq,q->I", S, model.tables.dV, z) / area
    return ABD


def test_element_reproduces_the_clt_abd_of_an_unsymmetric_cross_ply():
    """P48ps (the plane-stress law, CLT's assumption) on a [0/90] laminate, two Gauss points in
    each ply: the element's A, B, D equal Laminate.abd() (CLT) to round-off, and B != 0."""
    model = ancf.Model(ancf.rectangle(0.2, 0.1, 2, 1, 0.001), CROSS_PLY, element="P48ps")
    A, B, D = CROSS_PLY.abd()
    ref = np.block([[A, B], [B, D]])
    got = element_abd(model)
    d = np.sqrt(np.diag(ref))
    scale = d[:, None] * d[None, :]  # each entry against its row's and column's diagonal
    assert np.all(np.abs(got - ref) <= 1e-9 * scale)
    assert abs(B[0, 0]) > 0.1 * A[0, 0] * 0.001  # a real extension-bending coupling


def test_clt_by_hand_for_the_cross_ply():
    """Laminate.abd() against the textbook expressions of a [0/90] laminate of two plies of
    thickness t (0 deg below the mid-plane): A = t (Q0 + Q90), B = t^2/2 (Q90 - Q0),
    D = t^3/3 (Q0 + Q90), with the reduced stiffness Q0 of the ply written out."""
    E1, E2, n12, G12 = 1.81e11, 1.03e10, 0.28, 7.17e9
    n21 = n12 * E2 / E1
    Q0 = np.array([[E1, n12 * E2, 0], [n12 * E2, E2, 0], [0, 0, G12 * (1 - n12 * n21)]]) / (1 - n12 * n21)
    Q90 = Q0[[1, 0, 2]][:, [1, 0, 2]]
    t = 0.0005
    A, B, D = CROSS_PLY.abd()
    np.testing.assert_allclose(A, t * (Q0 + Q90), rtol=1e-12, atol=1e-6)
    np.testing.assert_allclose(B, t ** 2 / 2 * (Q90 - Q0), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(D, t ** 3 / 3 * (Q0 + Q90), rtol=1e-12, atol=1e-12)


def test_free_cross_ply_plate_under_in_plane_load_bends_as_clt_predicts():
    """A free 0.2 x 0.1 m [0/90] plate pulled by N_x = 1000 N/m on both ends (linear): the
    mid-plane strain and curvatures of its linearised strains, fitted through the thickness at
    the quadrature points, are inv(ABD) [N_x, 0, 0, 0, 0, 0] of CLT within 1 % (P48ps: to
    round-off)."""
    mesh = ancf.rectangle(0.2, 0.1, 2, 2, 0.001)
    model = ancf.Model(mesh, CROSS_PLY, element="P48ps")
    Nx = 1000.0
    model.add_edge_load(mesh.edge("x1"), (Nx, 0, 0))
    model.add_edge_load(mesh.edge("x0"), (-Nx, 0, 0))
    centre = mesh.nearest_node((0.1, 0.05, 0))
    model.fix([centre], ["r1", "r2", "r3", "rx2", "rx3", "ry3"])  # the rigid motions only
    r = model.solve_static(linear=True)
    from ancf.postprocess import linearised_strains
    E = linearised_strains(model, r.e - model.e0)  # the small-strain response
    z = model.tables.points[:, 2] * mesh.thickness / 2
    X = np.column_stack([np.ones_like(z), z])
    fit = np.linalg.lstsq(X, E[..., [0, 1, 5]].transpose(1, 0, 2).reshape(len(z), -1), rcond=None)[0]
    eps0, kappa = fit.reshape(2, mesh.n_elements, 3)
    A, B, D = CROSS_PLY.abd()
    ref = np.linalg.solve(np.block([[A, B], [B, D]]), [Nx, 0, 0, 0, 0, 0])
    for got, want in ((eps0, ref[:3]), (kappa, ref[3:])):
        assert np.abs(got - want).max() <= 0.01 * np.abs(want).max()
        assert np.abs(got - want).max() <= 1e-6 * np.abs(want).max()
    assert abs(ref[3]) > 0  # the in-plane load bends the unsymmetric plate


# -- Liu, Tian & Hu (2011): square laminated cantilever plates under self-weight ------------------------
# 500 x 500 x 1 mm, four plies of 0.25 mm, units mm, N, t (MPa, t/mm^3, mm/s^2)
LIU_PLY = ancf.Orthotropic((177e3, 10.8e3, 10.8e3), (0.0, 0.0, 0.0), (7.6e3, 7.6e3, 8.504e3), rho=7.8e-9)
LIU_G = 9810.0
#: free-corner deflections [mm] of the ABAQUS models of Liu, Tian & Hu (2011), as quoted by Project
#: Chrono's ANCF shell unit tests (utest_FEA_ANCFshell_3423_Formulation.cpp, ..._3443_...)
LIU_ABAQUS = {("0/0/0/0", "x"): -40.3, ("0/0/0/0", "y"): -357.5, ("0/90/90/0", "x"): -45.6,
              ("0/90/90/0", "y"): -198.0}


def liu_model(layup, along, n=32, element="P48"):
    """The plate clamped on x = 0 (``along`` = "x": spanning along the fibres of the 0 deg plies)
    or on y = 0 ("y": across them), n elements along the span."""
    angles = [float(a) for a in layup.split("/")]
    lam = ancf.Laminate([ancf.Ply(LIU_PLY, 0.25, a) for a in angles])
    mesh = ancf.rectangle(500.0, 500.0, n if along == "x" else 1, 1 if along == "x" else n, 1.0)
    model = ancf.Model(mesh, lam, element=element)
    model.fix(mesh.edge("x0" if along == "x" else "y0"), "all")
    model.add_gravity((0, 0, -LIU_G))
    return model


def liu_corner_deflection(layup, along, **kw):
    model = liu_model(layup, along, **kw)
    r = model.solve_static(steps=4 if along == "y" else 2)
    return r.displacement(model.mesh.nearest_node((500.0, 500.0, 0.0)))[2]


def liu_elastica(layup, along):
    """The independent reference: with every nu = 0 (D12 = D16 = D26 = 0) the plate bends
    cylindrically, a beam of EI = D11 b (along) or D22 b (across) with CLT's D; shear and
    stretching change the tip by < 1e-4 here."""
    angles = [float(a) for a in layup.split("/")]
    lam = ancf.Laminate([ancf.Ply(LIU_PLY, 0.25, a) for a in angles])
    D = lam.abd()[2]
    EI = (D[0, 0] if along == "x" else D[1, 1]) * 500.0
    return elastica_tip(EI, 7.8e-9 * LIU_G * 1.0 * 500.0, 500.0)


def test_elastica_reference_against_the_linear_cantilever():
    """At a small load the elastica gives q L^4 / (8 EI)."""
    assert elastica_tip(1e9, 1e-3, 10.0) == pytest.approx(-1e-3 * 10.0 ** 4 / 8e9, rel=1e-6)


@pytest.mark.parametrize("layup, along, n", [("0/0/0/0", "x", 32), ("0/0/0/0", "y", 64), ("0/90/90/0", "x", 32),
                                             ("0/90/90/0", "y", 64)])
def test_liu_laminated_plates_free_corner_deflection(layup, along, n):
    """Within 2 % of the published ABAQUS deflection and of the elastica (P48, n x 1). Across the
    fibres the tip drops 0.7 L (0/0/0/0): 32 x 1 elements are 2.3 % stiff there (large rotations
    on a coarse mesh), 64 x 1 0.17 %, 128 x 1 0.015 % (measured)."""
    w = liu_corner_deflection(layup, along, n=n)
    print(f"Liu {layup} clamped for span along {along}, {n} x 1 P48: w = {w:.3f} mm, ABAQUS "
          f"{LIU_ABAQUS[layup, along]}, elastica {liu_elastica(layup, along):.3f}")
    assert w == pytest.approx(LIU_ABAQUS[layup, along], rel=0.02)
    assert w == pytest.approx(liu_elastica(layup, along), rel=0.02)
