"""Material parameters and the St. Venant-Kirchhoff laws S = D E (Voigt, see _conventions)."""
import math

import numpy as np

from .errors import MaterialError


class Material:
    """Linear-elastic isotropic material: Young's modulus ``E`` [Pa], Poisson's ratio ``nu`` [-],
    density ``rho`` [kg/m^3], shear correction factor ``k_s`` [-] (used by the plane-stress law)."""

    def __init__(self, E, nu, rho=0.0, k_s=1.0):
        self.E = _check("E", E, lambda v: v > 0, "must be > 0 (Young's modulus in Pa)")
        self.nu = _check("nu", nu, lambda v: -1.0 < v < 0.5,
                         "must lie in (-1, 0.5) for a compressible St. Venant-Kirchhoff material")
        self.rho = _check("rho", rho, lambda v: v >= 0, "must be >= 0 (density in kg/m^3)")
        self.k_s = _check("k_s", k_s, lambda v: v > 0, "must be > 0 (shear correction factor)")

    @property
    def G(self):
        """Shear modulus E / (2 (1 + nu)). [Pa]"""
        return self.E / (2.0 * (1.0 + self.nu))

    @property
    def lame(self):
        """Lame parameters (lambda, mu). [Pa]"""
        lam = self.E * self.nu / ((1.0 + self.nu) * (1.0 - 2.0 * self.nu))
        return lam, self.G

    def __repr__(self):
        return f"Material(E={self.E:g}, nu={self.nu:g}, rho={self.rho:g}, k_s={self.k_s:g})"


def _check(name, value, ok, why):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise MaterialError(f"{name} = {value!r}: must be a number; {why}") from None
    if math.isnan(v) or math.isinf(v) or not ok(v):
        raise MaterialError(f"{name} = {value!r}: {why}")
    return v


def svk_3d(material):
    """3D St. Venant-Kirchhoff: S = lambda tr(E) I + 2 mu E, as a 6 x 6 Voigt matrix. [Pa]"""
    lam, mu = material.lame
    D = np.zeros((6, 6))
    D[:3, :3] = lam
    D[[0, 1, 2], [0, 1, 2]] += 2 * mu
    D[[3, 4, 5], [3, 4, 5]] = mu
    return D


def plane_stress(material):
    """Plane-stress law of P48ps: in-plane Q = E/(1-nu^2) [[1, nu], [nu, 1]], in-plane shear G,
    transverse shear k_s G, and a thickness stiffness E decoupled from the in-plane strains
    (S_zz = 0 exactly would leave the fibre stretch without stiffness). [Pa]"""
    E, nu, G = material.E, material.nu, material.G
    D = np.zeros((6, 6))
    q = E / (1.0 - nu * nu)
    D[0, 0] = D[1, 1] = q
    D[0, 1] = D[1, 0] = nu * q
    D[2, 2] = E
    D[3, 3] = D[4, 4] = material.k_s * G
    D[5, 5] = G
    return D
