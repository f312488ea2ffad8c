"""Static solver: Table 1 against the paper, large-deformation roll-up, clean failures."""
import numpy as np
import pytest
import scipy.sparse as sp

import ancf
from ancf.solvers.linear import available_backends, factorize
from ancf.studies import table1

COLUMNS_CORE = [("P48", 0.3), ("P48", 0.0), ("P48ps", 0.3)]


@pytest.mark.parametrize("element, nu", COLUMNS_CORE)
def test_table1_matches_the_paper(element, nu):
    """Paper-compatible normalisation: 2x2..16x16 within 6 %, 32x32 within 0.3 %,
    64x64 and 128x128 within 0.2 % of Table 1."""
    for n, tol in ((2, 0.06), (4, 0.06), (8, 0.06), (16, 0.06), (32, 0.003), (64, 0.002), (128, 0.002)):
        row = table1.run_row(element, nu, n)
        assert row["normalized_paper"] == pytest.approx(table1.PAPER[(element, nu)][n], rel=tol), n


def test_table1_is_linear_newton_agrees_with_the_linear_solve():
    lin = table1.run_row("P48", 0.3, 8, linear=True)
    nl = table1.run_row("P48", 0.3, 8, linear=False)
    assert nl["w_center"] == pytest.approx(lin["w_center"], rel=1e-6)


def test_hard_support_converges_to_the_reissner_mindlin_value():
    """nu = 0 with hard supports (fibre tilt fixed): the exact reference, 1.000 not ~1.009."""
    model = table1.build_model("P48", 0.0, 64, support="hard")
    w = model.solve_static(linear=True).displacement(0)[2]
    assert w / table1.reference_deflection(0.0) == pytest.approx(1.0, abs=0.004)


def test_correct_normalisation_of_p48_shows_poisson_thickness_locking():
    """P48 at nu = 0.3 converges to ~0.82 of the true Reissner-Mindlin deflection."""
    row = table1.run_row("P48", 0.3, 64)
    assert 0.80 < row["normalized_correct"] < 0.83
    assert row["normalized_correct"] == pytest.approx(row["normalized_paper"] / (1 - 0.3**2), rel=1e-3)


def cantilever_strip(n, element="P48", L=1.0, b=0.1, H=0.01, E=2.1e11):
    mesh = ancf.rectangle(L, b, n, 1, H)
    model = ancf.Model(mesh, ancf.Material(E, 0.0), element=element)
    model.fix(mesh.edge("x0"), "all")
    return mesh, model, E * b * H**3 / 12


def test_end_moment_rolls_the_strip_into_a_circle():
    """M = 2 pi EI / L: the tip returns to the clamp within 1 % of L (64 x 1 elements)."""
    mesh, model, EI = cantilever_strip(64)
    model.add_end_moment(mesh.edge("x1"), 2 * np.pi * EI / 1.0, (0, -1, 0))
    result = model.solve_static(steps=24)
    tip = np.mean([result.position(k) for k in mesh.edge("x1")], axis=0)
    assert np.linalg.norm(tip - [0.0, 0.05, 0.0]) < 0.01
    # half-way the strip is a circle of radius L / (2 pi): the mid node sits at height 2 R
    mid = np.mean([result.position(k) for k in mesh.nodes_where(lambda x, y, z: abs(x - 0.5) < 1e-9)], axis=0)
    assert mid[2] == pytest.approx(2 / (2 * np.pi), rel=0.01)


def test_fixed_direction_couple_does_not_roll_the_strip_up():
    """The same moment as a dead couple (fixed -x force on the end fibres r_z, the initial
    value of the end moment's generalized force) only bends the end over: no circle."""
    mesh, model, EI = cantilever_strip(16)
    M = 2 * np.pi * EI
    tip = mesh.edge("x1")
    F = np.zeros(model.n_dof)
    F[12 * tip + 9] = -M / len(tip)
    model.add_load_vector(F)
    result = model.solve_static(steps=8)
    pos = np.mean([result.position(k) for k in tip], axis=0)
    assert np.linalg.norm(pos - [0.0, 0.05, 0.0]) > 0.3


def test_unconstrained_static_problem_is_a_clear_error():
    mesh = ancf.rectangle(1, 1, 2, 2, 0.01)
    model = ancf.Model(mesh, ancf.Material(1e9, 0.3))
    model.add_pressure(1.0)
    with pytest.raises(ancf.ConstraintError, match="6 free rigid-body"):
        model.solve_static()
    model.fix([0], "r")  # a pinned corner leaves the 3 rotations free
    with pytest.raises(ancf.ConstraintError, match="3 free rigid-body"):
        model.solve_static(linear=True)


def test_non_converging_newton_is_a_clear_error_with_history():
    mesh, model, EI = cantilever_strip(4)
    model.add_end_moment(mesh.edge("x1"), 40 * EI, (0, -1, 0))  # ~6 full turns in one step
    with pytest.raises(ancf.ConvergenceError) as info:
        model.solve_static(steps=1, max_iter=4, max_cuts=2)
    assert "did not converge" in str(info.value)
    assert len(info.value.history) == 3


def test_adaptive_steps_stop_at_a_load_they_cannot_pass(monkeypatch):
    """A load factor beyond which no step converges (a limit point under load control) ends in
    one ConvergenceError after a bounded number of attempts: steps grow again after each
    converged one, so cuts in a row never exceed max_cuts while the steps shrink towards zero
    (the former loop then ran forever at a fixed load factor)."""
    from ancf.solvers import newton, static
    real = newton.Newton.solve

    def solve(self, problem, e):
        result = real(self, problem, e)
        if problem.lam > 0.5:
            result.converged = False
        return result

    monkeypatch.setattr(static.Newton, "solve", solve)
    mesh, model, EI = cantilever_strip(2)
    model.add_point_force(mesh.nearest_node((1.0, 0.0, 0.0)), (0, 0, -1e-3))
    with pytest.raises(ancf.ConvergenceError, match="fell below") as info:
        model.solve_static(steps=4, max_cuts=6)
    attempts = len(info.value.history)
    assert attempts < 60, attempts
    assert max(h["load_factor"] for h in info.value.history if h["converged"]) <= 0.5


def test_conflicting_constraints_and_bad_nodes_are_errors():
    mesh = ancf.rectangle(1, 1, 1, 1, 0.01)
    model = ancf.Model(mesh, ancf.Material(1e9, 0.3))
    model.fix([0], "r3", 0.0)
    with pytest.raises(ancf.ConstraintError, match="fixed twice"):
        model.fix([0], "r3", 0.1)
    with pytest.raises(ancf.ConstraintError, match="do not exist"):
        model.fix([7], "r")
    with pytest.raises(ancf.ConstraintError, match="coordinate name"):
        model.fix([0], "w")
    with pytest.raises(ancf.LoadError, match="does not exist"):
        model.add_point_force(9, (0, 0, 1))


@pytest.mark.parametrize("backend", available_backends())
def test_definite_factorisation_solves_spd_systems_and_rejects_indefinite_ones(backend):
    """factorize(..., definite=True) (PARDISO: Cholesky) solves a positive definite system to
    round-off and raises SolverError for an indefinite one where the back end can tell
    (PARDISO); the plain factorisation solves both."""
    n = 200
    off = 0.3 * np.ones(n - 1)
    spd = sp.diags([off, 2.0 * np.ones(n), off], [-1, 0, 1], format="csr")
    d = 2.0 * np.ones(n)
    d[n // 2] = -2.0
    indefinite = sp.diags([off, d, off], [-1, 0, 1], format="csr")
    b = np.random.default_rng(0).standard_normal(n)
    for A in (spd, indefinite):
        x = factorize(A, backend).solve(b)
        assert np.linalg.norm(A @ x - b) < 1e-12 * np.linalg.norm(b)
    x = factorize(spd, backend, definite=True).solve(b)
    assert np.linalg.norm(spd @ x - b) < 1e-12 * np.linalg.norm(b)
    if backend == "pardiso":
        with pytest.raises(ancf.SolverError, match="indefinite"):
            factorize(indefinite, backend, definite=True)


@pytest.mark.parametrize("compiled", [True, False])
def test_reduction_to_the_free_coordinates_is_the_dense_submatrix(compiled, monkeypatch):
    """Reduction (the free x free block of the fixed pattern) equals indexing the dense matrix,
    with the compiled and with the NumPy restriction; and with nothing fixed it is all of A."""
    from ancf import constraints
    if not compiled:
        monkeypatch.setattr(constraints, "restrict", None)
    elif constraints.restrict is None:
        pytest.skip("numba not installed")
    mesh = ancf.rectangle(1.0, 0.5, 3, 2, 0.01)
    model = ancf.Model(mesh, ancf.Material(2.1e11, 0.3, 7850.0))
    model.fix(mesh.edge("x0"), "all")
    model.fix(mesh.edge("y1"), ["r3", "rx1"])
    ip, ind, _ = model.dofmap.pattern
    K = model.stiffness_matrix(model.e0 + 1e-3 * np.random.default_rng(2).standard_normal(model.n_dof))
    free = model.free_dofs
    red = constraints.Reduction(ip, ind, free, model.n_dof)
    np.testing.assert_array_equal(red.matrix(K).toarray(), K.toarray()[np.ix_(free, free)])
    whole = constraints.Reduction(ip, ind, np.arange(model.n_dof), model.n_dof)
    np.testing.assert_array_equal(whole.matrix(K).toarray(), K.toarray())


def test_upper_triangle_for_pardiso_equals_scipys_triu():
    """The compiled upper triangle handed to PARDISO equals scipy's triu, also for a CSR matrix
    whose column indices are not sorted."""
    from ancf.solvers.linear import _upper
    A = sp.random(60, 60, density=0.2, format="csr", random_state=4)
    A = (A + A.T).tocsr()
    perm = np.random.default_rng(1).permutation
    for i in range(A.shape[0]):  # shuffle the columns within every row
        s = slice(A.indptr[i], A.indptr[i + 1])
        p = perm(s.stop - s.start)
        A.indices[s], A.data[s] = A.indices[s][p], A.data[s][p]
    A.has_sorted_indices = False
    U = _upper(A)
    assert U.has_sorted_indices
    np.testing.assert_array_equal(U.toarray(), np.triu(A.toarray()))


# -- the solver layer: system contract, Newton, counters, options ------------------------------
def test_newton_counts_its_work_and_reuses_the_symbolic_analysis():
    """Full Newton on the end-moment roll-up: one factorisation per correction, every state
    evaluated once (forces and tangent in one kernel call where the state needs a tangent, the
    forces alone where quadratic convergence predicts it converged), a single symbolic analysis
    for all of them (the pattern never changes), and one final substitution per step beyond
    the corrections."""
    mesh, model, EI = cantilever_strip(8)
    model.add_end_moment(mesh.edge("x1"), np.pi * EI, (0, -1, 0))
    result = model.solve_static(steps=4, newton="full")
    c = result.counters
    assert c.steps == 4 and c.cutbacks == 0
    assert c.iterations == result.iterations
    assert c.factorizations == c.iterations
    # each step evaluates its start and one state per correction, each once
    assert c.assemblies + c.residuals == c.iterations + c.steps
    assert c.iterations <= c.assemblies < c.iterations + c.steps  # a converged iterate mostly without tangent
    assert c.analyses == 1
    assert c.solves == c.iterations + c.steps  # the final correction of each step


def test_full_newton_evaluates_each_state_once_with_the_same_result(monkeypatch):
    """Forces and tangent of an iterate in one kernel call (Newton.fuse) give the state of
    separate calls, with fewer kernel calls: one per state instead of a forces call per state
    plus a tangent call per correction. Equal to rounding, not bit for bit: forces alone come
    from the force path of the stages (S . dE summed in another order)."""
    from ancf.solvers.newton import Newton
    calls = {}

    def solve(fuse):
        mesh, model, EI = cantilever_strip(8)
        model.add_end_moment(mesh.edge("x1"), np.pi * EI, (0, -1, 0))
        internal = model.internal
        n = [0]

        def counted(*args, **kwargs):
            n[0] += 1
            return internal(*args, **kwargs)

        model.internal = counted
        monkeypatch.setattr(Newton, "fuse", fuse)
        result = model.solve_static(steps=4, newton="full")
        calls[fuse] = n[0]
        return result

    fused, separate = solve(True), solve(False)
    u = separate.e - separate.model.e0
    assert np.abs(fused.e - separate.e).max() <= 1e-12 * np.abs(u).max()
    assert fused.iterations == separate.iterations
    c = separate.counters
    assert calls[False] == c.iterations + (c.iterations + c.steps)  # tangents + residuals
    assert calls[True] == c.iterations + c.steps  # one per state


def test_auto_newton_keeps_the_factorisation_and_reaches_the_full_newton_state():
    """newton="auto" in statics reuses factorisations across iterations and load steps and ends
    at the state full Newton (the default) finds (to the tolerance's consequence on positions)."""
    mesh, model, EI = cantilever_strip(8)
    model.add_end_moment(mesh.edge("x1"), 0.5 * np.pi * EI, (0, -1, 0))
    full = model.solve_static(steps=4, newton="full")
    mesh2, model2, _ = cantilever_strip(8)
    model2.add_end_moment(mesh2.edge("x1"), 0.5 * np.pi * EI, (0, -1, 0))
    auto = model2.solve_static(steps=4, newton="auto")
    assert auto.counters.factorizations < full.counters.factorizations
    np.testing.assert_allclose(auto.e, full.e, atol=1e-9)


class _PinnedByMultiplier:
    """A static problem with one Lagrange multiplier y: the equation e[d] = value added to the
    equilibrium (R_free + B^T y = 0, B e_free - value = 0), through the system's border hook."""

    def __init__(self, model, system, lam, d, value):
        from ancf.solvers.static import StaticProblem
        self.base = StaticProblem(model, system, lam)
        self.free = system.free
        self.k = int(np.flatnonzero(self.free == d)[0])
        self.value = value
        import scipy.sparse as sp
        self.B = sp.csr_matrix(([1.0], ([0], [self.k])), shape=(1, len(self.free)))

    def residual(self, x):
        e, y = x[:-1], x[-1]
        R, ref = self.base.residual(e)
        R = R.copy()
        R[self.k] += y
        return np.append(R, e[self.free[self.k]] - self.value), ref

    def linearize(self, x):
        from ancf.solvers.system import Border
        self.base.system.linearize(x[:-1], self.base.terms(), Border(self.B))

    def has_tangent(self):
        return self.base.system.linearized is not None

    def solve(self, rhs):
        return self.base.system.solve(rhs)

    def update(self, x, dx):
        x[self.free] += dx[:-1]
        x[-1] += dx[-1]
        return np.abs(dx[:-1]).max() / max(1.0, np.abs(x[:-1]).max())


def test_extra_unknowns_through_the_border_hook_equal_a_fixed_coordinate():
    """A tip coordinate held by a Lagrange multiplier (bordered, indefinite iteration matrix)
    gives the state of the same coordinate fixed at that value: the hook a constrained solver
    builds on. The multiplier is minus the force the support supplies, F_e - F_ext there."""
    from ancf.solvers.newton import Newton
    from ancf.solvers.system import SerialSystem
    mesh, model, EI = cantilever_strip(4)
    tip = mesh.edge("x1")
    model.add_point_force(tip[0], (0.0, 0.0, -20.0))
    d, value = 12 * tip[1] + 2, -0.05
    system = SerialSystem(model)
    problem = _PinnedByMultiplier(model, system, 1.0, d, value)
    x = np.append(model.e0.copy(), 0.0)
    result = Newton("full", tol=1e-10).solve(problem, x)
    assert result.converged
    assert system.negative_pivots == 1  # the saddle point: one negative eigenvalue
    mesh2, ref, _ = cantilever_strip(4)
    ref.add_point_force(tip[0], (0.0, 0.0, -20.0))
    ref.fix([tip[1]], "r3", value)
    e_ref = ref.solve_static(steps=1, rtol=1e-10).e
    np.testing.assert_allclose(x[:-1], e_ref, atol=1e-10)
    support = (ref.elastic_forces(e_ref) - ref.external_forces(e_ref))[d]
    assert abs(support) > 1.0
    assert x[-1] == pytest.approx(-support, rel=1e-6)


def test_failed_static_solve_can_return_its_last_converged_state():
    """raise_on_failure=False: the last converged load factor below 1 and converged False
    (the attribute was always True before: a failed solve only raised)."""
    mesh, model, EI = cantilever_strip(4)
    model.add_end_moment(mesh.edge("x1"), 40 * EI, (0, -1, 0))
    result = model.solve_static(steps=4, max_iter=3, max_cuts=1, raise_on_failure=False)
    assert not result.converged
    assert result.load_factor < 1.0
    assert result.counters.cutbacks == 2
    assert "NOT CONVERGED" in repr(result)
    ok = cantilever_strip(4)[1].solve_static(linear=True)
    assert ok.converged and ok.load_factor == 1.0


@pytest.mark.parametrize("backend", available_backends())
def test_factorisations_report_the_inertia(backend):
    """Negative pivots = negative eigenvalues (Sylvester) for both solvers: what path
    following reads at limit and bifurcation points."""
    n = 50
    d = np.linspace(1.0, 2.0, n)
    d[[3, 17, 40]] *= -1
    A = sp.diags([0.1 * np.ones(n - 1), d, 0.1 * np.ones(n - 1)], [-1, 0, 1], format="csr")
    assert factorize(A, backend).negative_pivots == np.count_nonzero(np.linalg.eigvalsh(A.toarray()) < 0) == 3


def test_former_backend_keyword_maps_onto_the_linear_solver_and_warns():
    mesh, model, EI = cantilever_strip(4)
    model.add_point_force(mesh.edge("x1")[0], (0, 0, -1.0))
    new = model.solve_static(linear=True, linear_solver="superlu")
    with pytest.warns(DeprecationWarning, match="linear_solver"):
        old = model.solve_static(linear=True, backend="superlu")
    np.testing.assert_array_equal(old.e, new.e)
    with pytest.warns(DeprecationWarning), pytest.raises(ancf.InputError, match="backend"):
        model.solve_static(backend="mumps")
    with pytest.raises(ancf.InputError, match="linear_solver"):
        model.solve_static(linear_solver="lapack")
    with pytest.raises(ancf.InputError, match="assembly"):
        model.solve_static(assembly="mpi")
    with pytest.warns(DeprecationWarning), pytest.raises(ancf.InputError, match="contradicts"):
        model.solve_static(backend="pardiso", linear_solver="superlu")


def test_threads_follow_the_problem_size_and_can_be_set(monkeypatch):
    from ancf.solvers import linear
    monkeypatch.delenv("ANCF_THREADS", raising=False)
    assert linear.threads_for(100) == 1
    assert linear.threads_for(linear.THREADS_MIN_UNKNOWNS) == linear.max_threads()
    assert linear.threads_for(100, threads=2) == 2
    monkeypatch.setenv("ANCF_THREADS", "3")
    assert linear.threads_for(100) == 3
    with linear.threads(1):  # a context wins over the environment
        assert linear.threads_for(10**6) == 1
    monkeypatch.setenv("ANCF_THREADS", "many")
    with pytest.raises(ancf.InputError, match="ANCF_THREADS"):
        linear.threads_for(100)
    with pytest.raises(ancf.InputError, match="threads"):
        linear.threads_for(100, threads=0)


def test_static_progress_reports_every_converged_load_step(capsys):
    mesh, model, EI = cantilever_strip(4)
    model.add_end_moment(mesh.edge("x1"), 0.5 * np.pi * EI, (0, -1, 0))
    seen = []
    model.solve_static(steps=3, progress=lambda lam, its: seen.append((lam, its)))
    assert [s[0] for s in seen] == pytest.approx([1 / 3, 2 / 3, 1.0])
    assert all(its >= 1 for _, its in seen)
    model.solve_static(steps=2, progress=True)  # a bar on standard error
    assert "static" in capsys.readouterr().err
    with pytest.raises(ancf.InputError, match="progress"):
        model.solve_static(progress="yes")
    with pytest.raises(ancf.InputError, match="steps"):
        model.solve_static(steps=0)
