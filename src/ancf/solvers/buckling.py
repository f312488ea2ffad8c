"""Linearised buckling: (K_0 + lambda K_sigma) phi = 0.

About a state e (the reference e0 by default) at load factor ``base`` (0 by default):

- K_0 = K_t(e) - base K_L(e): the tangent on the free coordinates (K_L the load stiffness of
  configuration-dependent loads);
- v = K_0^-1 q: the change of e per unit load factor (q = -dR/dlambda: the loads, and the
  prescribed motion, :func:`~ancf.solvers.steps.load_vector`); at the reference this is the
  linear pre-buckling solution K_0 v = F_ext;
- K_sigma = d/dlambda [K_t(e + lambda v) - (base + lambda) K_L(e + lambda v)] at lambda = 0:
  the directional derivative of the tangent along the pre-buckling path, evaluated as the
  central difference of two tangents,
  K_sigma = [K(e + h v, base + h) - K(e - h v, base - h)] / (2 h).
  For Green-strain elements with the St. Venant-Kirchhoff law (every registered variant:
  assumed strains interpolate Green strains, the enhanced strains are condensed linearly)
  K_t is a quadratic polynomial in e, so the difference is exact up to round-off (h moves the
  nodes by 1 % of the model size); a configuration-dependent load adds an O(h^2) error.
  K_sigma holds the geometric stiffness of the pre-buckling stresses S(v) and the first-order
  change of the material stiffness with the pre-buckling displacement (the
  initial-displacement matrix, whose share is of the order of the pre-buckling strain).

The load factors are the eigenvalues lambda of K_0 phi = lambda (-K_sigma) phi: with mu = 1 /
lambda, -K_sigma phi = mu K_0 phi, K_0 positive definite (a state below its stability limit),
the k largest positive mu give the k lowest positive load factors (negative ones belong to the
reversed load and are not reported). Up to :data:`DENSE_LIMIT` free coordinates a dense
generalized eigensolver, above it ARPACK (scipy's eigsh, mode 2, K_0 factorised once).
"""
import time

import numpy as np
import scipy.linalg as sla
import scipy.sparse.linalg as spla

from ..errors import InputError, SolverError
from ..results import BucklingResult
from .checks import check_matrix, singular
from .linear import single_threaded_mkl
from .linear import threads as _threads
from .static import check_constrained
from .steps import load_vector, prescribed_direction
from .system import SerialSystem, Terms

DENSE_LIMIT = 800  # free coordinates up to which the dense eigensolver is used


def solve_buckling(model, k=4, e=None, base=0.0, linear_solver=None, threads=None, system=None, tol=0.0,
                   step=1e-2):
    """The ``k`` lowest positive buckling load factors about ``e`` (default e0) at load factor
    ``base``; see the module docstring. ``e`` may also be a result with an ``e`` and a
    ``load_factor`` (:class:`~ancf.results.StaticResult`, :class:`~ancf.results.PathResult`),
    whose load factor is then the base. ``step``: h v moves the nodes by this fraction of the
    model's size. Returns a :class:`ancf.results.BucklingResult`."""
    if int(k) != k or k < 1:
        raise InputError(f"k = {k!r}: must be a positive integer number of buckling modes")
    if hasattr(e, "e") and hasattr(e, "load_factor"):
        e, base = e.e, e.load_factor
    e = model.e0.copy() if e is None else np.array(e, dtype=float)
    if e.shape != (model.n_dof,):
        raise InputError(f"e: expected shape ({model.n_dof},), got {e.shape}")
    check_constrained(model)
    t0 = time.perf_counter()
    if system is None:
        system = SerialSystem(model, linear_solver=linear_solver, threads=threads)
    free = system.free
    if int(k) > len(free):
        raise InputError(f"k = {k}: the model has only {len(free)} free coordinates")
    with _threads.of(system):
        # K_0 and v = K_0^-1 q
        system.linearize(e, Terms(stiffness=1.0, load=base))
        system.factorize()
        neg = system.negative_pivots
        if neg:
            raise SolverError(f"the tangent at this state has {neg} negative eigenvalue(s): the state is past a "
                              "stability limit, where linearised buckling does not apply (trace the path with "
                              "solve_path and read its negative pivots)")
        v = np.zeros(model.n_dof)
        v[free] = system.solve(load_vector(model, system, e))
        fixed, d = prescribed_direction(model)
        v[fixed] = d
        scale = float(np.ptp(model.mesh.nodes, axis=0).max()) or 1.0
        pos = np.abs(v.reshape(-1, 12)[:, :3]).max()
        vmax = pos if pos > 0 else np.abs(v).max()
        if not vmax > 0:
            raise SolverError("the loads do not move the model: no pre-buckling state")
        h = step * scale / vmax
        with np.errstate(over="ignore", invalid="ignore"):  # an overflow: checked below
            Kp = system.matrix(e + h * v, Terms(stiffness=1.0, load=base + h))[0]
            Km = system.matrix(e - h * v, Terms(stiffness=1.0, load=base - h))[0]
            Ks = (Kp - Km) / (2.0 * h)
            Ks = 0.5 * (Ks + Ks.T)
        Ks = check_matrix(Ks, "the load-geometric stiffness matrix K_sigma")
        if len(free) <= DENSE_LIMIT:
            K0 = system.matrix(e, Terms(stiffness=1.0, load=base))[0].toarray()
            n = len(free)
            try:
                mu, V = sla.eigh(-Ks.toarray(), K0, subset_by_index=[max(n - int(k) - 2, 0), n - 1])
            except np.linalg.LinAlgError as exc:  # K_0 not positive definite
                raise singular("the tangent stiffness matrix K_0", f"or indefinite: {exc}") from None
        else:
            op = spla.LinearOperator(Ks.shape, matvec=system.solve, dtype=float)
            n_want = min(int(k) + 2, len(free) - 1)
            try:
                with single_threaded_mkl():
                    mu, V = spla.eigsh(-Ks.tocsr(), k=n_want, M=system.matrix(e, Terms(1.0, base))[0],
                                       Minv=op, which="LA", ncv=min(len(free), max(2 * n_want + 1, 30)),
                                       tol=tol)
            except spla.ArpackNoConvergence as exc:
                raise SolverError(f"buckling eigensolver did not converge ({exc})") from None
        keep = mu > 1e-12 * max(np.abs(mu).max(), 1e-300)
        mu, V = mu[keep], V[:, keep]
        order = np.argsort(-mu)[:int(k)]
        lam, V = 1.0 / mu[order], V[:, order]
        if not (np.isfinite(lam).all() and np.isfinite(V).all()):
            raise SolverError("the buckling eigenproblem gave non-finite modes: check the loads, the thickness and "
                              "the material parameters")
    shapes = np.zeros((model.n_dof, len(lam)))
    shapes[free] = V
    for i in range(shapes.shape[1]):
        p = shapes[:, i].reshape(-1, 12)[:, :3]
        m = p.flat[np.argmax(np.abs(p))] if np.abs(p).max() > 0 else shapes[np.argmax(np.abs(shapes[:, i])), i]
        shapes[:, i] /= m
    return BucklingResult(model, lam, shapes, e, base, neg, time.perf_counter() - t0, system.counters.copy())
