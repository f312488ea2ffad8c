"""ANCF-P48ps: P48 kinematics with the plane-stress law (in-plane Q, transverse shear k_s G,
a decoupled thickness stiffness E), strains in the local plate frame."""
from ..materials import plane_stress
from .base import ElementVariant


class P48ps(ElementVariant):
    name = "P48ps"
    description = "plane-stress law, thickness stretch decoupled (no Poisson thickness locking)"

    def constitutive(self, material):
        return plane_stress(material)
