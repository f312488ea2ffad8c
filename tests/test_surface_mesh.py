"""Curved reference geometry from a map (ancf.surface_mesh): exact nodal frames and metric,
the former cylinder and annulus constructions reproduced, differences as accurate as stated,
a non-orthogonal parametrisation equal to the general quadrilateral mesh of the same elements."""
import numpy as np
import pytest

import ancf
from ancf.errors import MeshError


def sphere(R):
    def X(t, p):  # t: polar angle, p: azimuth
        return R * np.sin(t) * np.cos(p), R * np.sin(t) * np.sin(p), R * np.cos(t)
    return X


def test_sphere_frames_are_the_exact_tangents_and_normal():
    """A hemisphere band (polar angle 18 to 90 degrees): nodes on the sphere, r_z the outward
    unit normal, r_x the unit meridian tangent, the frame orthonormal, and J's parametric
    derivatives equal to the map's (differences to 1e-9 of the radius)."""
    R = 10.0
    t = np.radians(np.linspace(18.0, 90.0, 7))
    p = np.radians(np.linspace(0.0, 90.0, 5))
    mesh = ancf.surface_mesh(sphere(R), t, p, 0.04)
    X = mesh.nodes
    np.testing.assert_allclose(np.linalg.norm(X, axis=1), R, rtol=1e-14)
    rx, ry, rz = mesh.e0[:, 1], mesh.e0[:, 2], mesh.e0[:, 3]
    np.testing.assert_allclose(rz, X / R, atol=1e-9)
    T, P = np.meshgrid(t, p, indexing="xy")
    meridian = np.stack([np.cos(T) * np.cos(P), np.cos(T) * np.sin(P), -np.sin(T)], axis=-1).reshape(-1, 3)
    np.testing.assert_allclose(rx, meridian, atol=1e-9)
    frames = np.stack([rx, ry, rz], axis=1)
    np.testing.assert_allclose(np.einsum("nij,nkj->nik", frames, frames), np.broadcast_to(np.eye(3), frames.shape),
                               atol=1e-12)
    # the element's d r / d eta at its first node: X_p dp / 2, X_p = R sin t (-sin p, cos p, 0)
    el = mesh.elements[0]
    dp = p[1] - p[0]
    deta = mesh.e0[el[0], 1:].T @ mesh.J[0, 0, :, 1]
    t0, p0 = t[0], p[0]
    np.testing.assert_allclose(deta, R * np.sin(t0) * np.array([-np.sin(p0), np.cos(p0), 0.0]) * dp / 2, atol=1e-9 * R)
    assert mesh.edge("u0").tolist() == [j * 7 for j in range(5)]
    assert mesh.edge("v1").tolist() == list(range(28, 35))


def test_cylinder_and_annulus_are_surface_meshes():
    """cylindrical_panel and the annular plate, built by surface_mesh with exact tangents, are
    the constructions written out here; by differences they agree to 1e-11."""
    R, angle, L = 3.0, 1.2, 2.0
    c = ancf.cylindrical_panel(R, angle, L, 5, 3, 0.05)
    phi = np.tile(np.linspace(-angle / 2, angle / 2, 6), 4)
    y = np.repeat(np.linspace(0, L, 4), 6)
    np.testing.assert_allclose(c.nodes, np.column_stack([R * np.sin(phi), y, R * np.cos(phi)]), atol=1e-14)
    np.testing.assert_allclose(c.e0[:, 1], np.column_stack([np.cos(phi), 0 * phi, -np.sin(phi)]), atol=1e-15)
    np.testing.assert_allclose(c.e0[:, 2], np.tile([0.0, 1.0, 0.0], (24, 1)), atol=1e-15)
    np.testing.assert_allclose(c.e0[:, 3], np.column_stack([np.sin(phi), 0 * phi, np.cos(phi)]), atol=1e-15)
    np.testing.assert_allclose(c.J[:, :, 0, 0], R * angle / 5 / 2, rtol=1e-14)
    np.testing.assert_allclose(c.J[:, :, 1, 1], L / 3 / 2, rtol=1e-14)
    fd = ancf.surface_mesh(lambda p, y: (R * np.sin(p), y, R * np.cos(p)), np.linspace(-angle / 2, angle / 2, 6),
                           np.linspace(0, L, 4), 0.05)
    np.testing.assert_allclose(fd.e0, c.e0, atol=1e-11)
    np.testing.assert_allclose(fd.J, c.J, atol=1e-11)
    from ancf.mesh import annular_plate
    a = annular_plate(6.0, 10.0, 4, 12, 0.03)
    r = np.tile(np.linspace(6, 10, 5), 13)
    th = np.repeat(np.linspace(0, 2 * np.pi, 13), 5)
    np.testing.assert_allclose(a.e0[:, 2], np.column_stack([-np.sin(th), np.cos(th), 0 * th]), atol=1e-15)
    np.testing.assert_allclose(a.J[:, :, 1, 1], r[a.elements] * (2 * np.pi / 12) / 2, rtol=1e-14)


def test_oblique_parametrisation_equals_the_quadrilateral_mesh_of_the_same_elements():
    """A parallelogram plate from the sheared map (u + 0.3 v, v, 0): the same e0 and J as
    quad_mesh's bilinear construction, and so the same deflection under a pressure."""
    u, v = np.linspace(0, 1, 4), np.linspace(0, 0.6, 3)
    sm = ancf.surface_mesh(lambda a, b: (a + 0.3 * b, b, 0 * a), u, v, 0.01)
    qm = ancf.quad_mesh(sm.nodes, sm.elements, 0.01)
    np.testing.assert_allclose(sm.e0, qm.e0, atol=1e-11)
    np.testing.assert_allclose(sm.J, qm.J, atol=1e-11)
    w = []
    for mesh in (sm, qm):
        model = ancf.Model(mesh, ancf.Material(2.1e11, 0.3), element="P48ans-eas")
        model.fix(sm.edge("u0"), "all")  # the edge u = 0 (x = 0.3 y): the same nodes in both
        model.add_pressure(1e3)
        w.append(model.solve_static(linear=True).displacement(len(mesh.nodes) - 1))
    np.testing.assert_allclose(w[0], w[1], rtol=1e-9, atol=1e-12)
    assert abs(w[0][2]) > 0


def test_bad_maps_are_refused_in_one_line():
    with pytest.raises(MeshError, match="strictly increasing"):
        ancf.surface_mesh(sphere(1.0), [0.3, 0.2], [0, 1], 0.01)
    with pytest.raises(MeshError, match=r"at node 0 .* \(a pole"):
        ancf.surface_mesh(sphere(1.0), np.linspace(0, 1, 3), np.linspace(0, 1, 3), 0.01)  # the pole t = 0
    with pytest.raises(MeshError, match="returned shape"):
        ancf.surface_mesh(lambda a, b: a + b, [0, 1], [0, 1], 0.01)
    with pytest.raises(MeshError, match="failed at the grid points: ZeroDivisionError"):
        ancf.surface_mesh(lambda a, b: 1 / 0, [0, 1], [0, 1], 0.01)
    with pytest.raises(MeshError, match="not finite"), np.errstate(invalid="ignore"):
        ancf.surface_mesh(lambda a, b: (np.log(a - 0.5), b, 0 * a), [0, 1], [0, 1], 0.01)


def test_pinched_hemisphere_linear_on_the_exact_sphere():
    """The quarter hemisphere of MacNeal & Harder built by surface_mesh and fix_symmetry: the two
    load points move equally (in and out: the symmetry planes hold), and on 16 x 16 P48ans-eas
    the displacement under the forces of 2 (1 on the quarter) is within 1 % of the published 0.094 (-0.9 % measured;
    8 x 8: -7.3 %, 4 x 4: -74 %: membrane locking of the coarse curved meshes)."""
    from ancf.studies import path_benchmarks as pb
    model, A, B = pb.hemisphere(16)
    r = model.solve_static(linear=True)
    uA, uB = r.displacement(A), r.displacement(B)
    assert abs(uA[0] + uB[1]) < 1e-9 * abs(uA[0])
    assert abs(uA[0] / pb.HEMISPHERE["linear"] - 1) < 0.01, uA
