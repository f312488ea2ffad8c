"""Materials in case files (laws, laminates, named materials, regions) and the per-ply VTK output."""
import tomllib

import numpy as np
import pytest

import ancf
from ancf.case import run_case
from ancf.case.build import build_model
from ancf.case.schema import validate
from ancf.cli.main import main

LAMINATE = """
title = "a [0/90/90/0] cantilever under its weight"
[geometry]
type = "rectangle"
lx = 0.5
ly = 0.5
nx = 8
ny = 1
thickness = 0.001

[element]
name = "P48"

[material]
law = "laminate"
plies = [{material = "cfrp", thickness = 0.25e-3, angle = 0}, {material = "cfrp", thickness = 0.25e-3, angle = 90},
         {material = "cfrp", thickness = 0.25e-3, angle = 90}, {material = "cfrp", thickness = 0.25e-3, angle = 0}]

[materials.cfrp]
law = "orthotropic"
E = [177e9, 10.8e9, 10.8e9]
nu = [0.0, 0.0, 0.0]
G = [7.6e9, 7.6e9, 8.504e9]
rho = 7800

[[constraints]]
edge = "x0"
fix = "all"

[[loads]]
type = "gravity"
g = [0.0, 0.0, -9.81]

[analysis]
type = "static"
steps = 2

[output]
plots = false
"""


def test_laminate_case_builds_the_laminate_and_writes_ply_stresses(tmp_path):
    case = validate(tomllib.loads(LAMINATE))
    assert case["material"]["rho"] == pytest.approx(7800)  # the plies' mean density
    model, _ = build_model(case)
    lam = model.material
    assert isinstance(lam, ancf.Laminate) and [p.angle_deg for p in lam.layers] == [0, 90, 90, 0]
    run_case(case, str(tmp_path))
    import meshio
    vtu = meshio.read(tmp_path / "result.vtu")
    ply, face = vtu.point_data["ply"], vtu.point_data["face"]
    assert sorted(set(ply.tolist())) == [0, 1, 2, 3] and sorted(set(face.tolist())) == [0, 1]
    S, Sp = vtu.point_data["pk2_stress"], vtu.point_data["ply_stress"]
    zero, ninety = (ply == 0), (ply == 1)
    np.testing.assert_allclose(Sp[zero], S[zero], atol=1e-9 * np.abs(S).max())  # 0 deg: the local frame
    # 90 deg: axis 1 of the ply frame is the local y axis
    np.testing.assert_allclose(Sp[ninety][:, [0, 1, 2, 5]], S[ninety][:, [1, 0, 2, 5]] * [1, 1, 1, -1],
                               atol=1e-9 * np.abs(S).max())
    # the bending stress along the span jumps at the 0/90 interface (same strain, E1 vs E2)
    e = model.solve_static(steps=2).e
    top0 = model.element_set_of([0]).at_points([[0.0, 0.0, -0.5]], plies=0).stresses(model.dofmap.gather(e)[:1])[1]
    bot1 = model.element_set_of([0]).at_points([[0.0, 0.0, -0.5]], plies=1).stresses(model.dofmap.gather(e)[:1])[1]
    assert top0[0, 0, 0] / bot1[0, 0, 0] == pytest.approx(177 / 10.8, rel=1e-9)


REGIONS = LAMINATE.replace("""[material]
law = "laminate"
plies = [{material = "cfrp", thickness = 0.25e-3, angle = 0}, {material = "cfrp", thickness = 0.25e-3, angle = 90},
         {material = "cfrp", thickness = 0.25e-3, angle = 90}, {material = "cfrp", thickness = 0.25e-3, angle = 0}]
""", """[material]
E = 2.1e11
nu = 0.3
rho = 7850

[materials.rubber]
law = "neo-hooke"
E = 5e6
nu = 0.45
rho = 1100

[[regions]]
where = "x > 0.25"
material = "rubber"
""")


def test_regions_give_elements_their_materials():
    model, _ = build_model(validate(tomllib.loads(REGIONS)))
    centres = model.mesh.nodes[model.mesh.elements].mean(axis=1)[:, 0]
    laws = [model.materials.laws[k] for k in model.materials.index]
    assert all(isinstance(m, ancf.NeoHookean) == (x > 0.25) for m, x in zip(laws, centres))
    assert all(isinstance(m, ancf.Material) == (x < 0.25) for m, x in zip(laws, centres))
    assert model.material.rho == 1100  # the smallest density used


BAD = {
    "unknown ply material": ('material = "cfrp", thickness = 0.25e-3, angle = 0}, {', 'material = "gfrp", '
                             'thickness = 0.25e-3, angle = 0}, {', "[material] plies[0] material = 'gfrp'"),
    "orthotropic with one E": ("E = [177e9, 10.8e9, 10.8e9]", "E = 177e9", "E = 177000000000.0"),
    "laminate with rho": ('law = "laminate"', 'law = "laminate"\nrho = 1.0', "densities of its plies"),
    "plies too thick": ("thickness = 0.001", "thickness = 0.0009", "add up to 0.001"),
    "unknown law": ('law = "orthotropic"', 'law = "ogden"', "expected one of svk"),
    "bad compliance": ("nu = [0.0, 0.0, 0.0]", "nu = [4.1, 0.0, 0.0]", "not positive definite"),
}


@pytest.mark.parametrize("name", BAD)
def test_malformed_material_tables_fail_with_one_clear_error(name, tmp_path, capsys):
    old, new, message = BAD[name]
    assert old in LAMINATE
    path = tmp_path / "bad.toml"
    path.write_text(LAMINATE.replace(old, new, 1))
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert message in err and str(path) in err and err.count("error:") == 1


def test_unknown_region_material_is_named(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(REGIONS.replace('material = "rubber"', 'material = "cork"'))
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    assert "[[regions]] #1 material = 'cork'" in capsys.readouterr().err
