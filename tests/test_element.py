"""One element and small meshes: mass, rigid-body invariance, zero modes, exact tangent."""
import numpy as np
import pytest
import scipy.sparse as sp
from conftest import STEEL, distorted_2x2, random_deformation

import ancf
from ancf.constraints import rigid_body_modes


def one_element(element, distorted=False):
    if distorted:
        nodes = np.array([[0, 0], [1.1, 0.1], [0.9, 1.0], [-0.1, 0.8]])
        mesh = ancf.quad_mesh(nodes, np.array([[0, 1, 2, 3]]), 0.01)
    else:
        mesh = ancf.rectangle(1.0, 1.0, 1, 1, 0.01)
    return ancf.Model(mesh, ancf.Material(**STEEL), element=element)


def test_mass_matrix_is_spd_and_carries_the_total_mass(element):
    model = one_element(element)
    M = model.mass_matrix().toarray()
    np.testing.assert_allclose(M, M.T, atol=1e-12)
    assert np.linalg.eigvalsh(M).min() > 0
    for c in range(3):
        # rigid translation u = e_c on positions: u^T M u = total mass 1 x 1 x 0.01 x 7850 kg
        u = rigid_body_modes(model.e0)[:, c]
        assert u @ M @ u == pytest.approx(78.5, rel=1e-12)


def test_mass_matrix_of_a_distorted_element_gives_its_mass():
    model = one_element("P48", distorted=True)
    M = model.mass_matrix()
    u = rigid_body_modes(model.e0)[:, 0]
    area = model.tables.dV.sum() / 0.01
    assert u @ (M @ u) == pytest.approx(7850 * 0.01 * area, rel=1e-12)
    # the shoelace area of the quadrilateral, to the accuracy of its curved Hermite edges
    x, y = np.array([[0, 1.1, 0.9, -0.1], [0, 0.1, 1.0, 0.8]])
    shoelace = 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    assert area == pytest.approx(shoelace, rel=1e-12)


@pytest.mark.parametrize("distorted", [False, True])
def test_rigid_body_motion_gives_zero_elastic_force(element, distorted):
    model = one_element(element, distorted)
    rng = np.random.default_rng(4)
    Q, _ = np.linalg.qr(rng.standard_normal((3, 3)))
    Q *= np.sign(np.linalg.det(Q))
    e = (model.e0.reshape(-1, 4, 3) @ Q.T).ravel()
    e.reshape(-1, 4, 3)[:, 0] += [0.3, -2.0, 5.0]
    F, _, W = model.internal(e, tangent=False)
    scale = np.abs(model.elastic_forces(random_deformation(model, 1e-3))).max()
    assert np.abs(F).max() < 1e-9 * scale
    assert abs(W) < 1e-12 * scale


@pytest.mark.parametrize("distorted", [False, True])
def test_free_element_has_exactly_six_zero_eigenvalues(element, distorted):
    model = one_element(element, distorted)
    ev = np.linalg.eigvalsh(model.stiffness_matrix().toarray())
    rel = ev / ev.max()
    assert np.sum(np.abs(rel) < 1e-10) == 6
    assert rel[6] > 1e-8


def test_free_2x2_patch_has_exactly_six_zero_eigenvalues(element):
    model = ancf.Model(distorted_2x2(), ancf.Material(**STEEL), element=element)
    ev = np.linalg.eigvalsh(model.stiffness_matrix().toarray())
    assert np.sum(np.abs(ev / ev.max()) < 1e-10) == 6


@pytest.mark.parametrize("distorted", [False, True])
def test_tangent_matches_central_differences(element, distorted):
    model = one_element(element, distorted)
    e = random_deformation(model, 0.2, seed=5)
    K = model.stiffness_matrix(e).toarray()
    h = 1e-6
    fd = np.empty_like(K)
    for j in range(model.n_dof):
        d = np.zeros(model.n_dof)
        d[j] = h
        fd[:, j] = (model.elastic_forces(e + d) - model.elastic_forces(e - d)) / (2 * h)
    assert np.abs(fd - K).max() / np.abs(K).max() < 1e-6
    np.testing.assert_allclose(K, K.T, atol=1e-12 * np.abs(K).max())


def test_elastic_force_matches_differences_of_strain_energy(element):
    model = one_element(element, True)
    e = random_deformation(model, 0.2, seed=6)
    F = model.elastic_forces(e)
    h = 1e-6
    fd = np.array([(model.strain_energy(e + h * u) - model.strain_energy(e - h * u)) / (2 * h)
                   for u in np.eye(model.n_dof)])
    assert np.abs(fd - F).max() / np.abs(F).max() < 1e-6


def test_strain_increment_is_the_strain_variation_along_a_direction(element):
    """dE/de . phi from the strain treatment's ``increment`` (used for modal energies) equals
    the variation that its ``strain`` returns, for a deformed distorted element; the element
    set's ``strain_increment`` (with the change of condensed enhanced parameters) equals central
    differences of the strain the element uses (``stresses``)."""
    model = one_element(element, True)
    s = model.element_set
    e_el = model.dofmap.gather(random_deformation(model, 0.2, seed=8))
    phi = model.dofmap.gather(np.random.default_rng(9).standard_normal(model.n_dof))
    _, dE = s.variant.strain.strain(s.tables, s.data, e_el)
    ref = np.einsum("eqIkc,ekc->eqI", dE.reshape(dE.shape[:3] + (16, 3)), phi)
    got = s.variant.strain.increment(s.tables, s.data, e_el, phi[None])[0]
    assert np.abs(got - ref).max() < 1e-10 * np.abs(ref).max()
    h = 1e-6
    fd = (s.stresses(e_el + h * phi)[0] - s.stresses(e_el - h * phi)[0]) / (2 * h)
    got = s.strain_increment(e_el, phi)
    assert np.abs(got - fd).max() < 1e-7 * np.abs(fd).max()
    both = s.strain_increment(e_el, np.stack([phi, 2 * phi]))
    assert np.abs(both[0] - got).max() < 1e-12 * np.abs(got).max()
    assert np.abs(both[1] - 2 * got).max() < 2e-12 * np.abs(got).max()


def test_consistent_loads_carry_the_total_load():
    mesh = ancf.rectangle(2.0, 1.0, 3, 2, 0.05)
    model = ancf.Model(mesh, ancf.Material(1e9, 0.3, rho=1000.0))
    b = np.array([1.0, -2.0, 3.0])
    from ancf import loads
    F = loads.body_force(model, b).reshape(-1, 4, 3)
    np.testing.assert_allclose(F[:, 0].sum(axis=0), b * 2.0 * 1.0 * 0.05, rtol=1e-12)
    P = loads.pressure(model, -7.0).reshape(-1, 4, 3)
    np.testing.assert_allclose(P[:, 0].sum(axis=0), [0, 0, -7.0 * 2.0], atol=1e-12)
    G = loads.body_force(model, 1000.0 * np.array([0, 0, -9.81])).reshape(-1, 4, 3)
    np.testing.assert_allclose(G[:, 0].sum(axis=0)[2], -9.81 * 1000 * 0.1, rtol=1e-12)


def test_end_moment_tangent_matches_central_differences():
    mesh = ancf.rectangle(1.0, 0.2, 2, 2, 0.01)
    model = ancf.Model(mesh, ancf.Material(1e9, 0.0))
    model.add_end_moment(mesh.edge("x1"), 3.0, (0, -1, 0))
    load = model.dependent_loads[0]
    e = random_deformation(model, 0.3, seed=7)
    K = model.load_stiffness(e).toarray()
    h = 1e-6
    fd = np.array([(model.external_forces(e + h * u) - model.external_forces(e - h * u)) / (2 * h)
                   for u in np.eye(model.n_dof)]).T
    np.testing.assert_allclose(K, fd, atol=1e-6 * np.abs(K).max())
    # the force is the gradient of the potential M theta
    f = load.force(e)
    fp = np.array([(load.potential(e + h * u) - load.potential(e - h * u)) / (2 * h) for u in np.eye(model.n_dof)])
    np.testing.assert_allclose(f, fp, atol=1e-7 * np.abs(f).max())


def test_compiled_kernel_equals_the_numpy_reference(element, monkeypatch):
    """Forces, tangent, energy, forces alone (no dE formed in the compiled kernel), stresses and
    discrete-gradient forces of the compiled staged kernel and of the NumPy integration stage,
    on a deformed distorted patch."""
    from ancf import kernels
    if not kernels.HAVE_NUMBA:
        pytest.skip("numba not installed")
    model = ancf.Model(distorted_2x2(), ancf.Material(2e9, 0.3), element=element)
    s = model.element_set
    e_el = model.dofmap.gather(random_deformation(model, 0.1, seed=8))
    e2_el = model.dofmap.gather(random_deformation(model, 0.1, seed=9))
    out = {}
    for compiled in (True, False):
        monkeypatch.setattr(kernels, "COMPILED", compiled)
        assert s.kernel == ("compiled" if compiled else "numpy")
        out[compiled] = (s.response(e_el, True) + s.response(e_el, False)[::2] + s.stresses(e_el)
                         + (s.algorithmic_forces(e_el, e2_el),))
    for a, b in zip(out[True], out[False]):
        assert np.abs(a - b).max() <= 1e-12 * np.abs(b).max()


@pytest.mark.parametrize("compiled", [True, False])
def test_fixed_pattern_assembly_equals_an_independent_coo_sum(compiled, monkeypatch):
    """Scatter of element matrices (and of K16 (x) I_3) into the fixed CSR pattern vs scipy's
    COO sum of the same entries, on an irregular mesh; both the compiled and the NumPy path
    (pattern and scatter)."""
    from ancf import assembly
    if not compiled:
        monkeypatch.setattr(assembly, "scatter_blocks", None)
        monkeypatch.setattr(assembly, "scatter_kron3", None)
        monkeypatch.setattr(assembly, "fill_indices", None)
    elif assembly.scatter_blocks is None:
        pytest.skip("numba not installed")
    mesh = ancf.rectangle(1.0, 0.6, 3, 2, 0.01)
    mesh = mesh.subset([4, 0, 5, 2, 1, 3])  # elements in no particular order
    dm = assembly.DofMap(mesh)
    rng = np.random.default_rng(3)
    K_el = rng.standard_normal((mesh.n_elements, 48, 48))
    rows = np.repeat(dm.dofs, 48, axis=1).ravel()
    cols = np.tile(dm.dofs, (1, 48)).ravel()
    ref = sp.coo_matrix((K_el.ravel(), (rows, cols)), shape=(mesh.n_dof,) * 2).toarray()
    assert np.abs(dm.scatter_matrix(K_el).toarray() - ref).max() < 1e-12
    K16 = rng.standard_normal((mesh.n_elements, 16, 16))
    kron = np.einsum("ekm,cd->ekcmd", K16, np.eye(3)).reshape(-1, 48, 48)
    ref = sp.coo_matrix((kron.ravel(), (rows, cols)), shape=(mesh.n_dof,) * 2).toarray()
    assert np.abs(dm.block_matrix(K16).toarray() - ref).max() < 1e-12


def test_compiled_tables_equal_the_numpy_tables_on_a_curved_distorted_mesh(monkeypatch):
    """Quadrature tables (shape functions with nodal scaling, d rbar/d xi, frame, dS/dX, F at e0,
    volume weights) from the compiled builder and from the NumPy code, on a distorted mesh
    bent into a shell z = 0.3 x^2 (gradients r_x tilted to match)."""
    from ancf import basis, kernels
    if basis.build_tables is None:
        pytest.skip("numba not installed")
    mesh = distorted_2x2()
    x = mesh.e0[:, 0, 0].copy()
    mesh.e0[:, 0, 2] = 0.3 * x**2
    mesh.e0[:, 1, 2] = 0.6 * x
    monkeypatch.setattr(kernels, "COMPILED", True)
    a = basis.Tables(mesh)
    monkeypatch.setattr(kernels, "COMPILED", False)
    b = basis.Tables(mesh)
    assert np.ptp(a.R[..., 2, 2]) > 0.1  # the frame really turns over the shell
    for name in ("S", "dS", "J0", "R", "B", "R0", "dV"):
        ref = getattr(b, name)
        assert np.abs(getattr(a, name) - ref).max() <= 1e-13 * np.abs(ref).max(), name
