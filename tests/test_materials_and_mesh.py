"""Input validation: materials and meshes give one clear error naming the parameter."""
import numpy as np
import pytest

import ancf


@pytest.mark.parametrize("kwargs, name", [
    (dict(E=0.0, nu=0.3), "E"), (dict(E=-1.0, nu=0.3), "E"), (dict(E=float("nan"), nu=0.3), "E"),
    (dict(E=1.0, nu=0.5), "nu"), (dict(E=1.0, nu=0.7), "nu"), (dict(E=1.0, nu=-1.0), "nu"),
    (dict(E=1.0, nu=float("nan")), "nu"), (dict(E=1.0, nu=0.3, rho=-1.0), "rho"),
    (dict(E=1.0, nu=0.3, rho=float("nan")), "rho"), (dict(E="steel", nu=0.3), "E"),
])
def test_invalid_material_parameter_raises_value_error_naming_it(kwargs, name):
    with pytest.raises(ValueError, match=rf"^{name} ="):
        ancf.Material(**kwargs)


def test_rectangle_numbering_follows_the_contract():
    mesh = ancf.rectangle(2.0, 1.0, 4, 2, 0.01)
    i, j = 3, 1
    node = j * (4 + 1) + i
    np.testing.assert_allclose(mesh.nodes[node], [i * 2.0 / 4, j * 1.0 / 2, 0.0])
    # element 5 = second row, second column; nodes counter-clockwise from (-1, -1)
    np.testing.assert_array_equal(mesh.elements[5], [6, 7, 12, 11])
    assert mesh.n_dof == 12 * 15
    np.testing.assert_allclose(mesh.e0[:, 1:], np.broadcast_to(np.eye(3), (15, 3, 3)))


@pytest.mark.parametrize("args", [(1, 1, 0, 1, 0.01), (1, 1, 2, 0, 0.01), (1, 1, 1, 1, 0.0),
                                  (1, 1, 1, 1, -0.01), (0, 1, 1, 1, 0.01), (1, 1, 1.5, 1, 0.01)])
def test_bad_mesh_parameters_raise_mesh_error(args):
    with pytest.raises(ancf.MeshError):
        ancf.rectangle(*args)


def test_empty_quad_mesh_is_rejected():
    with pytest.raises(ancf.MeshError, match="n_elem"):
        ancf.quad_mesh(np.zeros((4, 2)), np.zeros((0, 4), dtype=int), 0.01)


def test_edges_and_predicates_select_nodes():
    mesh = ancf.rectangle(1.0, 0.5, 4, 2, 0.01)
    np.testing.assert_array_equal(mesh.edge("x0"), [0, 5, 10])
    np.testing.assert_array_equal(mesh.edge("y1"), [10, 11, 12, 13, 14])
    np.testing.assert_array_equal(mesh.nodes_where(lambda x, y, z: x > 0.9), [4, 9, 14])
    with pytest.raises(ancf.MeshError):
        mesh.edge("z0")
