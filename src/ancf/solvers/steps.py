"""Step control shared by load stepping (:mod:`.static`) and path following (:mod:`.path`).

- :func:`step_factor`: the next step from the Newton corrections of the last one (grow after
  easy steps, shrink after hard ones);
- :func:`first_increment`: a first load increment whose linear predictor rotates no nodal
  gradient by more than a limit (thin plates whose linear response is many times the
  nonlinear one);
- :func:`load_vector`: q = -dR/dlambda on the free coordinates, the direction a load factor
  moves the equilibrium in (loads and prescribed motion).
"""
import numpy as np

#: Newton corrections per step that the adaptive step aims at, by strategy (see
#: :func:`step_factor`). More than the 4-6 usual with rotational shell coordinates: in
#: absolute nodal coordinates a correction from near equilibrium moves the nodes along
#: straight lines and overshoots into a stretched state that the next correction undoes, so
#: thin plates in large rotation need several corrections at any step size (the roll-up of a
#: 64 x 1 strip: 7 a step at L/H = 100, 14 at L/H = 1000). A smaller aim only shrinks the
#: steps: that roll-up in 70 steps and 427 corrections aiming at 6, 9 and 114 aiming at 15.
#: Full Newton (the static default) aims at 25: on the static cases of
#: benchmarks/bench_defaults.py (P48ans-eas: Sze's end-loaded cantilever 7 x 1, the roll-up
#: 10 x 1, the pull-out cylinder 8 x 8, the slit annulus 7 x 35) it took 32, 102, 61 and 115
#: corrections against 39, 118, 67 and 131 aiming at 15, and 31-37, 101-139, 60-61 and 115-200
#: at 20-30 with other step limits (one run each).
TARGET_ITERATIONS = {"full": 25, "modified": 20, "auto": 15}

#: gradient change (about a rotation in rad) of the first step's linear predictor
ROTATION_LIMIT = 0.3


def step_factor(iterations, target):
    """Factor of the next step after a converged one of ``iterations`` Newton corrections:
    target / iterations within [1/2, 2] (the iteration-count rule of Crisfield 1991, sect.
    9.4, with exponent 1 instead of 1/2)."""
    return float(np.clip(target / max(int(iterations), 1), 0.5, 2.0))


def first_increment(model, a, limit=ROTATION_LIMIT):
    """The load increment at which the linear predictor ``a`` (change of e per unit load
    factor, all coordinates) changes no nodal gradient by more than ``limit``; inf when it
    changes none."""
    grad = np.abs(np.asarray(a).reshape(-1, 12)[:, 3:]).max() if len(a) else 0.0
    return float(limit / grad) if grad > 0 else np.inf


def prescribed_direction(model):
    """d: the change of the prescribed coordinates per unit load factor (n_fixed,)."""
    fixed = model.fixed_dofs
    return fixed, model.fixed_values - model.e0[fixed]


def load_vector(model, system, e):
    """q = -dR/dlambda on the free coordinates at e: F_ext(e) minus K_t(e) times the change
    of the prescribed coordinates per unit load factor (a central difference of two force
    evaluations, exact to O(h^2), only when some prescribed value differs from e0). [N]"""
    free = system.free
    q = model.external_forces(e)[free]
    fixed, d = prescribed_direction(model)
    if len(fixed) and np.any(d != 0):
        h = 1e-6 * max(1.0, float(np.abs(e).max())) / float(np.abs(d).max())
        ep, em = e.copy(), e.copy()
        ep[fixed] += h * d
        em[fixed] -= h * d
        q = q - (system.forces(ep) - system.forces(em))[free] / (2 * h)
    return q
