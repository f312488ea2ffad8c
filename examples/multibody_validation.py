"""The validation table of docs/multibody.md: every acceptance problem against its exact value.

    PYTHONPATH=src python examples/multibody_validation.py [--long]

prints the table as docs/multibody.md shows it, one row per entry of PROBLEMS (the tests in
tests/test_multibody*.py assert the same numbers with their tolerances; tests/test_docs.py
checks that the doc's table lists these rows with these values; ``--long`` runs the double
pendulum for 10 s and the spin-up for 20 s)."""
import argparse
from functools import lru_cache

import numpy as np
from scipy.special import ellipk

import ancf
from ancf.multibody import examples as ex

G = 9.81


def tip_deflection(long):
    model, body, joints = ex.tip_body_cantilever()
    body.add_force((0.0, 0.0, -ex.M_TIP * G))
    r = model.solve_static()
    return r.body_position(body)[2], -ex.M_TIP * G * ex.L ** 3 / (3 * ex.EI), 0.005


def tip_body_frequency(long):
    model, body, joints = ex.tip_body_cantilever()
    return model.solve_modes(1).omega[0], ex.euler_bernoulli_tip_mass_omega(), 0.005


def revolute_period(long):
    model, mesh, pivot, tip, joint, omega0 = ex.hinged_plate()
    T = 4 * ellipk(0.5) / omega0
    hist = model.integrate(0.8 * T, 2e-3, rho_inf=0.8)
    p = hist.positions(tip) - hist.positions(pivot)
    th, t = np.arctan2(p[:, 0], -p[:, 2]), hist.t
    k = np.flatnonzero(np.sign(th[:-1]) != np.sign(th[1:]))
    c = t[k] + (t[k + 1] - t[k]) * th[k] / (th[k] - th[k + 1])
    return 2 * (c[1] - c[0]), T, 0.001


@lru_cache(maxsize=None)
def _folded_tip():
    a = c = 0.5
    model, top, folds, EI = ex.folded_strip()
    P = 1e-4 * a * EI / (c ** 2 * (c / 3 + a))
    for n in top:
        model.add_point_force(int(n), (P / len(top), 0, 0))
    r = model.solve_static()
    return np.mean([r.displacement(int(n)) for n in top], axis=0), P, a, c, EI


def folded_ux(long):
    u, P, a, c, EI = _folded_tip()
    return u[0], P * c ** 2 * (c / 3 + a) / EI, 0.01


def folded_uz(long):
    u, P, a, c, EI = _folded_tip()
    return u[2], -P * c * a ** 2 / (2 * EI), 0.01


@lru_cache(maxsize=None)
def _double_pendulum(long):
    t_end, dt = (10.0, 1e-3) if long else (0.4, 2e-3)
    model = ex.double_pendulum(1e8 if long else 1e7)
    return model.integrate(t_end, dt, newton_tol=1e-10, output_every=10)


def pendulum_drift(long):
    en = _double_pendulum(long).energy
    total = en["kinetic"] + en["strain"] + en["potential"]
    return np.abs(total - total[0]).max() / np.abs(en["potential"]).max(), 0.0, 1e-6


def pendulum_residual(long):
    return _double_pendulum(long).constraint_residual.max(), 0.0, 1e-9


def _bystander_plate():
    """A clamped plate the bodies do not touch (a model always has a plate)."""
    mesh = ancf.rectangle(0.2, 0.1, 1, 1, 0.01)
    model = ancf.Model(mesh, ancf.Material(1e9, 0.3, 1000.0))
    model.fix(mesh.edge("x0"), "all")
    return model


def hanging_body(long):
    mesh = ancf.rectangle(0.2, 0.05, 2, 1, 0.005)
    model = ancf.Model(mesh, ancf.Material(2e11, 0.3, 7800.0))
    model.fix(mesh.edge("x0"), "all")
    model.add_gravity((0, 0, -G))
    m, d, I_cm = 2.0, 0.4, np.array([0.01, 0.03, 0.025])
    body = model.add_body(ancf.RigidBody(m, I_cm, (1.0, 0.0, -d)))
    model.add_joint("revolute", ancf.GROUND, body, point=(1.0, 0.0, 0.0), axis=(0, 1, 0))
    return model.solve_modes(2).omega[0], np.sqrt(m * G * d / (I_cm[1] + m * d * d)), 1e-9


def driven_hinge(long):
    """max |torque - I_zz theta''(t_f)| / I_zz, t_f the multipliers' time t_(n+1-a_f)."""
    model = _bystander_plate()
    Izz, dt = 0.3, 1e-3
    body = model.add_body(ancf.RigidBody(2.0, (0.2, 0.25, Izz), (1.0, 0.0, 0.0)))
    hinge = model.add_joint("revolute", ancf.GROUND, body, point=(1.0, 0.0, 0.0), axis=(0, 0, 1))
    model.add_driver(hinge, angle=lambda t: 0.5 * t * t + 0.1 * np.sin(5 * t))
    hist = model.integrate(0.5, dt, rho_inf=0.8)
    torque = hist.reaction(hinge)[1][20:, 2]
    t_f = hist.t[20:] - 0.8 / 1.8 * dt
    return np.abs(torque - Izz * (1.0 - 2.5 * np.sin(5 * t_f))).max() / Izz, 0.0, 1e-3


def slider_spring(long):
    model = _bystander_plate()
    m, k = 2.0, 800.0
    body = model.add_body(ancf.RigidBody(m, (0.1, 0.1, 0.1), (1.0, 0.0, 0.0)))
    model.add_joint("prismatic", ancf.GROUND, body, point=(1.0, 0.0, 0.0), axis=(1, 0, 0))
    model.add_spring("translational", ancf.GROUND, body, k, point_a=(0.5, 0.0, 0.0))
    return model.solve_modes(1).omega[0], np.sqrt(k / m), 1e-9


def torsion_spring(long):
    model = _bystander_plate()
    I, k = 0.05, 5.0
    body = model.add_body(ancf.RigidBody(1.0, (0.04, 0.045, I), (1.0, 0.0, 0.0)))
    model.add_joint("revolute", ancf.GROUND, body, point=(1.0, 0.0, 0.0), axis=(0, 0, 1))
    model.add_spring("rotational", ancf.GROUND, body, k, 0.02, axis=(0, 0, 1))
    return model.solve_modes(1).omega[0], np.sqrt(k / I), 1e-9


def deployed_panel(long):
    model, hinge, bus, tip = ex.deploy_panel(8, 1.0)
    hist = model.integrate(1.65, 5e-3, rho_inf=0.9)
    return ex.ringing_omega(hist, tip, 1.0), ex.cantilever_omega(), 0.005


def spin_up(long):
    model, hub, hinge, tip = ex.spinup_strip(8)
    t_end = 20.0 if long else 5.0
    hist = model.integrate(t_end, 0.01 if long else 0.025, rho_inf=0.8, output_every=5 if long else 1)
    u, w = ex.rotating_frame_tip(hist, tip)
    return w.min(), ex.rotating_beam_reference(hist.t).min(), 0.02


#: (the row's problem as the doc names it, the function giving (ancf, exact, tolerance));
#: a relative difference where exact != 0, else an absolute one
PROBLEMS = [
    ("cantilever (16 x 1, nu = 0) + 5 kg tip body welded to the tip nodes: tip deflection under its weight, "
     "m g L^3 / 3EI [m]", tip_deflection),
    ("the same: first bending frequency, Euler-Bernoulli with tip mass and rotary inertia (4x4 determinant "
     "root; the rotary inertia moves it by 5 %) [rad/s]", tip_body_frequency),
    ("stiff plate on a revolute joint (rigid compound pendulum), period at 90 deg, 4 K(1/2) / omega_0 [s]",
     revolute_period),
    ("L-shaped strip folded at 90 deg (8 + 8 elements, welded fold nodes), tip load P along x: "
     "u_x = P c^2 (c/3 + a) / EI [m]", folded_ux),
    ("the same: u_z = -P c a^2 / 2EI [m]", folded_uz),
    ("double pendulum (rigid arm + plate), energy-conserving, 0.4 s at dt = 2e-3 (--long: 10 s at 1e-3): "
     "energy drift / energy exchanged", pendulum_drift),
    ("the same: max constraint residual", pendulum_residual),
    ("hanging rigid body on a hinge (modes, gravity stiffness from the multipliers): omega = sqrt(m g d / I) "
     "[rad/s]", hanging_body),
    ("driven hinge theta(t) = t^2/2 + 0.1 sin 5t: largest deviation of the reaction torque from "
     "I_zz theta''(t_f), over I_zz", driven_hinge),
    ("slider on a spring (prismatic joint): omega = sqrt(k/m) [rad/s]", slider_spring),
    ("body on a torsion spring (revolute joint): omega = sqrt(k/I) [rad/s]", torsion_spring),
    ("deployed panel (below), deployed in 1 s: ringing frequency vs Euler-Bernoulli cantilever [rad/s]",
     deployed_panel),
    ("spin-up (below), 5 s at dt = 0.025 s (--long: 20 s at 0.01 s): largest tip lag vs the stiffened "
     "rotating beam [m]", spin_up),
]

HEADER = ["| problem | ancf | exact / reference | difference | tolerance |", "|---|---|---|---|---|"]


def row(name, ours, ref, tol):
    """One line of the table."""
    diff = abs(ours / ref - 1) if ref else abs(ours)
    kind = "relative" if ref else "absolute"
    return f"| {name} | {ours:.6g} | {ref:.6g} | {diff:.2e} ({kind}) | {tol:g} |"


def rows(long=False):
    """(name, ancf, exact, tolerance) of every problem."""
    return [(name, *fn(long)) for name, fn in PROBLEMS]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--long", action="store_true")
    args = ap.parse_args(argv)
    print("\n".join(HEADER))
    for name, fn in PROBLEMS:
        print(row(name, *fn(args.long)), flush=True)


if __name__ == "__main__":
    main()
