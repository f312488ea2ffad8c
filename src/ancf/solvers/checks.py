"""Guards against non-finite numbers: no NaN or inf reaches a factorisation or a substitution
(PARDISO may crash on them), and no solver returns a state, or stresses, that are not finite.
Each failure is one :class:`~ancf.errors.SolverError` line naming what is not finite and the
inputs that likely made it so."""
import numpy as np
import scipy.sparse as sp

from ..errors import SolverError


class NonFiniteError(SolverError):
    """A matrix or vector with NaN or inf entries before a factorisation or a solve: a defect of
    the input (material parameters, ply angles, loads), not a diverging iterate, so the solvers
    pass it on instead of cutting the step."""


#: the likely inputs behind a non-finite or singular matrix, by what the matrix is
NONFINITE_HINTS = {"mass": "check the densities (rho) and the thickness",
                   "stiffness": "check the material parameters, ply angles, thickness and loads"}
SINGULAR_HINT = ("a direction without stiffness (too few constraints, a mechanism, a zero-energy mode of a "
                 "reduced quadrature order) or a thickness or material parameters out of range")


def _kind(what):
    return "mass" if "mass" in what else "stiffness"


def check_matrix(A, what="the stiffness matrix"):
    """Raise NonFiniteError if the (sparse or dense) matrix ``A`` has a NaN or inf entry."""
    data = A.data if sp.issparse(A) else np.asarray(A)
    if not np.isfinite(data).all():
        raise NonFiniteError(f"{what} has non-finite entries (NaN or inf): {NONFINITE_HINTS[_kind(what)]}")
    return A


def check_vector(b, what="the right-hand side"):
    """Raise NonFiniteError if the vector (or block of vectors) ``b`` has a NaN or inf entry."""
    if not np.isfinite(np.asarray(b)).all():
        raise NonFiniteError(f"{what} has non-finite entries (NaN or inf): check the loads and the prescribed "
                             "values")
    return b


def singular(what, detail):
    """The SolverError of a singular ``what`` (a matrix), ``detail`` from the linear solver."""
    hint = ("check the densities (rho > 0 everywhere) and the mass quadrature order" if _kind(what) == "mass"
            else SINGULAR_HINT)
    return SolverError(f"{what} is singular ({detail}): {hint}")


def input_scale(model):
    """The loads and prescribed values of ``model`` in a few words: the largest load component
    [N] and the largest prescribed change of a coordinate, against the size of the plate [m]."""
    plate = getattr(model, "plate", model)  # a mechanism's plate
    F = np.abs(plate.constant_load)
    fixed = plate.fixed_dofs
    moved = np.abs(plate.fixed_values - plate.e0[fixed]) if len(fixed) else np.zeros(1)
    size = float(np.ptp(plate.mesh.nodes, axis=0).max())
    return (f"largest load component {F.max(initial=0.0):.3g} N, largest prescribed change {moved.max():.3g} on "
            f"a plate of {size:.3g} m")


def check_state(model, e, what="the solution", linear=False, stresses=True):
    """Raise SolverError unless the coordinates ``e`` (n_dof,) or (n, n_dof) are finite and, with
    ``stresses``, so are the strains and stresses of the last (or only) state at the quadrature
    points (``linear``: the linearised ones). Returns e."""
    e = np.asarray(e, dtype=float)
    plate = getattr(model, "plate", model)
    if not np.isfinite(e).all():
        raise SolverError(f"{what} is not finite (NaN or inf coordinates): the loads or prescribed values are "
                          f"far too large ({input_scale(model)})")
    if stresses:
        from ..postprocess import von_mises
        last = e if e.ndim == 1 else e[-1]
        with np.errstate(over="ignore", invalid="ignore"):
            E, S = plate.strains_and_stresses(last[:plate.n_dof], linear=linear)
            finite = np.isfinite(E).all() and np.isfinite(S).all() and np.isfinite(von_mises(S)).all()
        if not finite:
            raise SolverError(f"the stresses of {what} are not finite (overflow): the loads or prescribed values "
                              f"are far too large ({input_scale(model)})")
    return e


def check_fields(model, fields, what="the output"):
    """Raise SolverError if a point-data array of ``fields`` (name -> array) is not finite:
    nothing non-finite is written to a file."""
    for name, data in fields.items():
        if not np.isfinite(data).all():
            raise SolverError(f"{what}: non-finite {name} (overflow): the loads or prescribed values are far too "
                              f"large ({input_scale(model)})")
    return fields
