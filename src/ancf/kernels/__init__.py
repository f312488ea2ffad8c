"""Compiled kernels beside the NumPy reference code, with the same results (tested equal).

- :mod:`.staged`: the integration stage of the bound element set (forces, exact tangent,
  energy, stresses, discrete-gradient forces), specialised by numba per strain treatment
  through the stage functions of :mod:`.stages` (Green strain) and :mod:`.assumed_numba`
  (assumed shear) and :mod:`.director_numba` (director kinematics); the law at each point by
  code (:mod:`.laws_numba`). A strain part may name the oldest numba that compiles its stage in
  reasonable time (``StrainPart.min_numba``); with an older numba (Debian 12's 0.56) that
  treatment runs the NumPy path.
- :mod:`.tables_numba`: the quadrature tables; :mod:`.csr_numba`: the CSR pattern helpers.
- :mod:`.preintegrated`: the pre-integrated St. Venant-Kirchhoff form, a checked reference that
  the element set does not dispatch to (``benchmarks/bench_preintegrated.py``: slower than the
  compiled Gauss-point kernel for this 48-coordinate element).

``COMPILED`` is the one switch between the compiled kernels and the NumPy reference code for
element evaluation and quadrature tables: True unless the environment variable
``ANCF_KERNEL=numpy`` is set (or numba is missing); tests flip it at run time.
"""
import os

COMPILED = os.environ.get("ANCF_KERNEL", "").lower() != "numpy"

try:
    import numba  # noqa: F401
    HAVE_NUMBA = True
    NUMBA_VERSION = tuple(int(x) for x in numba.__version__.split(".")[:2])
except (ImportError, ValueError):  # pragma: no cover - depends on the installation
    HAVE_NUMBA = False
    NUMBA_VERSION = (0, 0)


def compiled():
    """True when element kernels and tables run compiled (numba there and COMPILED on)."""
    return COMPILED and HAVE_NUMBA
