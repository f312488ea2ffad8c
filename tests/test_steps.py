"""Adaptive load steps, the first-step rule, the line search and the counters of static solves."""
import numpy as np
import pytest

import ancf
from ancf.solvers.steps import first_increment, step_factor
from ancf.studies import path_benchmarks as pb


def rollup(n=16, steps=1, **options):
    mesh = ancf.rectangle(1.0, 0.1, n, 1, 0.01)
    model = ancf.Model(mesh, ancf.Material(2.1e11, 0.0), element="P48")
    model.fix(mesh.edge("x0"), "all")
    EI = 2.1e11 * 0.1 * 0.01 ** 3 / 12
    model.add_end_moment(mesh.edge("x1"), np.pi * EI, (0, -1, 0))  # half a turn
    return mesh, model, model.solve_static(steps=steps, **options)



def test_step_factor_grows_easy_steps_and_shrinks_hard_ones():
    assert step_factor(1, 15) == 2.0 and step_factor(30, 15) == 0.5
    assert step_factor(15, 15) == 1.0
    f = [step_factor(n, 15) for n in range(1, 40)]
    assert all(a >= b for a, b in zip(f, f[1:]))


def test_steps_grow_after_easy_ones_and_reach_the_asked_state():
    """steps=1 on half a roll-up: the first increment is limited by the rotation of its
    linear predictor (0.3 rad of the tip's pi), the next ones grow; the end state is the one
    of many fixed steps."""
    mesh, model, auto = rollup()
    lams = np.array(auto.load_factors)
    inc = np.diff(np.concatenate([[0.0], lams]))
    assert inc[0] == pytest.approx(0.3 / np.pi, rel=0.05)
    assert inc[1:-1].max() > 1.5 * inc[0]
    assert auto.counters.cutbacks == 0
    _, _, fixed = rollup(steps=16, adaptive=False)
    np.testing.assert_allclose(auto.e, fixed.e, atol=1e-8)


def test_asked_steps_are_kept_when_they_converge():
    """steps=k: no increment exceeds 1/k (the same load factors as before when every step
    converges within the aim), and adaptive=False gives exactly i/k."""
    _, _, r = rollup(steps=8)
    assert np.diff(np.concatenate([[0.0], r.load_factors])).max() <= 1 / 8 + 1e-12
    _, _, r = rollup(steps=8, adaptive=False)
    np.testing.assert_allclose(r.load_factors, np.arange(1, 9) / 8)


def test_first_increment_from_the_gradient_change_of_the_predictor():
    a = np.zeros(24)
    a[12 + 4] = 2.0  # node 1's r_x2 changes by 2 per unit load
    a[0] = 100.0  # positions do not count
    assert first_increment(None, a, 0.3) == pytest.approx(0.15)
    assert first_increment(None, np.zeros(24), 0.3) == np.inf


def test_line_search_reaches_the_same_state():
    mesh, model, plain = rollup(steps=4)
    _, _, searched = rollup(steps=4, line_search=True, newton="full")
    np.testing.assert_allclose(searched.e, plain.e, atol=1e-8)


def test_halving_in_a_row_is_bounded_and_failure_can_return():
    """A step that keeps failing is halved max_cuts times in a row, then the solve stops."""
    mesh, model, r = rollup(steps=1, max_iter=2, max_cuts=3, raise_on_failure=False, rotation_limit=0)
    assert not r.converged
    assert r.counters.cutbacks >= 4


@pytest.mark.slow
def test_slit_annular_plate_without_step_tuning():
    """Sze, Liu & Lo's slit annular plate (6 x 30 P48ans, the curved-reference annular mesh)
    with solve_static's defaults: fewer than 150 Newton corrections (the former fixed steps:
    cut to 1/32 and kept there, 478), and the end state of 16 fixed full-Newton steps. The
    tip lifts are reported beside Table 4a of Sze et al. (2004) (10 x 80 S4R): 13.891 at A,
    17.528 at B; the P48 family stiffens in large rotation on this mesh (docs/solvers.md)."""
    model, A, B = pb.slit_annulus(6, 30)
    r = model.solve_static()
    assert r.converged and r.load_factor == 1.0
    assert r.counters.iterations < 150
    ref = pb.slit_annulus(6, 30)[0].solve_static(steps=16, adaptive=False, newton="full")
    np.testing.assert_allclose(r.e, ref.e, atol=1e-7)
    print(f"W_A {r.displacement(A)[2]:.3f} (Sze 13.891), W_B {r.displacement(B)[2]:.3f} (Sze 17.528), "
          f"{r.counters}")
