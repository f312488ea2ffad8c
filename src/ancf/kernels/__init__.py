"""Compiled element kernels (numba), with the same results as the NumPy reference kernel in
:mod:`ancf.elements.base`. Used automatically when numba is installed and the variant forms
its strains the default way (Green strain at the quadrature points); ``ANCF_KERNEL=numpy``
forces the reference kernel."""
import os

try:
    if os.environ.get("ANCF_KERNEL", "").lower() == "numpy":
        raise ImportError("numpy kernel requested")
    from .assumed_numba import assumed_response  # noqa: F401
    from .green_numba import green_algorithmic, green_response  # noqa: F401
    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - depends on the installation
    green_response = None
    green_algorithmic = None
    assumed_response = None
    HAVE_NUMBA = False
