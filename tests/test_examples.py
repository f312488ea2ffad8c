"""Every example case under examples/ reproduces its headline number (stated in its title)
against the exact or published value, within the tolerance its mesh allows.

The default run takes the quick examples as written and a shorter run of the longer ones
(fewer steps, a coarser mesh with the tolerance that mesh honestly allows); ``-m slow`` runs
those exactly as written."""
import glob
import json
import math
import os

import numpy as np
import pytest
from scipy.integrate import quad

from ancf.case import load_case, run_case

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "examples")
G = 9.81


def run(name, tmp_path, **changes):
    case = load_case(os.path.join(EXAMPLES, name))
    for section, values in changes.items():
        case[section].update(values)
    run_case(case, str(tmp_path))
    res = json.loads((tmp_path / "result.json").read_text())
    res["_folder"] = str(tmp_path)
    return case, res


def castigliano_tip(R, b, h, E, F):
    """Linear tip displacement (x, z) of a quarter-circle cantilever r(phi) = R (sin phi, cos phi),
    phi in [-pi/4, pi/4], clamped at -pi/4, tip force F = (F_x, F_z): bending and stretching
    energy, integrated to 1e-13."""
    EI, EA = E * b * h**3 / 12, E * b * h
    tip = R * np.array([np.sin(np.pi / 4), np.cos(np.pi / 4)])
    out = []
    for unit in ((1.0, 0.0), (0.0, 1.0)):
        def integrand(phi):
            d = tip - R * np.array([np.sin(phi), np.cos(phi)])
            t = np.array([np.cos(phi), -np.sin(phi)])
            M, dM = d[1] * F[0] - d[0] * F[1], d[1] * unit[0] - d[0] * unit[1]
            return (M * dM / EI + (np.dot(F, t) * np.dot(unit, t)) / EA) * R
        out.append(quad(integrand, -np.pi / 4, np.pi / 4, epsabs=0, epsrel=1e-13)[0])
    return np.array(out)


# -- headline checks: (case, result) -> None, asserting against the exact / published value
def rollup(case, res, tol):
    """The tip returns to the clamp: displacement (-L, 0, 0)."""
    L = case["geometry"]["lx"]
    u = np.array(res["points"][0]["displacement"])
    assert np.linalg.norm(u - [-L, 0.0, 0.0]) < tol * L, u


def curved_cantilever(case, res, tol):
    g, m = case["geometry"], case["material"]
    P = case["loads"][0]["force"][2] * g["length"]  # line load times width: 1 N
    exact = castigliano_tip(g["radius"], g["length"], g["thickness"], m["E"], (0.0, P))
    u = np.array(res["points"][0]["displacement"])
    assert u[2] == pytest.approx(exact[1], rel=tol)
    assert u[0] == pytest.approx(exact[0], rel=tol)
    assert abs(exact[1] * 1e3 - (-0.6119)) < 5e-5  # the number in the title


def gmsh_patch(case, res, tol):
    E, H = case["material"]["E"], case["geometry"]["thickness"]
    b, L, P = 0.5, 1.0, 10.0 * 0.5
    exact = P * L**3 / (3 * E * b * H**3 / 12) + P * L / (5 / 6 * E / 2 * b * H)
    w = [-p["displacement"][2] for p in res["points"]]
    assert w[0] == pytest.approx(exact, rel=tol) and w[1] == pytest.approx(exact, rel=tol)
    assert w[0] < exact  # converges from the stiff side
    # the file lists every third element clockwise: all are turned, none else
    assert res["reoriented_elements"] == list(range(1, 32, 3))


def table1_plate(case, res, tol):
    from ancf.studies import table1
    w = res["points"][0]["displacement"][2]
    assert w / table1.reference_deflection(0.0) == pytest.approx(table1.PAPER[("P48ps", 0.3)][32], rel=tol)


def figure2_element(case, res, tol):
    modes = res["modes"]
    assert len(modes) == 48 and res["rigid_body_modes"] == 6
    assert all(abs(m["hz"]) < 1e-3 for m in modes[:6])
    elastic = {m["index"] - 6: m["class"] for m in modes[6:]}
    assert elastic[1] == "twisting"
    assert (elastic[28], elastic[31], elastic[42]) == ("in-plane", "transverse shear", "thickness")


def figure3_free_plate(case, res, tol):
    from ancf.studies import figure3
    g = case["geometry"]
    first = res["modes"][res["rigid_body_modes"]]
    assert first["class"] == "twisting"
    ratio = first["omega"] / figure3.kirchhoff_omega(g["thickness"], nu=case["material"]["nu"],
                                                     E=case["material"]["E"], rho=case["material"]["rho"])
    assert 1.0 < ratio < 1.0 + tol  # P48 converges from above


def pendulum(case, res, tol):
    released = -res["energy"]["potential"]["final"]
    assert released > 1.0  # the plate has swung down
    assert res["energy_balance_error"] < tol * released


def drop(case, res, tol):
    t = res["t_end"]
    assert t == pytest.approx(case["analysis"]["t_end"])
    c0, c1 = np.array(res["centre_of_mass"]["initial"]), np.array(res["centre_of_mass"]["final"])
    np.testing.assert_allclose(c1 - c0, [0.0, 0.0, -0.5 * G * t * t], rtol=0, atol=tol * 0.5 * G * t * t)


def deploy_panel(case, res, tol):
    """After the driven hinge stops (t > 2 s) the held panel rings at the Euler-Bernoulli
    cantilever frequency 1.8751^2 sqrt(EI / (rho A L^4))."""
    from ancf.multibody.examples import ringing_omega
    g, m = case["geometry"], case["material"]
    with np.load(os.path.join(res["_folder"], "history.npz")) as h:
        t, e = h["t"], h["e"]
    tip = int(np.argmin(np.linalg.norm(e[0, :12 * (g["nx"] + 1) * (g["ny"] + 1)].reshape(-1, 12)[:, :3]
                                       - [g["lx"], 0.0, 0.0], axis=1)))

    class History:  # what ringing_omega reads
        pass
    hist = History()
    hist.t, hist.positions = t, lambda node: e[:, 12 * node:12 * node + 3]
    EI = m["E"] * g["ly"] * g["thickness"] ** 3 / 12
    exact = 1.8751 ** 2 * math.sqrt(EI / (m["rho"] * g["ly"] * g["thickness"] * g["lx"] ** 4))
    assert ringing_omega(hist, tip, 2.0) == pytest.approx(exact, rel=tol)
    assert abs(exact - 25.84) < 5e-3  # the number in the title


#: file -> (check, tolerance, a number the title must state)
CASES = {
    "rollup.toml": (rollup, 2e-3, "(-1, 0, 0)"),
    "curved_cantilever.toml": (curved_cantilever, 0.006, "0.6119 mm"),
    "gmsh_patch.toml": (gmsh_patch, 0.01, "5.001 mm"),
    "table1_plate.toml": (table1_plate, 1e-3, "0.9110"),
    "figure2_element.toml": (figure2_element, None, "28, 31, 42"),
    "figure3_free_plate.toml": (figure3_free_plate, 0.01, "13.468"),
    "pendulum.toml": (pendulum, 1e-6, "20.4 J"),
    "drop.toml": (drop, 1e-9, "1.22625 m"),
    "deploy_panel.toml": (deploy_panel, 0.005, "25.84 rad/s"),
}
#: the shorter default runs of the longer examples: (changes, tolerance that run allows)
QUICK = {
    "rollup.toml": ({"geometry": {"nx": 8}}, 0.02),  # 8 x 1 passes the root by 1.3 % of L
    "figure3_free_plate.toml": ({"geometry": {"nx": 8, "ny": 8}}, 0.02),  # P48 8 x 8: 1.6 % above
    "pendulum.toml": ({"analysis": {"t_end": 0.3}}, 1e-6),
    "drop.toml": ({"analysis": {"t_end": 0.1}}, 1e-9),
}


def test_every_example_has_a_headline_check():
    assert sorted(CASES) == sorted(os.path.basename(p) for p in glob.glob(os.path.join(EXAMPLES, "*.toml")))


@pytest.mark.parametrize("name", sorted(CASES))
def test_example_title_states_its_headline_number(name):
    case = load_case(os.path.join(EXAMPLES, name))
    assert CASES[name][2] in case["title"]


@pytest.mark.parametrize("name", sorted(CASES))
def test_example_headline(name, tmp_path):
    check, tol, _ = CASES[name]
    changes, quick_tol = QUICK.get(name, ({}, tol))
    case, res = run(name, tmp_path, **changes)
    check(case, res, quick_tol)
    assert list(tmp_path.rglob("*.vtu"))


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(QUICK))
def test_example_headline_as_written(name, tmp_path):
    check, tol, _ = CASES[name]
    case, res = run(name, tmp_path)
    check(case, res, tol)


def test_castigliano_reference_matches_the_classical_quarter_ring():
    """The reference itself: a quarter-circle cantilever with a tip force along the tip's
    tangent deflects (3 pi / 4 - 2) P R^3 / (E I) along it, with a radial one pi / 4 P R^3 / (E I)
    (bending only; stretching adds a relative (h / R)^2-small part)."""
    R, b, h, E = 1.0, 0.1, 1e-3, 2.1e11
    EI = E * b * h**3 / 12
    c = math.cos(np.pi / 4)
    tangent, radial = np.array([c, -c]), np.array([c, c])  # at the tip phi = pi / 4, (x, z)
    assert castigliano_tip(R, b, h, E, tangent) @ tangent == pytest.approx((3 * np.pi / 4 - 2) * R**3 / EI, rel=1e-5)
    assert castigliano_tip(R, b, h, E, radial) @ radial == pytest.approx(np.pi / 4 * R**3 / EI, rel=1e-5)
