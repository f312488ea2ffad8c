"""Symmetry planes (Model.fix_symmetry): the coordinates the mirror image keeps, in any nodal
frame along or across the plane; a half model equals the full one; oblique cases are refused."""
import numpy as np
import pytest

import ancf
from ancf.errors import ConstraintError
from ancf.studies import path_benchmarks as pb, table1


def _fixed_by_symmetry(model, nodes, normal):
    fresh = ancf.Model(model.mesh, ancf.Material(1e9, 0.3), element="P48")
    return set(fresh.fix_symmetry(nodes, normal).fixed_dofs.tolist())


def _fixed_by_names(model, nodes, names):
    fresh = ancf.Model(model.mesh, ancf.Material(1e9, 0.3), element="P48")
    return set(fresh.fix(nodes, names).fixed_dofs.tolist())


def test_symmetry_fixes_what_the_hand_written_planes_fix():
    """Table 1's quarter plate (flat), the hinged roof's crown and mid-section (curved frames)
    and the pull-out cylinder's three planes (a frame turned by 90 degrees on one of them)."""
    plate = table1.build_model("P48", 0.3, 8)
    mesh = plate.mesh
    assert _fixed_by_symmetry(plate, mesh.edge("x0"), (1, 0, 0)) == _fixed_by_names(
        plate, mesh.edge("x0"), ["r1", "ry1", "rz1", "rx2", "rx3"])
    assert _fixed_by_symmetry(plate, mesh.edge("y0"), (0, -1, 0)) == _fixed_by_names(
        plate, mesh.edge("y0"), ["r2", "rx2", "rz2", "ry1", "ry3"])
    roof, _ = pb.roof(n=4)
    X = roof.mesh.nodes
    crown = np.flatnonzero(np.abs(X[:, 0]) < 1e-6)
    mid = np.flatnonzero(np.abs(X[:, 1]) < 1e-6)
    assert _fixed_by_symmetry(roof, crown, (1, 0, 0)) == _fixed_by_names(roof, crown, ["r1", "ry1", "rz1", "rx2", "rx3"])
    assert _fixed_by_symmetry(roof, mid, (0, 1, 0)) == _fixed_by_names(roof, mid, ["r2", "rx2", "rz2", "ry1", "ry3"])
    cyl, _ = pb.pullout_cylinder(4)
    side = np.flatnonzero(np.abs(cyl.mesh.nodes[:, 2]) < 1e-6)
    assert len(side) == 5
    assert _fixed_by_symmetry(cyl, side, (0, 0, 1)) == _fixed_by_names(cyl, side, ["r3", "ry3", "rz3", "rx1", "rx2"])


def test_half_model_with_a_symmetry_plane_equals_the_full_model():
    """A plate clamped at both ends, sagging nonlinearly under its weight: the half with a
    symmetry plane at mid-span moves as the full plate does, node by node."""
    def plate(length, nx, clamp):
        mesh = ancf.rectangle(length, 0.5, nx, 2, 0.02)
        model = ancf.Model(mesh, ancf.Material(2e7, 0.3, 1000.0), element="P48")
        for edge in clamp:
            model.fix(mesh.edge(edge), "all")
        model.add_gravity((0, 0, -9.81))
        return mesh, model
    mesh_f, full = plate(2.0, 6, ("x0", "x1"))
    mesh_h, half = plate(1.0, 3, ("x0",))
    half.fix_symmetry(mesh_h.edge("x1"), (1, 0, 0))
    rf = full.solve_static(steps=2)
    rh = half.solve_static(steps=2)
    u_f = (rf.e - full.e0).reshape(-1, 12)
    u_h = (rh.e - half.e0).reshape(-1, 12)
    sag = np.abs(u_h[:, 2]).max()
    assert sag > 0.05  # 3 % of the span: well beyond the linear range
    for i, X in enumerate(mesh_h.nodes):
        j = mesh_f.nearest_node(X)
        np.testing.assert_allclose(u_h[i], u_f[j], atol=1e-8 * sag)


def test_oblique_symmetry_planes_are_refused_by_name():
    mesh = ancf.cylindrical_panel(2.0, 1.0, 1.0, 4, 2, 0.01)
    model = ancf.Model(mesh, ancf.Material(1e9, 0.3))
    edge = np.flatnonzero(np.abs(mesh.nodes[:, 0] - mesh.nodes[:, 0].max()) < 1e-9)
    with pytest.raises(ConstraintError, match="oblique to the coordinate axes"):
        model.fix_symmetry(edge, (1, 1, 0))
    with pytest.raises(ConstraintError, match=r"node \d+ lies .* off the plane"):
        model.fix_symmetry([0, 1, 2], (0, 0, 1))
    with pytest.raises(ConstraintError, match=rf"at node {edge[0]} the gradient rx is oblique"):
        model.fix_symmetry(edge, (0, 0, 1))  # the straight edge of the panel: its arc tangent is tilted
    with pytest.raises(ConstraintError, match="not all zero"):
        model.fix_symmetry(edge, (0, 0, 0))
    assert len(model.fixed_dofs) == 0  # nothing half-done
