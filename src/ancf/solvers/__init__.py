"""Solvers, one idea per module (see docs/solvers.md):

- :mod:`.linear`: sparse factorisations (PARDISO, SuperLU) with inertia, and the thread policy;
- :mod:`.checks`: no NaN or inf reaches a factorisation, and no solver returns one;
- :mod:`.system`: the system contract (forces, linearize, solve, counters) and the serial system;
- :mod:`.newton`: the Newton iteration and its strategies (full, modified, auto);
- :mod:`.static`: static equilibrium by load steps with cut-back;
- :mod:`.integrators`: the time integrators as classes; :mod:`.dynamic`: ``integrate()``;
- :mod:`.modal`: eigenmodes by shift-invert;
- :mod:`.progress`: progress bars and callbacks.

The distributed system lives in :mod:`ancf.petsc`, which imports this package, never the
other way round.
"""
