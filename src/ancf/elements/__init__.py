"""Element variants (found by a scan of this package and the ``ancf.elements`` entry points) and
the bound element set that evaluates them; see :mod:`ancf.elements.base`."""
from .base import ElementVariant, element_names, get_element
from .bound import ElementSet
from .strains import GreenStrain, StrainPart, StrainTreatment

__all__ = ["ElementSet", "ElementVariant", "GreenStrain", "StrainPart", "StrainTreatment", "element_names",
           "get_element"]
