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


@pytest.mark.parametrize("method, dt, n, periods", [
    ("generalized-alpha", None, 4, 10.2),
    ("central-difference", "stable", 2, 3.2),  # the stable step is tiny: a coarser mesh, fewer periods
    pytest.param("central-difference", "stable", 4, 10.2, marks=pytest.mark.slow),
])
def test_released_first_mode_oscillates_at_the_modal_frequency(method, dt, n, periods):
    """Simply supported plate released from a small first-mode shape: the period of the centre
    deflection equals 2 pi / omega_1 of solve_modes within 0.1 % (over 10 periods, or 2 periods
    of the explicit method in the default run)."""
    L, H = 1.0, 0.02
    mesh = ancf.rectangle(L, L, n, n, H)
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
    hist = model.integrate(periods * T, h, method=method, e_init=e_init,
                           output_every=1 if dt is None else max(1, int(T / h / 200)))
    w = hist.positions(centre)[:, 2]
    t = hist.t
    up = np.flatnonzero((w[:-1] < 0) & (w[1:] >= 0))  # upward zero crossings, interpolated
    tc = t[up] - w[up] * (t[up + 1] - t[up]) / (w[up + 1] - w[up])
    period = (tc[-1] - tc[0]) / (len(tc) - 1)
    assert len(tc) >= int(periods)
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


# -- integrators as classes, stability, checkpoints, progress ---------------------------------
def test_central_difference_above_the_stable_step_warns_and_stops_with_a_clear_error():
    """dt = 1.5 x stable_step: a StabilityWarning before the run, then InstabilityError naming
    the stable step once the motion explodes (the run used to return NaN states silently)."""
    model, _ = examples.pendulum_model(mesh=1)
    dt = 1.5 * stable_step(model)
    with pytest.warns(ancf.StabilityWarning, match="stable step"):
        with pytest.raises(ancf.InstabilityError, match="stable step") as info:
            model.integrate(2000 * dt, dt, method="central-difference")
    assert info.value.stable_step == pytest.approx(stable_step(model), rel=1e-12)
    assert 0 < info.value.t < 2000 * dt


def test_central_difference_below_the_stable_step_runs_without_warning():
    import warnings
    model, _ = examples.pendulum_model(mesh=1)
    dt = 0.9 * stable_step(model)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        hist = model.integrate(300 * dt, dt, method="central-difference", output_every=100)
    assert np.all(np.isfinite(hist.e))


def test_the_answer_does_not_depend_on_the_checkpoint_schedule(tmp_path):
    """The held Newton factorisation no longer restarts every checkpoint_every steps: runs with
    different schedules (and one writing checkpoints) give the same motion bit for bit (they
    differed by ~1e-7 before)."""
    runs = []
    for every, path in ((100, None), (7, None), (3, tmp_path / "ck.npz")):
        model, corner = examples.pendulum_model(mesh=1)
        runs.append(model.integrate(0.06, 2e-3, checkpoint_every=every, checkpoint=path).e)
    np.testing.assert_array_equal(runs[1], runs[0])
    np.testing.assert_array_equal(runs[2], runs[0])


@pytest.mark.parametrize("newton", ["auto", "modified", "full"])
def test_resume_from_any_step_repeats_the_uninterrupted_run_bit_for_bit(tmp_path, newton):
    """Interrupted after 23 steps with a checkpoint every 7 (the last at step 21, mid-way in
    the life of a held factorisation), resumed with another schedule: the same states."""
    model, _ = examples.pendulum_model(mesh=1)
    full = model.integrate(0.08, 2e-3, newton=newton)
    ck = tmp_path / "state.npz"
    model2, _ = examples.pendulum_model(mesh=1)
    model2.integrate(0.08, 2e-3, newton=newton, checkpoint=str(ck), checkpoint_every=7, stop_after=23)
    model3, _ = examples.pendulum_model(mesh=1)
    resumed = model3.integrate(0.08, 2e-3, newton=newton, resume=str(ck), checkpoint_every=5)
    np.testing.assert_array_equal(resumed.t, full.t)
    np.testing.assert_array_equal(resumed.e, full.e)
    np.testing.assert_array_equal(resumed.total_energy, full.total_energy)


def test_resume_with_other_settings_is_refused(tmp_path):
    model, _ = examples.pendulum_model(mesh=1)
    ck = tmp_path / "state.npz"
    model.integrate(0.02, 2e-3, checkpoint=str(ck), checkpoint_every=5, stop_after=6)
    with pytest.raises(ancf.InputError, match="dt"):
        model.integrate(0.02, 1e-3, resume=str(ck))
    with pytest.raises(ancf.InputError, match="method"):
        model.integrate(0.02, 2e-3, resume=str(ck), method="hht", rho_inf=0.8)
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a checkpoint")
    with pytest.raises(ancf.InputError, match="resume"):
        model.integrate(0.02, 2e-3, resume=str(bad))


def test_integrator_classes_step_and_run_as_model_integrate_does():
    """The class API (state, step(), run(), counters) gives model.integrate's motion bit for
    bit; the default generalized-alpha with rho_inf = 1 is the energy-momentum scheme."""
    from ancf.solvers.integrators import EnergyMomentum, GeneralizedAlpha, HHT
    model, corner = examples.pendulum_model(mesh=1)
    ref = model.integrate(0.02, 2e-3)
    assert ref.method == "energy-momentum"
    em = EnergyMomentum(model, 2e-3)
    for _ in range(3):
        em.step()
    assert em.t == pytest.approx(6e-3) and em.counters.steps == 3 and em.step_count == 3
    hist = EnergyMomentum(model, 2e-3).run(0.02)
    np.testing.assert_array_equal(hist.e, ref.e)
    np.testing.assert_array_equal(model.integrate(0.02, 2e-3, method="energy-momentum").e, ref.e)
    plain = model.integrate(0.02, 2e-3, energy_conserving=False)
    assert plain.method == "generalized-alpha"
    np.testing.assert_array_equal(GeneralizedAlpha(model, 2e-3, rho_inf=1.0).run(0.02).e, plain.e)
    c = hist.counters
    assert c.steps == 10 and c.iterations >= 10 and c.factorizations >= 2  # M and one iteration matrix
    assert GeneralizedAlpha.coefficients(1.0) == (0.5, 0.5, 0.25, 0.5)  # the midpoint rule
    am, af, beta, gamma = HHT.coefficients(0.5)
    assert (am, af, gamma, beta) == pytest.approx((0.0, 1 / 3, 5 / 6, 4 / 9))


@pytest.mark.parametrize("method, rho", [("generalized-alpha", 0.7), ("hht", 0.7)])
def test_alpha_methods_converge_at_second_order(method, rho):
    """A cantilever strip released from a small first-mode shape (linear vibration): halving dt
    reduces the tip error against a fine run of the same method by ~4 (second order), for
    generalized-alpha and HHT; measured at 1.25 periods, where the tip crosses zero and the
    phase error shows."""
    mesh = ancf.rectangle(1.0, 0.1, 4, 1, 0.02)
    model = ancf.Model(mesh, ancf.Material(2e8, 0.0, 1000.0))
    model.fix(mesh.edge("x0"), "all")
    modal = model.solve_modes(1)
    tip = mesh.edge("x1")[0]
    phi = modal.shapes[:, 0]
    e_init = model.e0 + 1e-5 * phi / np.abs(phi[12 * tip + 2])
    T = 2 * np.pi / modal.omega[0]
    runs = {n: model.integrate(1.25 * T, 1.25 * T / n, method=method, rho_inf=rho, e_init=e_init, output_every=10**6,
                               newton_tol=1e-12).positions(tip)[-1] for n in (20, 40, 640)}
    err = [np.abs(runs[n] - runs[640]).max() for n in (20, 40)]
    assert 3.5 < err[0] / err[1] < 4.5


def test_newton_strategies_reach_the_tightly_converged_motion():
    """full, modified and auto at the default tolerance (1e-8) end within 1e-8 m of the motion
    converged to 1e-12 (the converged solve's last correction by the held factorisation)."""
    model, corner = examples.pendulum_model(mesh=1)
    tight = model.integrate(0.1, 2e-3, newton="full", newton_tol=1e-12).e[-1]
    for newton in ("full", "modified", "auto"):
        model, corner = examples.pendulum_model(mesh=1)
        np.testing.assert_allclose(model.integrate(0.1, 2e-3, newton=newton).e[-1], tight, rtol=0, atol=1e-8)


def test_progress_from_the_python_api(capsys):
    model, _ = examples.pendulum_model(mesh=1)
    seen = []
    model.integrate(0.01, 2e-3, progress=lambda t, rate: seen.append((t, rate)))
    assert [s[0] for s in seen] == pytest.approx([2e-3, 4e-3, 6e-3, 8e-3, 1e-2])
    assert all(rate > 0 for _, rate in seen)
    model.integrate(0.01, 2e-3, progress=True)
    assert "energy-momentum" in capsys.readouterr().err


def test_unstable_run_with_prescribed_motion_is_caught():
    """A driven support: the energy bound counts the work of the prescribed motion (the
    constraint forces on the driven coordinates), so a run above the stable step stops early,
    and the same driven run below it completes without a false alarm."""
    mesh = ancf.rectangle(0.5, 0.1, 2, 1, 0.02)
    model = ancf.Model(mesh, ancf.Material(2e8, 0.0, 1000.0))
    clamp = mesh.edge("x0")
    model.fix(clamp, ["r2", "r3", "rx", "ry", "rz"])
    prescribed = {12 * n: (lambda t, x0=mesh.nodes[n, 0]: x0 + 0.01 * np.sin(2 * np.pi * t)) for n in clamp}
    dt = stable_step(model)
    hist = model.integrate(400 * 0.9 * dt, 0.9 * dt, method="central-difference", prescribed=prescribed,
                           output_every=100)
    assert np.all(np.isfinite(hist.e))
    with pytest.warns(ancf.StabilityWarning):
        with pytest.raises(ancf.InstabilityError, match="available") as info:
            model.integrate(4000 * 1.5 * dt, 1.5 * dt, method="central-difference", prescribed=prescribed)
    assert info.value.t < 100 * 1.5 * dt


class _PinnedPendulum:
    """The plate pendulum's pinned corner held by three Lagrange multipliers instead of fixed
    coordinates: generalized-alpha with the index-3 constraint g = r(corner) - r0 = 0, scaled
    by 1 / (beta h^2) (Arnold & Bruels 2007), written as a subclass that overrides only
    unknowns / residual / border / accept (the hook a multibody integrator uses)."""

    @staticmethod
    def make(rho_inf, dt):
        import scipy.sparse as sp

        from ancf.solvers.integrators import GeneralizedAlpha
        from ancf.solvers.system import Border, SerialSystem

        class Pinned(GeneralizedAlpha):
            def __init__(self, model, dt, pins, **options):
                self.pins = np.asarray(pins)
                self.lam = np.zeros(len(self.pins))
                super().__init__(model, dt, **options)
                free = self.dynamics.free
                self.k = np.searchsorted(free, self.pins)
                m = len(self.pins)
                self.B = sp.csr_matrix((np.ones(m), (np.arange(m), self.k)), shape=(m, len(free)))
                self.r0 = model.e0[self.pins]
                # consistent start: the pins do not accelerate
                rest = np.setdiff1d(free, self.pins)
                f = (self.dynamics.F_grav + self.dynamics.external(0.0, self.e) - model.elastic_forces(self.e))
                self.a = np.zeros(model.n_dof)
                self.a[rest] = SerialSystem(model, free=rest).solve_mass(f[rest])

            def unknowns(self, a_new):
                return np.concatenate([a_new[self.dynamics.free], self.lam])

            def residual(self, x):
                R, ref = super().residual(x)
                m = len(self.pins)
                R = R.copy()
                R[self.k] += x[-m:]  # G^T lambda
                e_new, _ = self.kinematics(x)
                g = (e_new[self.pins] - self.r0) / (self.beta * self._step["h"] ** 2)
                return np.concatenate([R, g]), ref

            def border(self, e_new):
                return Border(self.B)

            def accept(self, x):
                self.lam = x[-len(self.pins):].copy()
                return super().accept(x)

        model, corner = examples.pendulum_model(mesh=1)
        free_model = ancf.Model(model.mesh, model.material)
        free_model.add_gravity(examples.G)
        return Pinned(free_model, dt, pins=[0, 1, 2], rho_inf=rho_inf, newton="full"), model, corner


def test_a_constrained_integrator_is_one_subclass_and_reproduces_the_fixed_pendulum():
    """Lagrange multipliers through the border hook give the motion of the pendulum whose
    corner is fixed (the same discrete equations, to the Newton tolerance), the pin stays put,
    and the vertical multiplier closes the plate's vertical force balance at the alpha point:
    lambda_z = weight - d(momentum)/dt (internal forces sum to zero in a translation)."""
    pinned, model, corner = _PinnedPendulum.make(0.8, 2e-3)
    hist = pinned.run(0.098)
    a_n = pinned.a.copy()
    pinned.step()
    ref = model.integrate(0.1, 2e-3, rho_inf=0.8, newton="full")
    np.testing.assert_allclose(hist.e, ref.e[:-1], rtol=0, atol=1e-9)
    np.testing.assert_allclose(pinned.e, ref.e[-1], rtol=0, atol=1e-9)
    assert np.abs(hist.e[:, :3]).max() < 1e-12  # the pin stays at the origin
    am = pinned.alpha_m
    a_m = (1 - am) * pinned.a + am * a_n
    z = np.zeros(model.n_dof)
    z[2::12] = 1.0  # rigid translation in z: the positions' z components
    weight = model.gravity_force @ z
    momentum_rate = z @ (model.mass_matrix() @ a_m)
    assert abs(momentum_rate) > 0.01 * abs(weight)  # the plate is swinging, not hanging
    assert pinned.lam[2] == pytest.approx(weight - momentum_rate, rel=1e-6)
