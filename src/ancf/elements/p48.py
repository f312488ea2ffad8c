"""ANCF-P48: the original fully-parameterized plate element (Mikkola & Shabana 2003): the Green
strain at the quadrature points (Eq. 12-13, 20-21) with the full 3D material law."""
from .base import ElementVariant
from .strains import GreenStrain, StrainTreatment


class P48(ElementVariant):
    name = "P48"
    description = "Green strain at the quadrature points, full 3D material law"
    strain = StrainTreatment(GreenStrain())
    kernel = "compiled"
