"""Path following: limit points, snap-through and snap-back, the elastica, and the machinery
(constraints, landing on targets, inertia, adaptive steps) against independent solutions."""
import numpy as np
import pytest

import ancf
from ancf.solvers.path import ArcLength
from ancf.studies import path_benchmarks as pb


def cantilever(n=4, H=0.01, element="P48"):
    mesh = ancf.rectangle(1.0, 0.1, n, 1, H)
    model = ancf.Model(mesh, ancf.Material(2.1e11, 0.0), element=element)
    model.fix(mesh.edge("x0"), "all")
    return mesh, model


def equilibrium_residual(model, e, lam):
    free = model.free_dofs
    R = (model.elastic_forces(e) - model.external_forces(e, lam))[free]
    return np.linalg.norm(R) / max(np.linalg.norm(model.external_forces(e, lam)), 1e-30)


# -- the exact references themselves --------------------------------------------------------
def test_elastica_formula_agrees_with_a_shooting_solution():
    """P / P_cr = (2 K(sin(alpha/2)) / pi)^2 against the ODE theta'' = -(P/EI) sin(theta),
    theta(0) = 0, theta'(0) from the first integral, integrated to s = L: the tip rotation
    comes out as alpha and the tip moment theta'(L) as zero; the tip position as elastica_tip."""
    from scipy.integrate import solve_ivp
    for alpha in np.radians([10.0, 60.0, 120.0, 170.0]):
        p = pb.elastica_load(alpha) * np.pi ** 2 / 4  # P L^2 / EI
        k0 = np.sqrt(2 * p * (1 - np.cos(alpha)))
        sol = solve_ivp(lambda s, y: [y[1], -p * np.sin(y[0]), np.cos(y[0]), np.sin(y[0])], (0, 1),
                        [0.0, k0, 0.0, 0.0], rtol=1e-12, atol=1e-13)
        th, dth, x, z = sol.y[:, -1]
        assert th == pytest.approx(alpha, abs=1e-8)
        assert abs(dth) < 1e-7
        short, lift = pb.elastica_tip(alpha)
        assert 1 - x == pytest.approx(short, abs=1e-8)
        assert z == pytest.approx(lift, abs=1e-8)


# -- the machinery ----------------------------------------------------------------------------
def test_crisfield_root_satisfies_the_constraint_and_keeps_the_direction():
    """Both roots of the quadratic lie on the cylinder/sphere; the chosen one makes the
    smaller angle with the current increment."""
    rng = np.random.default_rng(3)
    w = rng.uniform(0.5, 2.0, 6)
    du, a, noise = rng.standard_normal((3, 6))
    b = -0.3 * du + 0.1 * noise  # a correction inside the constraint: two real roots
    dl = 0.3
    for psi2 in (0.0, 0.7):
        con = ArcLength(w, 1.0, psi2)
        con.size = con.norm(du, dl)  # the current increment lies on the constraint
        r = con.correct(du, dl, a, b)
        new = du + b + r * a
        assert con.norm(new, dl + r) == pytest.approx(con.size, rel=1e-12)
        # the other root: from the sum of the roots of A1 r^2 + A2 r + A3
        A1, A2 = a @ (w * a) + psi2, 2 * ((w * a) @ (du + b) + psi2 * dl)
        other = -A2 / A1 - r
        assert con.norm(du + b + other * a, dl + other) == pytest.approx(con.size, rel=1e-10)
        cos = lambda x: du @ (w * (du + b + x * a)) + psi2 * dl * (dl + x)  # noqa: E731
        assert cos(r) >= cos(other)


@pytest.mark.parametrize("control", ["arc-length", "displacement", "load"])
def test_every_state_of_a_path_is_an_equilibrium_and_landing_is_exact(control):
    """A cantilever bent by a tip force: every state returned satisfies F_e = lambda F_ext to
    the tolerance; the path ends exactly on its target (load factor 1, or the displacement);
    the end state equals the static solution at that load factor."""
    mesh, model = cantilever(4)
    tip = mesh.edge("x1")
    model.add_edge_load(tip, (0.0, 0.0, -2000.0))
    kw = {"node": tip[0], "coordinate": "r3"}
    if control == "displacement":
        kw["displacement"] = -0.3
    result = model.solve_path(control=control, **kw)
    assert result.converged
    for lam, e in zip(result.load_factors, result.states):
        assert equilibrium_residual(model, e, lam) < 1e-7
    if control == "displacement":
        assert result.stopped == "displacement"
        assert result.values()[-1] == pytest.approx(-0.3, abs=1e-12)
        lam = result.load_factor
    else:
        assert result.stopped == "load_factor"
        assert result.load_factor == pytest.approx(1.0, abs=1e-12)
        lam = 1.0
    mesh2, ref = cantilever(4)
    ref.add_edge_load(tip, (0.0, 0.0, -2000.0 * lam))
    np.testing.assert_allclose(result.e, ref.solve_static(rtol=1e-10).e, atol=1e-8)
    assert result.counters.steps == len(result) - 1
    failed = sum(len(h["residuals"]) - 1 for h in result.history if not h["converged"] and h["residuals"])
    assert result.counters.iterations == result.iterations.sum() + failed


def test_prescribed_motion_is_scaled_by_the_load_factor():
    """A prescribed tip deflection (no force) under load control reaches the state that
    solve_static finds with the same prescribed value."""
    mesh, model = cantilever(4)
    tip = mesh.edge("x1")
    model.fix(tip, "r3", -0.4)
    path = model.solve_path(control="load", steps=4)
    static = model.solve_static(steps=4, rtol=1e-10)
    np.testing.assert_allclose(path.e, static.e, atol=1e-8)


def test_tangent_direction_is_the_derivative_of_the_equilibrium_path():
    """a = K_t^-1 q, the predictor and the bordering column (q: the loads and K_t times the
    prescribed motion), against the central difference of two equilibria at lambda +- h
    (a tip force and a prescribed tip rotation together)."""
    from ancf.solvers.steps import load_vector
    from ancf.solvers.system import SerialSystem, Terms

    def model_at(lam):
        mesh, model = cantilever(4)
        tip = mesh.edge("x1")
        model.add_edge_load(tip, (0.0, 0.0, -3000.0 * lam))
        model.fix(tip, "rx3", 0.5 * lam)
        return model

    def equilibrium(lam):
        return model_at(lam).solve_static(steps=4, rtol=1e-12).e

    lam, h = 0.6, 1e-4
    de = (equilibrium(lam + h) - equilibrium(lam - h)) / (2 * h)
    model = model_at(1.0)  # the loads and prescribed values of lambda = 1
    e = equilibrium(lam)
    system = SerialSystem(model)
    system.linearize(e, Terms(1.0, lam))
    a = system.solve(load_vector(model, system, e))
    free = model.free_dofs
    assert np.abs(de).max() > 0.1
    np.testing.assert_allclose(a, de[free], atol=1e-6 * np.abs(de).max())


def test_errors_name_the_input():
    mesh, model = cantilever(2)
    model.add_edge_load(mesh.edge("x1"), (0.0, 0.0, -1.0))
    with pytest.raises(ancf.InputError, match="control"):
        model.solve_path(control="riks")
    with pytest.raises(ancf.InputError, match="constraint"):
        model.solve_path(constraint="elliptic")
    with pytest.raises(ancf.InputError, match="displacement"):
        model.solve_path(control="displacement", node=mesh.edge("x1")[0])
    with pytest.raises(ancf.InputError, match="fixed coordinate"):
        model.solve_path(control="displacement", node=0, coordinate="r3", displacement=0.1)
    with pytest.raises(ancf.InputError, match="one coordinate"):
        model.solve_path(node=1, coordinate="r")
    with pytest.raises(ancf.ConstraintError):
        free = ancf.Model(mesh, ancf.Material(2.1e11, 0.0))
        free.add_edge_load(mesh.edge("x1"), (0.0, 0.0, -1.0))
        free.solve_path()


# -- buckling seen by the path: the inertia changes at the critical load ----------------------
def test_negative_pivots_change_where_the_perfect_strip_buckles():
    """The perfect strip under load control up to 1.1 P_cr stays straight; its tangent is
    positive definite below the Euler load and has one negative eigenvalue above it, the
    change bracketing the linearised buckling load."""
    model, tip, P = pb.strip(n=8, element="P48")
    buckling = model.solve_buckling(k=1).load_factors[0]
    path = model.solve_path(control="load", load_factor=1.1, steps=11, rotation_limit=0)
    lam, neg = path.load_factors, path.negative_pivots
    assert neg[0] == 0 and neg[-1] == 1
    change = path.stability_changes()
    assert len(change) == 1
    i = change[0]
    assert lam[i - 1] < buckling < lam[i]


# -- snap-through and snap-back: the hinged cylindrical roof ------------------------------------
def _roof(h, n=8):
    model, C = pb.roof(h, n)
    result = model.solve_path(node=C, coordinate="r3", load_factor=1.0, steps=20)
    return result, -result.values()


def test_hinged_roof_snaps_through_past_both_limit_points():
    """Sabir & Lock's roof, h = 12.7 mm, a quarter in 8 x 8 P48ans-eas elements, arc-length:
    the load rises to a limit point, falls, rises again past P_max; the tangent has one
    negative eigenvalue exactly between the two limit points. Against Sze, Liu & Lo (2004),
    Table 9a (16 x 16 S4R): the upper limit load within 2 %, the lower one within 10 %
    (Table 9a's own lower limit moves by 3.5 % with its mesh), the deflection at P_max
    within 2 %."""
    result, w = _roof(12.7)
    assert result.converged and result.stopped == "load_factor"
    assert np.all(np.diff(w) > 0)  # snap-through: the deflection grows all along
    (upper, w_up), (lower, w_low) = pb.extrema(result.load_factors, w)
    (ref_up, _), (ref_low, _) = pb.extrema(pb.SZE_ROOF_127[:, 0], pb.SZE_ROOF_127[:, 1], refine=False)
    assert (ref_up, ref_low) == (0.7421, 0.1729)
    assert upper == pytest.approx(ref_up, rel=0.02)
    assert lower == pytest.approx(ref_low, rel=0.10)
    unstable = w[result.negative_pivots == 1]
    assert w_up < unstable.min() and unstable.max() < w_low
    assert set(result.negative_pivots[(w < w_up) | (w > w_low)]) == {0}
    ref_end = np.interp(1.0, pb.SZE_ROOF_127[-3:, 0], pb.SZE_ROOF_127[-3:, 1])
    assert w[-1] == pytest.approx(ref_end, rel=0.02)


@pytest.mark.slow
def test_thin_hinged_roof_snaps_back():
    """h = 6.35 mm, a quarter in 12 x 12 elements: after the upper limit point the deflection
    turns back (snap-back), the load passes below zero to a lower limit, and the path then rises
    past P_max. Against Sze, Liu & Lo (2004), Table 9d (24 x 24 S4R): both limit loads and both
    turning deflections within 2 %, the deflection at P_max within 3 %. (8 x 8: the lower limit
    is 4.3 % low, -0.1343 against -0.1288; 12 x 12: 1.2 %.) Slow (~10 s): the snap-through roof
    above keeps the path through limit points in the default run."""
    result, w = _roof(6.35, n=12)
    assert result.converged and result.stopped == "load_factor"
    loads = pb.extrema(result.load_factors, w)
    turns = pb.extrema(w, result.load_factors)
    assert len(loads) == 2 and len(turns) == 2
    (upper, _), (lower, _) = loads
    (w_max, _), (w_min, _) = turns
    ref = [a for a, _ in pb.extrema(pb.SZE_ROOF_635[:, 0], pb.SZE_ROOF_635[:, 1], refine=False)]
    ref += [a for a, _ in pb.extrema(pb.SZE_ROOF_635[:, 1], pb.SZE_ROOF_635[:, 0], refine=False)]
    assert ref == [0.1953, -0.1288, 17.008, 14.451]
    assert upper == pytest.approx(0.1953, rel=0.02)
    assert lower == pytest.approx(-0.1288, rel=0.02)
    assert w_max == pytest.approx(17.008, rel=0.02)
    assert w_min == pytest.approx(14.451, rel=0.02)
    assert result.negative_pivots.max() >= 1
    ref_end = np.interp(1.0, pb.SZE_ROOF_635[-2:, 0], pb.SZE_ROOF_635[-2:, 1])
    assert w[-1] == pytest.approx(ref_end, rel=0.03)


def test_displacement_control_traces_the_snap_through_and_agrees_with_arc_length():
    """Displacement control of the crown deflection passes the 12.7 mm roof's limit points
    (monotonic in the deflection): its states are on the arc-length path (the load factor at
    the same deflection agrees to the interpolation between sampled states)."""
    model, C = pb.roof(12.7, 4)
    disp = model.solve_path(control="displacement", node=C, coordinate="r3", displacement=-24.0, steps=24)
    assert disp.converged and disp.stopped == "displacement"
    w = -disp.values()
    assert np.all(np.diff(w) > 0) and w[-1] == pytest.approx(24.0, abs=1e-9)
    assert len(pb.extrema(disp.load_factors, w)) == 2
    model2, C2 = pb.roof(12.7, 4)
    arc = model2.solve_path(node=C2, coordinate="r3", load_factor=1.0, steps=40)
    lam_arc = np.interp(w[1:-1], -arc.values(), arc.load_factors)
    assert np.abs(lam_arc - disp.load_factors[1:-1]).max() < 0.02


# -- the elastica: post-buckling of the clamped-free strip by arc-length --------------------------
def _elastica(n, load_factor, alpha_min):
    model, tip, P = pb.strip(n=n, element="P48ans", imperfection=1e-4)
    result = model.solve_path(load_factor=load_factor, node=tip[0], coordinate="r3")
    assert result.converged
    alpha = pb.tip_rotation(result.states, tip[0])
    sel = alpha >= np.radians(alpha_min)
    assert sel.sum() >= 5
    return result.load_factors[sel] / pb.elastica_load(alpha[sel]) - 1, alpha


def test_elastica_post_buckling_path_within_one_percent():
    """16 x 1 strip with a lateral imperfection of 1e-4 P_cr, traced to P = 1.08 P_cr (tip
    rotation about 45 degrees): P / P_cr at the computed tip rotation within 1 % of the
    elastica from 10 degrees on (below, the imperfection's effect exceeds 1 %)."""
    err, alpha = _elastica(16, 1.08, 10.0)
    assert np.degrees(alpha.max()) > 40
    assert np.abs(err).max() < 0.01


@pytest.mark.slow
def test_elastica_far_into_post_buckling_within_one_percent():
    """32 x 1 strip to P = 2.5 P_cr (tip rotation about 140 degrees): within 1 % of the
    elastica from 10 degrees on."""
    err, alpha = _elastica(32, 2.5, 10.0)
    assert np.degrees(alpha.max()) > 135
    assert np.abs(err).max() < 0.01


@pytest.mark.parametrize("control", ["arc-length", "load"])
def test_path_lands_on_requested_load_levels(control):
    """at=[...]: the path passes through the requested load factors exactly, and the states
    there are the static equilibria at those loads (Sze's end-loaded cantilever, 7 x 1)."""
    model, tip = pb.end_shear_cantilever(7)
    path = model.solve_path(control, at=[0.25, 0.5, 0.9])
    assert path.stopped == "load_factor" and path.load_factor == 1.0
    assert [path.load_factors[i] for i in path.at] == [0.25, 0.5, 0.9]
    for i in path.at:
        ref = pb.end_shear_cantilever(7, P=4.0 * path.load_factors[i])[0].solve_static()
        np.testing.assert_allclose(path.states[i], ref.e, atol=1e-7)


def test_requested_levels_are_checked():
    model, _ = pb.end_shear_cantilever(2)
    for bad in ([0.0, 0.5], ["half"], [np.nan]):
        with pytest.raises(ancf.InputError, match="at = "):
            model.solve_path(at=bad)


def test_a_path_short_of_its_target_says_so():
    """max_steps reached before the target: a warning naming the load factor reached."""
    model, _ = pb.end_shear_cantilever(7)
    with pytest.warns(RuntimeWarning, match=r"stopped after max_steps = 3 steps at load factor 0\.\d+, short of"):
        path = model.solve_path(max_steps=3, steps=3)
    assert path.stopped == "max_steps" and path.load_factor < 1.0
