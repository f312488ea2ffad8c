"""Case files of type path and buckling: `ancf run` writes result.json, the load-displacement
plot, VTK, and the numbers are the API's (against Euler's load and the static solution)."""
import json

import numpy as np
import pytest

from ancf.case import run_case, validate
from ancf.cli.main import main
from ancf.errors import CaseError

STRIP = """
[geometry]
type = "rectangle"
lx = 1.0
ly = 0.1
nx = 8
ny = 1
thickness = 0.01
[material]
E = 2.1e11
nu = 0.0
[[constraints]]
edge = "x0"
fix = "all"
[[loads]]
type = "edge"
edge = "x1"
force = [FX, 0, FZ]
[analysis]
ANALYSIS
"""
EI = 2.1e11 * 0.1 * 0.01 ** 3 / 12
P_CR = np.pi ** 2 * EI / 4


def case(analysis, fx=-P_CR / 0.1, fz=0.0):
    import tomllib
    text = STRIP.replace("ANALYSIS", analysis).replace("FX", repr(fx)).replace("FZ", repr(fz))
    return validate(tomllib.loads(text), "<test>")


def test_buckling_case_reports_the_euler_load(tmp_path):
    summary = run_case(case('type = "buckling"\nmodes = 2'), str(tmp_path))
    saved = json.loads((tmp_path / "result.json").read_text())
    assert saved["analysis"] == "buckling"
    assert saved["load_factors"][0] == pytest.approx(1.0, rel=0.005)
    assert summary["load_factors"] == saved["load_factors"]
    assert (tmp_path / "buckling_modes.png").exists()
    assert len(list((tmp_path / "vtk").glob("*.vtu"))) == 2


def test_path_case_writes_the_path_and_ends_at_the_static_state(tmp_path):
    c = case('type = "path"\nsteps = 5\nat = [1.0, 0.0, 0.0]', fx=0.0, fz=-2000.0)
    summary = run_case(c, str(tmp_path))
    saved = json.loads((tmp_path / "result.json").read_text())
    assert saved["converged"] and saved["stopped"] == "load_factor"
    assert saved["load_factors"][-1] == pytest.approx(1.0)
    assert len(saved["negative_pivots"]) == len(saved["load_factors"]) == saved["steps"] + 1
    assert (tmp_path / "load_displacement.png").stat().st_size > 1000
    data = np.load(tmp_path / "path.npz")
    from ancf.case.build import build_model
    model, _ = build_model(c)
    ref = model.solve_static(rtol=1e-10).e
    np.testing.assert_allclose(data["states"][-1], ref, atol=1e-7)
    w = saved["monitored"]["displacement"]
    assert w[-1] == pytest.approx(ref[12 * saved["monitored"]["node"] + 2] - model.e0[12 * saved["monitored"]["node"] + 2])
    assert summary["steps"] == saved["steps"]


def test_path_case_by_displacement_control_from_the_command_line(tmp_path):
    text = STRIP.replace("ANALYSIS", 'type = "path"\ncontrol = "displacement"\ndisplacement = -0.2\n'
                         'at = [1.0, 0.0, 0.0]').replace("FX", "0.0").replace("FZ", "-2000.0")
    path = tmp_path / "strip.toml"
    path.write_text(text)
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    saved = json.loads((tmp_path / "out" / "result.json").read_text())
    assert saved["stopped"] == "displacement"
    assert saved["monitored"]["displacement"][-1] == pytest.approx(-0.2, abs=1e-12)


@pytest.mark.parametrize("analysis, message", [
    ('type = "path"\ncontrol = "displacement"', "needs key 'displacement'"),
    ('type = "path"\ncoordinate = "w"', "coordinate = 'w'"),
    ('type = "path"\nload_factor = 0.0', "non-zero"),
    ('type = "path"\ncontrol = "riks"', "expected one of"),
    ('type = "buckling"\nmodes = 0', "modes = 0"),
])
def test_malformed_path_and_buckling_cases_name_the_key(analysis, message):
    with pytest.raises(CaseError, match=message):
        case(analysis)
