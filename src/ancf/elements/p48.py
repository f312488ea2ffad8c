"""ANCF-P48: the original fully-parameterized plate element (Mikkola & Shabana 2003) with
3D St. Venant-Kirchhoff elasticity and the Green strain (Eq. 12-13, 20-21)."""
from ..materials import svk_3d
from .base import ElementVariant


class P48(ElementVariant):
    name = "P48"
    description = "3D St. Venant-Kirchhoff, Green strain at the quadrature points"

    def constitutive(self, material):
        return svk_3d(material)
