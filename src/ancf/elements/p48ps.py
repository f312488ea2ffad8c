"""ANCF-P48ps: P48's Green strain with the plane-stress form of the material law (isotropic:
in-plane Q, transverse shear k_s G, a decoupled thickness stiffness E), strains in the local
plate frame."""
from .base import ElementVariant
from .strains import GreenStrain, StrainTreatment


class P48ps(ElementVariant):
    name = "P48ps"
    description = "Green strain, plane-stress law with the thickness stretch decoupled (no Poisson thickness locking)"
    strain = StrainTreatment(GreenStrain())
    kernel = "compiled"

    def law(self, material):
        return material.plane_stress()
