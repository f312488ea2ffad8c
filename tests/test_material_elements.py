"""Laws inside the element set: exact tangents by central differences for every variant and law,
compiled = NumPy, the small-strain limit, binding errors, homogeneous large stretch against the
closed forms, per-element materials, ply angles, mass, and the discrete gradient."""
import numpy as np
import pytest
from conftest import distorted_2x2, random_deformation
from test_material_laws import equibiaxial, uniaxial

import ancf
from ancf import kernels

CFRP = ancf.Orthotropic((1.4e11, 1.0e10, 1.0e10), (0.3, 0.3, 0.45), (5e9, 5e9, 3.5e9), rho=1600.0)
LAWS = {
    "orthotropic 30 deg": ancf.Laminate([ancf.Ply(CFRP, 0.01, 30.0)]),
    "laminate 0/90/45": ancf.Laminate([ancf.Ply(CFRP, 0.003, 0), ancf.Ply(CFRP, 0.004, 90), ancf.Ply(CFRP, 0.003, 45)]),
    "neo-hooke": ancf.NeoHookean(2e7, 0.3, rho=1100.0),
    "mooney-rivlin": ancf.MooneyRivlin(3e6, 1e6, 5e7, rho=1100.0),
    "rubber on steel": ancf.Laminate([ancf.Ply(ancf.NeoHookean(2e7, 0.45), 0.006, 0),
                                      ancf.Ply(ancf.Material(2e11, 0.3), 0.004, 0)]),
}
PLANE_STRESS_OK = {"orthotropic 30 deg", "laminate 0/90/45"}


def one_element(element, law, distorted=True):
    if distorted:
        nodes = np.array([[0, 0], [1.1, 0.1], [0.9, 1.0], [-0.1, 0.8]])
        mesh = ancf.quad_mesh(nodes, np.array([[0, 1, 2, 3]]), 0.01)
    else:
        mesh = ancf.rectangle(1.0, 1.0, 1, 1, 0.01)
    return ancf.Model(mesh, law, element=element)


def _cases():
    for element in ancf.element_names():
        for name in LAWS:
            if element == "P48ps" and name not in PLANE_STRESS_OK:
                continue
            yield element, name


@pytest.mark.parametrize("element, name", list(_cases()))
def test_tangent_matches_central_differences_for_every_law(element, name):
    model = one_element(element, LAWS[name])
    e = random_deformation(model, 0.02, seed=5)
    K = model.stiffness_matrix(e).toarray()
    h = 1e-7
    fd = np.empty_like(K)
    for j in range(model.n_dof):
        d = np.zeros(model.n_dof)
        d[j] = h
        fd[:, j] = (model.elastic_forces(e + d) - model.elastic_forces(e - d)) / (2 * h)
    assert np.abs(fd - K).max() / np.abs(K).max() < 1e-6
    np.testing.assert_allclose(K, K.T, atol=1e-11 * np.abs(K).max())
    # forces are the gradient of the strain energy
    u = np.random.default_rng(6).standard_normal(model.n_dof)
    dW = (model.strain_energy(e + h * u) - model.strain_energy(e - h * u)) / (2 * h)
    assert dW == pytest.approx(model.elastic_forces(e) @ u, rel=1e-6)


@pytest.mark.parametrize("element, name", list(_cases()))
def test_compiled_kernel_equals_numpy_for_every_law(element, name, monkeypatch):
    if not kernels.HAVE_NUMBA:
        pytest.skip("numba not installed")
    model = ancf.Model(distorted_2x2(0.01), LAWS[name], element=element)
    s = model.element_set
    ea = model.dofmap.gather(random_deformation(model, 0.03, seed=8))
    eb = model.dofmap.gather(random_deformation(model, 0.03, seed=9))
    out = {}
    for compiled in (True, False):
        monkeypatch.setattr(kernels, "COMPILED", compiled)
        out[compiled] = s.response(ea, True) + s.response(ea, False)[::2] + s.stresses(ea) + (s.algorithmic_forces(ea, eb),)
    for a, b in zip(out[True], out[False]):
        assert np.abs(a - b).max() <= 1e-11 * np.abs(b).max()


@pytest.mark.parametrize("element", ["P48", "P48ans", "P48ans-eas"])
def test_hyperelastic_stiffness_at_the_reference_equals_st_venant_kirchhoff(element):
    """Neo-Hooke (E, nu) and Mooney-Rivlin (with lambda, mu of E, nu) against Material(E, nu):
    the stiffness matrices at e0 agree to 1e-6 (the laws' tangents at E = 0 are the same)."""
    E, nu = 3e7, 0.3
    mu = E / (2 * (1 + nu))
    kappa = E / (3 * (1 - 2 * nu))
    mesh = distorted_2x2(0.01)
    K0 = ancf.Model(mesh, ancf.Material(E, nu), element=element).stiffness_matrix().toarray()
    for law in (ancf.NeoHookean(E, nu), ancf.MooneyRivlin(0.3 * mu, 0.2 * mu, kappa)):
        K = ancf.Model(mesh, law, element=element).stiffness_matrix().toarray()
        assert np.abs(K - K0).max() <= 1e-6 * np.abs(K0).max()


def test_binding_errors_name_the_problem():
    mesh = ancf.rectangle(1.0, 1.0, 2, 2, 0.01)
    with pytest.raises(ancf.MaterialError, match="add up to 0.012 but the plate is 0.01"):
        ancf.Model(mesh, ancf.Laminate([ancf.Ply(CFRP, 0.006, 0), ancf.Ply(CFRP, 0.006, 90)]))
    with pytest.raises(ancf.MaterialError, match="no plane-stress form"):
        ancf.Model(mesh, ancf.NeoHookean(1e7, 0.3), element="P48ps")
    with pytest.raises(ancf.MaterialError, match="match no predicate"):
        ancf.Model(mesh, ancf.Regions((lambda x, y, z: x < 0.5, CFRP)))
    with pytest.raises(ancf.MaterialError, match="one per element"):
        ancf.Model(mesh, [CFRP, CFRP])
    with pytest.raises(ancf.MaterialError, match="expected a material law"):
        ancf.Model(mesh, "steel")
    with pytest.raises(ancf.MaterialError, match="expected 4 material laws"):
        ancf.Model(mesh, [CFRP, CFRP, "steel", CFRP])


def _stretched_strip(law, element, stretch, biaxial=False):
    """A 4 x 2 strip with its ends (and for biaxial its sides) prescribed to a homogeneous
    stretch, the thickness free: (model, result). The ends also hold the shear part of their
    edge gradient (ry1 = 0 at x = const, rx2 = 0 at y = const): a uniform traction has
    consistent nodal forces on those slots at the edge corners, which the homogeneous state
    needs (without them the corners of a free edge deform)."""
    L, b, H = 1.0, 0.5, 0.01
    mesh = ancf.rectangle(L, b, 4, 2, H)
    model = ancf.Model(mesh, law, element=element)
    model.fix(mesh.edge("x0"), ["r1", "ry1"])
    model.fix(mesh.edge("x1"), ["r1"], stretch * L)
    model.fix(mesh.edge("x1"), ["ry1"])
    if biaxial:
        model.fix(mesh.edge("y0"), ["r2", "rx2"])
        model.fix(mesh.edge("y1"), ["r2"], stretch * b)
        model.fix(mesh.edge("y1"), ["rx2"])
    else:
        model.fix(mesh.edge("y0")[:1], ["r2"])
    model.fix(np.arange(mesh.n_nodes), ["r3"])
    return model, model.solve_static(steps=8, rtol=1e-12)


@pytest.mark.parametrize("element", ["P48", "P48ans-eas"])
@pytest.mark.parametrize("law", [ancf.NeoHookean(1e6, 0.3), ancf.MooneyRivlin(3e5, 1e5, 2e6)], ids=repr)
def test_uniaxial_tension_to_stretch_2_matches_the_closed_form(element, law):
    """End force / (b H) = nominal stress P_1 and the lateral stretch, within 0.5 % (exact to the
    solver tolerance, as the homogeneous state lies in the element space)."""
    model, r = _stretched_strip(law, element, 2.0)
    lt, P1 = uniaxial(law, 2.0)
    F = model.elastic_forces(r.e).reshape(-1, 12)[model.mesh.edge("x1"), 0].sum()
    assert F / (0.5 * 0.01) == pytest.approx(P1, rel=5e-3)
    assert F / (0.5 * 0.01) == pytest.approx(P1, rel=1e-8)
    e = r.e.reshape(-1, 4, 3)
    np.testing.assert_allclose(e[:, 2, 1], lt, rtol=1e-8)  # r_y = lateral stretch
    np.testing.assert_allclose(e[:, 3, 2], lt, rtol=1e-8)  # r_z = thickness stretch


@pytest.mark.parametrize("element", ["P48", "P48ans-eas"])
@pytest.mark.parametrize("law", [ancf.NeoHookean(1e6, 0.3), ancf.MooneyRivlin(3e5, 1e5, 2e6)], ids=repr)
def test_equibiaxial_stretch_to_1_5_matches_the_closed_form(element, law):
    model, r = _stretched_strip(law, element, 1.5, biaxial=True)
    l3, P = equibiaxial(law, 1.5)
    F = model.elastic_forces(r.e).reshape(-1, 12)
    assert F[model.mesh.edge("x1"), 0].sum() / (0.5 * 0.01) == pytest.approx(P, rel=1e-8)
    assert F[model.mesh.edge("y1"), 1].sum() / (1.0 * 0.01) == pytest.approx(P, rel=1e-8)
    np.testing.assert_allclose(r.e.reshape(-1, 4, 3)[:, 3, 2], l3, rtol=1e-8)


def test_laminate_mass_and_gravity_use_each_plys_density():
    steel, foam = ancf.Material(2e11, 0.3, rho=7850.0), ancf.Material(1e8, 0.3, rho=50.0)
    lam = ancf.Laminate([ancf.Ply(steel, 0.001, 0), ancf.Ply(foam, 0.008, 0), ancf.Ply(steel, 0.001, 0)])
    mesh = ancf.rectangle(2.0, 1.0, 2, 3, 0.01)
    model = ancf.Model(mesh, lam)
    from ancf.constraints import rigid_body_modes
    u = rigid_body_modes(model.e0)[:, 2]
    mass = 2.0 * (2 * 0.001 * 7850 + 0.008 * 50)
    assert u @ (model.mass_matrix() @ u) == pytest.approx(mass, rel=1e-12)
    model.add_gravity((0, 0, -9.81))
    assert model.gravity_force.reshape(-1, 4, 3)[:, 0, 2].sum() == pytest.approx(-9.81 * mass, rel=1e-12)
    # rotary inertia: the faces carry the steel, int rho z^2 dV from the mass matrix's r_z block
    w = np.zeros(model.n_dof)
    w.reshape(-1, 4, 3)[:, 3, 0] = 1.0  # r_z1 = 1: x = z at every point
    Iz = 2.0 * (2 * 7850 * (0.005 ** 3 - 0.004 ** 3) / 3 + 50 * 2 * 0.004 ** 3 / 3)
    assert w @ (model.mass_matrix() @ w) == pytest.approx(Iz, rel=1e-12)


def test_materials_per_element_act_as_springs_in_parallel():
    """A strip of steel (y < 0.05) beside aluminium, nu = 0, stretched by 0.1 % (ends held as in
    the stretch tests): the end force is lambda S A = (1 + eps)(eps + eps^2/2) (E1 A1 + E2 A2)
    exactly (a uniform strain), given by Regions or by a list; the mass is the sum of the strips'."""
    mesh = ancf.rectangle(1.0, 0.1, 4, 2, 0.01)
    steel, alu = ancf.Material(2e11, 0.0, rho=7850.0), ancf.Material(7e10, 0.0, rho=2700.0)
    eps = 1e-3
    ref = (1 + eps) * (eps + eps ** 2 / 2) * (2e11 + 7e10) * 0.05 * 0.01
    lower = [bool(c < 0.05) for c in mesh.nodes[mesh.elements].mean(axis=1)[:, 1]]
    for material in (ancf.Regions((lambda x, y, z: y < 0.05, steel), default=alu),
                     [steel if low else alu for low in lower]):
        model = ancf.Model(mesh, material, element="P48ans")
        model.fix(mesh.edge("x0"), ["r1", "ry1"])
        model.fix(mesh.edge("x1"), ["r1"], 1.0 + eps)
        model.fix(mesh.edge("x1"), ["ry1"])
        model.fix(mesh.edge("y0")[:1], ["r2"])
        model.fix(np.arange(mesh.n_nodes), ["r3"])
        r = model.solve_static(linear=True)
        F = model.elastic_forces(r.e).reshape(-1, 12)[mesh.edge("x1"), 0].sum()
        assert F == pytest.approx(ref, rel=1e-9)
        assert model.material.rho == 2700.0  # the smallest density used
        from ancf.constraints import rigid_body_modes
        t = rigid_body_modes(model.e0)[:, 0]
        assert t @ model.mass_matrix() @ t == pytest.approx(0.05 * 0.01 * (7850 + 2700), rel=1e-12)


def test_ply_angles_follow_the_reference_rx_not_the_element_edges():
    """An orthotropic plate (fibres at 30 deg to x) under one homogeneous deformation, meshed with
    element edges along x and with the square mesh turned by 40 deg in its plane (r_x stays
    along x): the same strain energy, and fibre angles 30 deg and 30 - 40 deg from the elements'
    local x axes."""
    lam = ancf.Laminate([ancf.Ply(CFRP, 0.01, 30.0)])
    c, s = np.cos(np.radians(40)), np.sin(np.radians(40))
    res = []
    for turned in (False, True):
        if turned:  # same nodes, elements whose xi runs at 40 deg: a quad_mesh of a turned grid
            g = ancf.rectangle(1.0, 1.0, 2, 2, 0.01)
            xy = g.nodes[:, :2] - 0.5
            nodes = np.column_stack([c * xy[:, 0] - s * xy[:, 1], s * xy[:, 0] + c * xy[:, 1]]) + 0.5
            mesh = ancf.quad_mesh(nodes, g.elements, 0.01)
        else:
            mesh = ancf.rectangle(1.0, 1.0, 2, 2, 0.01)
        model = ancf.Model(mesh, lam, element="P48ps")
        if turned:
            np.testing.assert_allclose(model.element_set.laws.angle, np.radians(30 - 40), atol=1e-12)
        else:
            np.testing.assert_allclose(model.element_set.laws.angle, np.radians(30), atol=1e-12)
        # a homogeneous deformation (positions and gradients mapped by A): its strain energy
        e = model.e0.reshape(-1, 4, 3).copy()
        A = np.array([[1.001, 0.0002, 0], [0.0, 0.9995, 0], [0, 0, 1.0]])
        e[:, 0] = e[:, 0] @ A.T
        e[:, 1:] = e[:, 1:] @ A.T
        res.append(model.strain_energy(e.ravel()))
    assert res[1] == pytest.approx(res[0], rel=1e-9)  # the same volume under the same strain


def test_ply_angle_on_a_curved_reference_is_measured_along_the_arc():
    """A cylindrical panel: r_x runs along the arc, so a 0 deg ply has its axis 1 along the local
    frame's t1 at every point (angle 0), and a 90 deg ply along the axis."""
    mesh = ancf.cylindrical_panel(1.0, 1.2, 0.5, 4, 2, 0.01)
    model = ancf.Model(mesh, ancf.Laminate([ancf.Ply(CFRP, 0.005, 0), ancf.Ply(CFRP, 0.005, 90)]))
    laws = model.element_set.laws
    z = model.tables.points[:, 2]
    np.testing.assert_allclose(laws.angle[:, z < 0], 0.0, atol=1e-12)
    np.testing.assert_allclose(laws.angle[:, z > 0], np.pi / 2, atol=1e-12)


@pytest.mark.parametrize("element, law", [("P48", ancf.NeoHookean(2e7, 0.3)), ("P48ans", ancf.MooneyRivlin(3e6, 1e6, 5e7)),
                                          ("P48ps", ancf.Material(2e7, 0.3)),
                                          ("P48", LAWS["laminate 0/90/45"])], ids=str)
def test_discrete_gradient_gives_the_exact_energy_increment(element, law):
    """F_d . (e_b - e_a) = W(e_b) - W(e_a) to round-off: any law with a strain quadratic in e."""
    model = ancf.Model(distorted_2x2(0.01), law, element=element)
    ea, eb = random_deformation(model, 0.02, seed=1), random_deformation(model, 0.02, seed=2)
    F = model.algorithmic_forces(ea, eb)
    dW = model.strain_energy(eb) - model.strain_energy(ea)
    assert F @ (eb - ea) == pytest.approx(dW, rel=1e-10)


@pytest.mark.parametrize("law", [ancf.NeoHookean(2e7, 0.3), ancf.Material(2e7, 0.3)], ids=repr)
def test_discrete_gradient_of_p48ans_eas_is_third_order(law):
    """P48ans-eas (its bending strain at the nodal fibre length is not quadratic in e; with
    Neo-Hooke also the enhanced parameters): the energy error of the discrete gradient falls as
    the cube of the step (not exact; docs/materials.md)."""
    model = ancf.Model(distorted_2x2(0.01), law, element="P48ans-eas")
    ea = random_deformation(model, 0.02, seed=1)
    d = random_deformation(model, 0.02, seed=2) - model.e0
    err = []
    for h in (1.0, 0.5, 0.25):
        eb = ea + h * d
        err.append(abs(model.algorithmic_forces(ea, eb) @ (eb - ea) - (model.strain_energy(eb) - model.strain_energy(ea))))
    assert err[0] / err[1] > 6 and err[1] / err[2] > 6
