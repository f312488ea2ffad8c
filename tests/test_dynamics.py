"""Time integration: energy, frequencies, the plate pendulum, checkpoints, bad input."""
import json

import numpy as np
import pytest

import ancf
from ancf.solvers.dynamic import stable_step
from ancf.studies import examples


def spinning_plate():
    model, _, v0 = examples.drop_model(mesh=1)
    model._F_const[:] = 0.0  # no gravity: a free spinning plate
    model.gravity_force[:] = 0.0
    return model, v0


def test_trapezoidal_rule_conserves_energy_of_the_free_spinning_plate():
    model, v0 = spinning_plate()
    hist = model.integrate(1000 * 2e-3, 2e-3, method="generalized-alpha", rho_inf=1.0, v_init=v0, output_every=10)
    E = hist.total_energy
    assert np.abs(E - E[0]).max() <= 1e-6 * E[0]


def test_generalized_alpha_with_rho_below_one_dissipates_never_gains():
    """Small (linear) vibration of a cantilever plate released from a random shape: with
    rho_inf = 0.6 the total energy decreases every step; rho_inf = 1 keeps it."""
    mesh = ancf.rectangle(1, 1, 4, 4, 0.02)
    model = ancf.Model(mesh, ancf.Material(2e8, 0.0, 1000.0))
    model.fix(mesh.edge("x0"), "all")
    e_init = model.e0 + 1e-7 * np.random.default_rng(0).standard_normal(model.n_dof)
    E = model.integrate(0.05, 1e-4, rho_inf=0.6, e_init=e_init).total_energy
    assert np.all(np.diff(E) <= 0.0)
    assert E[-1] < 0.9 * E[0]
    E1 = model.integrate(0.05, 1e-4, rho_inf=1.0, e_init=e_init).total_energy
    assert np.abs(E1 - E1[0]).max() <= 1e-6 * E1[0]


@pytest.mark.parametrize("method, dt", [("generalized-alpha", None), ("central-difference", "stable")])
def test_released_first_mode_oscillates_at_the_modal_frequency(method, dt):
    """Simply supported plate released from a small first-mode shape: the period of the centre
    deflection equals 2 pi / omega_1 of solve_modes within 0.1 % over 10 periods."""
    L, H = 1.0, 0.02
    mesh = ancf.rectangle(L, L, 4, 4, H)
    model = ancf.Model(mesh, ancf.Material(2e8, 0.0, 1000.0))
    for edge, tangential in (("x0", "ry3"), ("x1", "ry3"), ("y0", "rx3"), ("y1", "rx3")):
        model.fix(mesh.edge(edge), ["r3", tangential])
    model.fix(mesh.edge("x0"), "r1")
    model.fix(mesh.edge("y0"), "r2")
    modal = model.solve_modes(1)
    omega, phi = modal.omega[0], modal.shapes[:, 0]
    T = 2 * np.pi / omega
    centre = mesh.nearest_node((0.5, 0.5, 0.0))
    e_init = model.e0 + 1e-6 * phi / np.abs(phi[12 * centre + 2])
    h = T / 100 if dt is None else 0.9 * stable_step(model)
    hist = model.integrate(10.2 * T, h, method=method, e_init=e_init,
                           output_every=1 if dt is None else max(1, int(T / h / 200)))
    w = hist.positions(centre)[:, 2]
    t = hist.t
    up = np.flatnonzero((w[:-1] < 0) & (w[1:] >= 0))  # upward zero crossings, interpolated
    tc = t[up] - w[up] * (t[up + 1] - t[up]) / (w[up + 1] - w[up])
    period = (tc[-1] - tc[0]) / (len(tc) - 1)
    assert len(tc) >= 10
    assert period == pytest.approx(T, rel=1e-3)


def rigid_spherical_pendulum(t_end, n=20000):
    """Rigid 0.6 x 0.3 plate on a spherical joint at its corner, released flat: RK4 of the rigid
    body (quaternion-free: rotation matrix with re-orthonormalisation)."""
    a, b, m = 0.6, 0.3, 1.0
    c = np.array([a / 2, b / 2, 0.0])  # centre of mass from the pivot
    Ic = m / 12 * np.diag([b * b, a * a, a * a + b * b])
    Ip = Ic + m * (c @ c * np.eye(3) - np.outer(c, c))  # about the pivot, body frame
    g = np.array([0, 0, -9.81])

    def rhs(y):
        R, w = y[:9].reshape(3, 3), y[9:]
        tau_b = R.T @ np.cross(R @ c, m * g)
        dw = np.linalg.solve(Ip, tau_b - np.cross(w, Ip @ w))
        dR = R @ np.cross(np.eye(3), -w).T  # R [w]x
        return np.concatenate([dR.ravel(), dw])

    y = np.concatenate([np.eye(3).ravel(), np.zeros(3)])
    h = t_end / n
    for _ in range(n):
        k1 = rhs(y)
        k2 = rhs(y + h / 2 * k1)
        k3 = rhs(y + h / 2 * k2)
        k4 = rhs(y + h * k3)
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return y[:9].reshape(3, 3) @ np.array([a, b, 0.0])


def test_plate_pendulum_energy_and_angular_momentum():
    model, corner = examples.pendulum_model(mesh=2)
    hist = model.integrate(0.3, 2e-3, method="generalized-alpha", rho_inf=1.0)
    E = hist.total_energy
    scale = np.abs(hist.energy["potential"]).max()
    assert np.abs(E - E[0]).max() <= 1e-4 * scale
    # z angular momentum about the pivot: gravity has no moment about the vertical axis
    M = model.mass_matrix()
    Lz = []
    for e, v in zip(hist.e, hist.v):
        p = (M @ v).reshape(-1, 4, 3)
        x = e.reshape(-1, 4, 3) - e.reshape(-1, 4, 3)[0, 0] * np.array([1, 0, 0, 0])[:, None]
        Lz.append(np.sum(np.cross(x, p)[..., 2]))
    ref = np.abs(np.sum(np.cross(hist.e[-1].reshape(-1, 4, 3), (M @ hist.v[-1]).reshape(-1, 4, 3)), axis=(0, 1))).max()
    assert np.abs(Lz).max() <= 1e-8 * max(ref, 1e-30)


def test_stiff_pendulum_follows_the_rigid_spherical_pendulum():
    model, corner = examples.pendulum_model(mesh=1, E=1e11)
    t_end = 0.4
    hist = model.integrate(t_end, 1e-3, method="generalized-alpha", rho_inf=0.9)
    tip = hist.positions(corner)[-1]
    rigid = rigid_spherical_pendulum(t_end)
    assert np.linalg.norm(tip - rigid) < 0.01 * 0.6


def test_explicit_and_implicit_pendulum_agree():
    """The plate pendulum (E = 1e5 Pa) up to t = 1 s: central difference at 0.8 of the stable
    step and the trapezoidal rule at dt = 1 ms put the free corner within 1 % of the plate size."""
    model, corner = examples.pendulum_model(mesh=1)
    dt_c = stable_step(model)
    imp = model.integrate(1.0, 1e-3, method="generalized-alpha").positions(corner)[-1]
    exp = model.integrate(1.0, 0.8 * dt_c, method="central-difference", output_every=10**9).positions(corner)[-1]
    assert np.linalg.norm(imp - exp) < 0.01 * 0.6


def test_rigid_motion_produces_no_strain_energy():
    model, v0 = spinning_plate()
    w = np.array([0.0, 0.0, 0.0])
    v = np.tile([0.3, -0.2, 0.5] + [0.0] * 9, model.mesh.n_nodes) + 0 * w.sum()
    hist = model.integrate(0.05, 1e-3, v_init=v)
    assert hist.energy["strain"].max() < 1e-20


def test_checkpoint_and_resume_reproduce_an_uninterrupted_run(tmp_path):
    model, corner = examples.pendulum_model(mesh=1)
    full = model.integrate(0.1, 2e-3, checkpoint_every=10)
    ck = tmp_path / "state.npz"
    model2, _ = examples.pendulum_model(mesh=1)
    model2.integrate(0.1, 2e-3, checkpoint=str(ck), checkpoint_every=10, stop_after=25)
    model3, _ = examples.pendulum_model(mesh=1)
    resumed = model3.integrate(0.1, 2e-3, resume=str(ck), checkpoint_every=10)
    np.testing.assert_array_equal(resumed.e[-1], full.e[-1])
    np.testing.assert_array_equal(resumed.t, full.t)


def test_bad_time_parameters_are_clear_errors():
    model, _ = examples.pendulum_model(mesh=1)
    with pytest.raises(ValueError, match="dt"):
        model.integrate(1.0, 0.0)
    with pytest.raises(ValueError, match="t_end"):
        model.integrate(-1.0, 1e-3)
    with pytest.raises(ValueError, match="method"):
        model.integrate(1.0, 1e-3, method="euler")


def test_unrecoverable_newton_failure_keeps_outputs_intact(tmp_path):
    model, _ = examples.pendulum_model(mesh=1)
    out = tmp_path / "result.json"
    out.write_text('{"kept": true}')
    ck = tmp_path / "ck.npz"
    with pytest.raises(ancf.ConvergenceError):
        # a huge step with one Newton iteration and no halving cannot converge
        model.integrate(2.0, 1.0, checkpoint=str(ck), checkpoint_every=1, max_iter=1, max_cuts=0)
    assert json.loads(out.read_text()) == {"kept": True}
    assert not ck.exists()


def test_example_command_writes_series_plots_and_json(tmp_path):
    from ancf.cli.main import main
    js = tmp_path / "p.json"
    assert main(["example", "pendulum", "--t-end", "0.02", "--dt", "2e-3", "--mesh", "1", "--quiet",
                 "--out", str(tmp_path), "--json", str(js)]) == 0
    data = json.loads(js.read_text())
    assert set(data) == {"t", "energy", "corner"} and len(data["t"]) == 11
    assert set(data["energy"]) == {"kinetic", "strain", "potential", "external_work"}
    assert (tmp_path / "vtk" / "pendulum.pvd").exists()
    import meshio
    vtu = meshio.read(tmp_path / "vtk" / "pendulum_00000.vtu")
    assert np.abs(vtu.point_data["displacement"]).max() < 1e-12  # the first frame is the reference
    for png in ("pendulum_energy.png", "pendulum_corner.png"):
        assert (tmp_path / png).stat().st_size > 5000


@pytest.mark.parametrize("damping", [{"rayleigh": (2.0, 0.0)}, {"rayleigh": (0.0, 1e-4)}, {"material_damping": 1e-4}])
def test_damping_dissipates_and_the_energy_balance_closes(damping):
    """With damping the mechanical energy decays, and kinetic + strain + potential + dissipated
    stays at its initial value (to the trapezoidal accuracy of the bookkeeping)."""
    mesh = ancf.rectangle(1, 0.2, 4, 1, 0.02)
    model = ancf.Model(mesh, ancf.Material(2e8, 0.0, 1000.0))
    model.fix(mesh.edge("x0"), "all")
    model.add_gravity()
    hist = model.integrate(0.3, 1e-3, **damping)
    en = hist.energy
    mech = en["kinetic"] + en["strain"] + en["potential"]
    assert en["dissipated"][-1] > 0
    assert np.all(np.diff(en["dissipated"]) >= -1e-15)
    scale = np.abs(en["potential"]).max()
    assert np.abs(hist.total_energy - hist.total_energy[0]).max() < 2e-3 * scale
    assert mech[-1] < mech[0] + np.abs(mech).max()  # bounded
    undamped = model.integrate(0.3, 1e-3)
    assert np.abs(hist.energy["kinetic"][-50:]).max() < np.abs(undamped.energy["kinetic"][-50:]).max()


def test_modified_and_full_newton_give_the_same_motion():
    model, corner = examples.pendulum_model(mesh=1)
    a = model.integrate(0.05, 2e-3, newton="full").positions(corner)[-1]
    b = model.integrate(0.05, 2e-3, newton="modified").positions(corner)[-1]
    np.testing.assert_allclose(a, b, atol=1e-7)


def test_time_dependent_load_work_closes_the_energy_balance():
    """A tip force F(t) (callable, and the same as a table) on a cantilever: kinetic + strain =
    work of the load, and the table gives the same motion as the callable."""
    mesh = ancf.rectangle(1.0, 0.1, 4, 1, 0.02)
    model = ancf.Model(mesh, ancf.Material(2e8, 0.0, 1000.0))
    model.fix(mesh.edge("x0"), "all")
    dofs = 12 * mesh.edge("x1") + 2

    def load(t):
        F = np.zeros(model.n_dof)
        F[dofs] = -0.5 * min(t / 0.05, 1.0)
        return F
    hist = model.integrate(0.2, 1e-3, loads=load)
    en = hist.energy
    balance = en["kinetic"] + en["strain"] - en["external_work"]
    assert en["external_work"][-1] > 0
    assert np.abs(balance).max() < 1e-3 * en["external_work"].max()
    times = np.array([0.0, 0.05, 1.0])
    table = (times, np.array([load(t) for t in times]))
    tab = model.integrate(0.2, 1e-3, loads=table)
    # the two loads differ in round-off, which the Newton tolerance lets grow to ~1e-11 over the
    # run (6.5e-12 at some step already before the element set; values ~1e-6)
    np.testing.assert_allclose(tab.e[-1], hist.e[-1], atol=1e-10)


def test_prescribed_support_motion_carries_a_stiff_plate_along():
    """A clamped edge driven slowly in x, r1(t) = x0 + A sin(w t): a stiff plate follows rigidly."""
    mesh = ancf.rectangle(0.5, 0.1, 2, 1, 0.02)
    model = ancf.Model(mesh, ancf.Material(2e11, 0.0, 1000.0))
    clamp = mesh.edge("x0")
    model.fix(clamp, ["r2", "r3", "rx", "ry", "rz"])
    A, w = 0.01, 2 * np.pi
    prescribed = {12 * n: (lambda t, x0=mesh.nodes[n, 0]: x0 + A * np.sin(w * t)) for n in clamp}
    hist = model.integrate(0.25, 2.5e-3, prescribed=prescribed)
    tip = mesh.edge("x1")[0]
    np.testing.assert_allclose(hist.positions(tip)[-1, 0] - 0.5, A * np.sin(w * 0.25), rtol=1e-3)
    np.testing.assert_allclose(hist.positions(clamp[0])[:, 0], A * np.sin(w * hist.t), atol=1e-12)
