"""Guards against non-finite numbers: no NaN or inf reaches a factorisation or a substitution
(PARDISO may crash on them). Each failure is one :class:`~ancf.errors.SolverError` line naming
what is not finite and the inputs that likely made it so."""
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
    hint = "check the densities (rho > 0 everywhere)" if _kind(what) == "mass" else SINGULAR_HINT
    return SolverError(f"{what} is singular ({detail}): {hint}")
