"""Material laws S(E) (second Piola-Kirchhoff stress of the Green strain, Voigt, see
_conventions) and the assignment of laws to the elements of a mesh.

Every law answers the same few questions the bound element set (:mod:`ancf.elements.bound`)
asks at each quadrature point: its stiffness D in its own axes (linear laws: S = D E; others:
the tangent at E = 0), a kernel code with parameters (hyperelastic laws), its density, its
plies through the thickness, and its plane-stress form. The equations are in docs/materials.md.
"""
import math

import numpy as np

from .errors import MaterialError

#: kernel law codes: S = D E, compressible Neo-Hooke, compressible Mooney-Rivlin
LINEAR, NEO_HOOKE, MOONEY_RIVLIN = 0, 1, 2
#: the moduli a law accepts [Pa] (diamond: 1.2e12; the lower end leaves room for any unit of
#: stress, a smaller modulus stalls the solvers) and the largest density [kg/m^3] (osmium: 2.3e4)
MIN_MODULUS, MAX_MODULUS, MAX_DENSITY = 1e-6, 1e15, 1e8
#: largest ply angle magnitude [deg]
MAX_ANGLE_DEG = 360.0


def _modulus(name, value, why="a modulus in Pa", strict=True):
    """A modulus in [MIN_MODULUS, MAX_MODULUS] Pa (or 0 when not ``strict``), or MaterialError."""
    rng = f"in [{MIN_MODULUS:g}, {MAX_MODULUS:g}] Pa" + ("" if strict else " or 0")
    return _check(name, value, lambda v: MIN_MODULUS <= v <= MAX_MODULUS or (not strict and v == 0),
                  f"must lie {rng} ({why})")


def _density(value):
    return _check("rho", value, lambda v: 0 <= v <= MAX_DENSITY,
                  f"must be >= 0 and at most {MAX_DENSITY:g} kg/m^3 (density)")


def _shear_factor(k_s):
    """(k_s, given): the shear correction factor (default 1) and whether it was given."""
    if k_s is None:
        return 1.0, False
    return _check("k_s", k_s, lambda v: 0 < v <= 10, "must lie in (0, 10] (shear correction factor)"), True


def _not_taken(law, k_s):
    if k_s is not None:
        raise MaterialError(f"{law}: k_s = {k_s!r}: this law has no plane-stress form, so no shear correction "
                            "factor (only Material and Orthotropic take k_s, for P48ps); remove it")


class Law:
    """Base of the material laws (a law at a material point, or a laminate of them)."""

    rho = 0.0
    #: kernel code of the law (LINEAR: S = D E with ``stiffness()``)
    code = LINEAR
    #: True when D is unchanged by a rotation about the plate normal (no ply angle needed)
    isotropic = True

    def stiffness(self):
        """6 x 6 Voigt matrix in the law's own axes (1 fibre, 2 in-plane transverse, 3 normal):
        S = D E for a linear law, dS/dE at E = 0 for the others. [Pa]"""
        raise NotImplementedError

    def parameters(self):
        """The four kernel parameters of a hyperelastic law (zeros for a linear one)."""
        return np.zeros(4)

    def plane_stress(self):
        """The plane-stress form of the law (used by P48ps)."""
        raise MaterialError(f"{self!r}: has no plane-stress form; use a 3D element variant "
                            "(P48, P48ans, P48ans-eas) with this law")

    def plies(self):
        """((law, zeta_bottom, zeta_top, angle [rad]), ...) through the thickness, bottom to top."""
        return ((self, -1.0, 1.0, 0.0),)

    #: total thickness of the plies (laminates), which must equal the plate's; None: any
    thickness = None

    def response(self, E):
        """Strain energy density psi [J/m^3], stress S [Pa] and tangent dS/dE [Pa] at Voigt Green
        strains E (..., 6), in the law's own axes (NumPy reference). Shapes (...), (..., 6), (..., 6, 6)."""
        D = self.stiffness()
        S = E @ D
        return 0.5 * np.einsum("...I,...I->...", E, S), S, np.broadcast_to(D, E.shape + (6,))


class Material(Law):
    """Isotropic St. Venant-Kirchhoff material: Young's modulus ``E`` [Pa], Poisson's ratio ``nu``
    [-], density ``rho`` [kg/m^3], shear correction factor ``k_s`` [-] (default 1; used by the
    plane-stress law of P48ps only, so the 3D element variants refuse a law given one)."""

    def __init__(self, E, nu, rho=0.0, k_s=None):
        self.E = _modulus("E", E, "Young's modulus")
        self.nu = _check("nu", nu, lambda v: -1.0 < v < 0.5,
                         "must lie in (-1, 0.5) for a compressible St. Venant-Kirchhoff material")
        self.rho = _density(rho)
        self.k_s, self.k_s_given = _shear_factor(k_s)

    @property
    def G(self):
        """Shear modulus E / (2 (1 + nu)). [Pa]"""
        return self.E / (2.0 * (1.0 + self.nu))

    @property
    def lame(self):
        """Lame parameters (lambda, mu). [Pa]"""
        lam = self.E * self.nu / ((1.0 + self.nu) * (1.0 - 2.0 * self.nu))
        return lam, self.G

    def stiffness(self):
        return svk_3d(self)

    def plane_stress(self):
        return Linear(plane_stress(self), self.rho, f"plane-stress form of {self!r}")

    def __repr__(self):
        return f"Material(E={self.E:g}, nu={self.nu:g}, rho={self.rho:g}, k_s={self.k_s:g})"


class Linear(Law):
    """A linear law S = D E given by its 6 x 6 Voigt matrix ``D`` in its own axes [Pa] (e.g. the
    plane-stress form of another law); ``isotropic``: D is unchanged by rotations about the normal."""

    def __init__(self, D, rho=0.0, name="Linear", isotropic=True):
        D = np.array(D, dtype=float)
        if D.shape != (6, 6) or not np.all(np.isfinite(D)):
            raise MaterialError(f"D = {D!r}: expected a finite 6 x 6 matrix in Pa")
        if np.abs(D - D.T).max() > 1e-12 * np.abs(D).max() or np.linalg.eigvalsh(D).min() <= 0:
            raise MaterialError(f"{name}: D must be symmetric positive definite")
        self.D = D
        self.rho = _density(rho)
        self.isotropic = bool(isotropic)
        self._name = name

    def stiffness(self):
        return self.D

    def plane_stress(self):
        return self

    def __repr__(self):
        return self._name


class Orthotropic(Law):
    """Orthotropic St. Venant-Kirchhoff law in its axes (1 fibre, 2 in-plane transverse, 3 normal):
    ``E`` = (E1, E2, E3) [Pa], ``nu`` = (nu12, nu13, nu23) [-] (nu_ij = -E_jj / E_ii under S_ii,
    nu_ji = nu_ij E_j / E_i), ``G`` = (G12, G13, G23) [Pa], ``rho`` [kg/m^3], ``k_s`` [-]
    (transverse shear factor of the plane-stress form of P48ps, default 1). S = D E with D the
    inverse of the compliance, which must be positive definite."""

    isotropic = False

    def __init__(self, E, nu, G, rho=0.0, k_s=None):
        self.E = _triple("E", E, lambda v: MIN_MODULUS <= v <= MAX_MODULUS,
                         f"Young's moduli (E1, E2, E3) must lie in [{MIN_MODULUS:g}, {MAX_MODULUS:g}] Pa")
        self.nu = _triple("nu", nu, lambda v: True, "Poisson's ratios (nu12, nu13, nu23)")
        self.G = _triple("G", G, lambda v: MIN_MODULUS <= v <= MAX_MODULUS,
                         f"shear moduli (G12, G13, G23) must lie in [{MIN_MODULUS:g}, {MAX_MODULUS:g}] Pa")
        self.rho = _density(rho)
        self.k_s, self.k_s_given = _shear_factor(k_s)
        (E1, E2, E3), (n12, n13, n23) = self.E, self.nu
        Cn = np.array([[1 / E1, -n12 / E1, -n13 / E1], [-n12 / E1, 1 / E2, -n23 / E2], [-n13 / E1, -n23 / E2, 1 / E3]])
        if np.linalg.eigvalsh(Cn).min() <= 0:
            raise MaterialError(
                f"nu = {self.nu} with E = {self.E}: the orthotropic compliance is not positive definite; "
                "need |nu12| < sqrt(E1/E2), |nu13| < sqrt(E1/E3), |nu23| < sqrt(E2/E3) and "
                "1 - nu12 nu21 - nu13 nu31 - nu23 nu32 - 2 nu21 nu32 nu13 > 0")
        self._compliance = np.zeros((6, 6))
        self._compliance[:3, :3] = Cn
        G12, G13, G23 = self.G
        self._compliance[[3, 4, 5], [3, 4, 5]] = 1 / G23, 1 / G13, 1 / G12  # Voigt yz, xz, xy

    def compliance(self):
        """The 6 x 6 Voigt compliance, E = compliance S (engineering shears). [1/Pa]"""
        return self._compliance.copy()

    def stiffness(self):
        return np.linalg.inv(self._compliance)

    def plane_stress(self):
        """In-plane reduced stiffness Q = (in-plane block of the compliance)^-1 (S_zz = 0),
        transverse shears k_s G13, k_s G23, and a decoupled thickness stiffness E3."""
        ip = [0, 1, 5]
        D = np.zeros((6, 6))
        D[np.ix_(ip, ip)] = np.linalg.inv(self._compliance[np.ix_(ip, ip)])
        D[2, 2] = self.E[2]
        D[3, 3] = self.k_s * self.G[2]
        D[4, 4] = self.k_s * self.G[1]
        return Linear(D, self.rho, f"plane-stress form of {self!r}", isotropic=False)

    def __repr__(self):
        return f"Orthotropic(E={_g(self.E)}, nu={_g(self.nu)}, G={_g(self.G)}, rho={self.rho:g})"


class Ply:
    """One ply of a laminate: a law (``Material``, ``Orthotropic``, a hyperelastic law),
    its ``thickness`` [m] > 0 and ``angle_deg``, the angle of its axis 1 from the element's
    reference r_x direction projected on the mid-surface, about the normal [deg], |angle| <= 360."""

    def __init__(self, material, thickness, angle_deg=0.0):
        if not isinstance(material, Law) or isinstance(material, Laminate):
            raise MaterialError(f"Ply: material = {material!r}: expected a material law (not a laminate)")
        self.material = material
        self.thickness = _check("ply thickness", thickness, lambda v: v > 0, "must be > 0 (m)")
        self.angle_deg = _check("ply angle_deg", angle_deg, lambda v: abs(v) <= MAX_ANGLE_DEG,
                                f"must lie in [-{MAX_ANGLE_DEG:g}, {MAX_ANGLE_DEG:g}] (the ply angle in degrees)")

    def __repr__(self):
        return f"Ply({self.material!r}, {self.thickness:g}, {self.angle_deg:g})"


class Laminate(Law):
    """Plies bottom (zeta = -1) to top (zeta = +1); their thicknesses must add up to the plate
    thickness. The element set integrates n_zeta Gauss points inside each ply; ``rho`` is the
    thickness-weighted mean density (the mass matrix uses each ply's own)."""

    def __init__(self, plies):
        given = plies
        try:
            plies = list(plies) if not isinstance(plies, (Ply, str, bytes)) else [plies]
        except TypeError:
            raise MaterialError(f"Laminate: plies = {given!r}: expected a list of ancf.Ply") from None
        if not plies or not all(isinstance(p, Ply) for p in plies):
            raise MaterialError(f"Laminate: expected a list of ancf.Ply, got {plies!r}")
        self.layers = plies
        t = np.array([p.thickness for p in plies])
        self.thickness = float(t.sum())
        self.breaks = np.concatenate([[-1.0], -1.0 + 2.0 * np.cumsum(t) / self.thickness])
        self.breaks[-1] = 1.0
        self.rho = float(np.dot(t, [p.material.rho for p in plies]) / self.thickness)
        self.isotropic = False

    @property
    def code(self):
        raise MaterialError("a Laminate is evaluated ply by ply (Laminate.plies())")

    def stiffness(self):
        raise MaterialError("a Laminate has one stiffness per ply (Laminate.plies())")

    def plies(self):
        return tuple((p.material, float(self.breaks[i]), float(self.breaks[i + 1]), math.radians(p.angle_deg))
                     for i, p in enumerate(self.layers))

    def plane_stress(self):
        return Laminate([Ply(p.material.plane_stress(), p.thickness, p.angle_deg) for p in self.layers])

    def abd(self):
        """Classical lamination theory: the 3 x 3 matrices A [N/m], B [N], D [N m] with
        [N; M] = [[A, B], [B, D]] [eps0; kappa] (in-plane Voigt xx, yy, xy; z from the mid-plane;
        E(z) = eps0 + z kappa), from each ply's reduced stiffness Q (plane stress, S_zz = 0)
        turned by its angle about the normal (angles from the x axis)."""
        ip = [0, 1, 5]
        A, B, D = np.zeros((3, 3)), np.zeros((3, 3)), np.zeros((3, 3))
        z = 0.5 * self.thickness * self.breaks
        for p, z0, z1 in zip(self.layers, z[:-1], z[1:]):
            Cs = np.linalg.inv(p.material.stiffness())
            Q = np.zeros((6, 6))
            Q[np.ix_(ip, ip)] = np.linalg.inv(Cs[np.ix_(ip, ip)])
            Q = rotate_about_normal(Q, math.radians(p.angle_deg))[np.ix_(ip, ip)]
            A += Q * (z1 - z0)
            B += Q * (z1 ** 2 - z0 ** 2) / 2
            D += Q * (z1 ** 3 - z0 ** 3) / 3
        return A, B, D

    def __repr__(self):
        return f"Laminate({len(self.layers)} plies, {self.thickness:g} thick)"


class NeoHookean(Law):
    """Compressible Neo-Hooke law psi = mu/2 (I1 - 3) - mu ln J + lambda/2 (ln J)^2 with the Lame
    parameters of ``E`` [Pa] > 0 and ``nu`` in (-1, 0.5) (its small-strain limit is the
    St. Venant-Kirchhoff law of E, nu), density ``rho`` [kg/m^3]."""

    code = NEO_HOOKE

    def __init__(self, E, nu, rho=0.0, k_s=None):
        _not_taken("NeoHookean", k_s)
        self.E = _modulus("E", E, "Young's modulus")
        self.nu = _check("nu", nu, lambda v: -1.0 < v < 0.5, "must lie in (-1, 0.5) for a compressible law")
        self.rho = _density(rho)
        self.mu = self.E / (2.0 * (1.0 + self.nu))
        self.lam = self.E * self.nu / ((1.0 + self.nu) * (1.0 - 2.0 * self.nu))

    def parameters(self):
        return np.array([self.mu, self.lam, 0.0, 0.0])

    def stiffness(self):
        return _isotropic(self.lam, self.mu)

    def response(self, E):
        return hyperelastic_response(self.code, np.broadcast_to(self.parameters(), E.shape[:-1] + (4,)), E)

    def __repr__(self):
        return f"NeoHookean(E={self.E:g}, nu={self.nu:g}, rho={self.rho:g})"


class MooneyRivlin(Law):
    """Compressible Mooney-Rivlin law psi = c10 (I1bar - 3) + c01 (I2bar - 3) + kappa/2 (J - 1)^2
    with the isochoric invariants I1bar = J^-2/3 I1, I2bar = J^-4/3 I2: ``c10``, ``c01`` >= 0 [Pa]
    with c10 + c01 > 0 (small-strain shear modulus mu = 2 (c10 + c01)), bulk modulus ``kappa`` > 0
    [Pa], density ``rho`` [kg/m^3]."""

    code = MOONEY_RIVLIN

    def __init__(self, c10, c01, kappa, rho=0.0, k_s=None):
        _not_taken("MooneyRivlin", k_s)
        self.c10 = _modulus("c10", c10, strict=False)
        self.c01 = _modulus("c01", c01, strict=False)
        if self.c10 + self.c01 < MIN_MODULUS:
            raise MaterialError(f"c10 + c01 = {self.c10 + self.c01!r}: must be >= {MIN_MODULUS:g} Pa (shear modulus "
                                "mu = 2 (c10 + c01))")
        self.kappa = _modulus("kappa", kappa, "bulk modulus")
        self.rho = _density(rho)

    def parameters(self):
        return np.array([self.c10, self.c01, self.kappa, 0.0])

    def stiffness(self):
        mu = 2.0 * (self.c10 + self.c01)
        return _isotropic(self.kappa - 2.0 * mu / 3.0, mu)

    def response(self, E):
        return hyperelastic_response(self.code, np.broadcast_to(self.parameters(), E.shape[:-1] + (4,)), E)

    def __repr__(self):
        return f"MooneyRivlin(c10={self.c10:g}, c01={self.c01:g}, kappa={self.kappa:g}, rho={self.rho:g})"


def _isotropic(lam, mu):
    D = np.zeros((6, 6))
    D[:3, :3] = lam
    D[[0, 1, 2], [0, 1, 2]] += 2 * mu
    D[[3, 4, 5], [3, 4, 5]] = mu
    return D


def _g(t):
    return "(" + ", ".join(f"{v:g}" for v in t) + ")"


def _triple(name, value, ok, why):
    try:
        vals = [float(v) for v in value]
    except (TypeError, ValueError):
        raise MaterialError(f"{name} = {value!r}: expected three numbers; {why}") from None
    if len(vals) != 3:
        raise MaterialError(f"{name} = {value!r}: expected three numbers; {why}")
    for v in vals:
        if math.isnan(v) or math.isinf(v) or not ok(v):
            raise MaterialError(f"{name} = {value!r}: {why}")
    return tuple(vals)


# -- hyperelastic laws from the right Cauchy-Green tensor C = 2 E + I (NumPy reference) --------------
def _x_minus_log1p(x):
    """x - log(1 + x) without cancellation (series below |x| = 1e-3)."""
    x = np.asarray(x, dtype=float)
    small = np.abs(x) < 1e-3
    xs = np.where(small, x, 0.0)
    series = xs * xs * (0.5 - xs * (1 / 3 - xs * (0.25 - xs * (0.2 - xs / 6))))
    return np.where(small, series, x - np.log1p(np.where(small, 0.0, x)))


def _expm1_minus_x(x):
    """exp(x) - 1 - x without cancellation (series below |x| = 1e-3)."""
    x = np.asarray(x, dtype=float)
    small = np.abs(x) < 1e-3
    xs = np.where(small, x, 0.0)
    series = xs * xs * (0.5 + xs * (1 / 6 + xs * (1 / 24 + xs * (1 / 120 + xs / 720))))
    return np.where(small, series, np.expm1(x) - x)


def hyperelastic_response(code, p, E):
    """psi [J/m^3], S (..., 6) [Pa] and dS/dE (..., 6, 6) [Pa] of law ``code`` with parameters
    p (..., 4) at Voigt Green strains E (..., 6) (docs/materials.md):

    S = 2 W1 I + 2 W2 (I1 I - C) + J W_J C^-1 and
    dS/dE = 4 W2 (I (x) I - II) + 2 J W1J (I (x) C^-1 + C^-1 (x) I) + 2 J W2J (B (x) C^-1 +
    C^-1 (x) B) + (J^2 W_JJ + J W_J) C^-1 (x) C^-1 - 2 J W_J II_C^-1,
    B = I1 I - C, with the derivatives W_i of psi(I1, I2, J). The stress is written without the
    cancellation of C - I (small strains keep full precision)."""
    from .kinematics import VOIGT
    E = np.asarray(E, dtype=float)
    Et = np.empty(E.shape[:-1] + (3, 3))
    for I, (i, j) in enumerate(VOIGT):
        Et[..., i, j] = Et[..., j, i] = E[..., I] * (1.0 if i == j else 0.5)
    eye = np.eye(3)
    trE = np.trace(Et, axis1=-2, axis2=-1)
    E2 = Et @ Et
    I2E = 0.5 * (trE ** 2 - np.trace(E2, axis1=-2, axis2=-1))
    I3E = np.linalg.det(Et)
    delta = 2 * trE + 4 * I2E + 8 * I3E  # det C - 1
    with np.errstate(invalid="ignore", divide="ignore"):
        lnJ = 0.5 * np.log1p(delta)
    J = np.exp(lnJ)
    t = 0.5 * _x_minus_log1p(delta) - 2 * I2E - 4 * I3E  # tr E - ln J
    C = eye + 2 * Et
    Ci = np.linalg.inv(C)
    I1 = 3 + 2 * trE
    I2 = 3 + 4 * trE + 4 * I2E
    dev = Et - trE[..., None, None] / 3 * eye
    p = np.asarray(p, dtype=float)
    if code == NEO_HOOKE:
        mu, lam = p[..., 0], p[..., 1]
        psi = mu * t + 0.5 * lam * lnJ ** 2
        St = Ci @ (2 * mu[..., None, None] * Et + (lam * lnJ)[..., None, None] * eye)
        W2 = W1J = W2J = np.zeros_like(J)
        JWJ = lam * lnJ - mu
        J2WJJ = mu + lam * (1 - lnJ)
    elif code == MOONEY_RIVLIN:
        c10, c01, kap = p[..., 0], p[..., 1], p[..., 2]
        b = -2.0 / 3.0 * lnJ
        Jm23, Jm43 = np.exp(b), np.exp(2 * b)
        I1bar_3 = 3 * _expm1_minus_x(b) + 2 * trE * np.expm1(b) + 2 * t
        I2bar_3 = 3 * _expm1_minus_x(2 * b) + 4 * t + 4 * trE * np.expm1(2 * b) + 4 * I2E * Jm43
        Jm1 = np.expm1(lnJ)
        psi = c10 * I1bar_3 + c01 * I2bar_3 + 0.5 * kap * Jm1 ** 2
        A = trE[..., None, None] * Et - E2 - (2.0 / 3.0) * I2E[..., None, None] * eye
        St = Ci @ (4 * (c10 * Jm23)[..., None, None] * dev + (2 * c01 * Jm43)[..., None, None] * (2 * dev + 4 * A)
                   + (kap * J * Jm1)[..., None, None] * eye)
        W2 = c01 * Jm43
        W1J = -2.0 / 3.0 * c10 * Jm23  # J dW1/dJ
        W2J = -4.0 / 3.0 * c01 * Jm43  # J dW2/dJ
        JWJ = -2.0 / 3.0 * c10 * Jm23 * I1 - 4.0 / 3.0 * c01 * Jm43 * I2 + kap * J * Jm1
        J2WJJ = 10.0 / 9.0 * c10 * Jm23 * I1 + 28.0 / 9.0 * c01 * Jm43 * I2 + kap * J * J
    else:
        raise MaterialError(f"law code {code}: not a hyperelastic law")
    S = np.stack([St[..., i, j] for i, j in VOIGT], axis=-1)
    i, j = np.array(VOIGT).T
    a, b_ = i[:, None], j[:, None]
    c, d = i[None, :], j[None, :]
    Bt = I1[..., None, None] * eye - C
    vC, vB, vI = Ci[..., i, j], Bt[..., i, j], eye[i, j]
    II = 0.5 * (eye[a, c] * eye[b_, d] + eye[a, d] * eye[b_, c])
    IIC = 0.5 * (Ci[..., a, c] * Ci[..., b_, d] + Ci[..., a, d] * Ci[..., b_, c])
    outer = lambda x, y: x[..., :, None] * y[..., None, :]  # noqa: E731
    T = (4 * W2[..., None, None] * (outer(np.broadcast_to(vI, vC.shape), np.broadcast_to(vI, vC.shape)) - II)
         + 2 * W1J[..., None, None] * (outer(np.broadcast_to(vI, vC.shape), vC) + outer(vC, np.broadcast_to(vI, vC.shape)))
         + 2 * W2J[..., None, None] * (outer(vB, vC) + outer(vC, vB))
         + (J2WJJ + JWJ)[..., None, None] * outer(vC, vC) - 2 * JWJ[..., None, None] * IIC)
    return psi, S, T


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


_PAIR = np.array([[0, 5, 4], [5, 1, 3], [4, 3, 2]])  # Voigt index of the tensor pair (i, j)


def rotate_about_normal(D, angle):
    """D of a law whose axis 1 makes ``angle`` [rad] (array (...)) with the local x axis, expressed
    in the local frame: C'_abcd = Q_ai Q_bj Q_ck Q_dl C_ijkl with Q = R_z(angle) (the law's axes
    in local components). Shape: (6, 6) -> (..., 6, 6)."""
    angle = np.asarray(angle, dtype=float)
    c, s = np.cos(angle), np.sin(angle)
    Q = np.zeros(angle.shape + (3, 3))
    Q[..., 0, 0], Q[..., 0, 1], Q[..., 1, 0], Q[..., 1, 1], Q[..., 2, 2] = c, -s, s, c, 1.0
    C4 = np.asarray(D, dtype=float)[_PAIR[:, :, None, None], _PAIR[None, None]]  # (3, 3, 3, 3)
    C4 = np.einsum("...ai,...bj,...ck,...dl,ijkl->...abcd", Q, Q, Q, Q, C4, optimize=True)
    from .kinematics import VOIGT
    i, j = np.array(VOIGT).T
    return C4[..., i[:, None], j[:, None], i[None, :], j[None, :]]


# -- laws of the elements of a mesh ------------------------------------------------------------
class Regions:
    """Materials by region: ``Regions((predicate, law), ..., default=law)``. Each element takes
    the law of the first predicate(x, y, z) true at its reference centre (vectorised over the
    elements, as ``Mesh.nodes_where``), else ``default``; a region that gives no element its
    law is an error."""

    def __init__(self, *pairs, default=None):
        for p in pairs:
            if not (isinstance(p, tuple) and len(p) == 2 and callable(p[0]) and isinstance(p[1], Law)):
                raise MaterialError(f"Regions: expected (predicate, law) pairs, got {p!r}")
        if default is not None and not isinstance(default, Law):
            raise MaterialError(f"Regions: default = {default!r} is not a material law")
        self.pairs, self.default = pairs, default


class MaterialMap:
    """The law of every element: ``laws`` (distinct laws) and ``index`` (n_elements,) into them."""

    def __init__(self, laws, index):
        self.laws = list(laws)
        self.index = np.asarray(index, dtype=np.int64)

    @classmethod
    def of(cls, material, mesh):
        """From one law, a sequence of one law per element, a :class:`Regions`, or a MaterialMap."""
        ne = mesh.n_elements
        if isinstance(material, MaterialMap):
            if len(material.index) != ne:
                raise MaterialError(f"materials: given for {len(material.index)} elements, the mesh has {ne}")
            return material
        if isinstance(material, Law):
            return cls([material], np.zeros(ne, dtype=np.int64))
        if isinstance(material, Regions):
            centre = mesh.nodes[mesh.elements].mean(axis=1)
            idx = np.full(ne, -1, dtype=np.int64)
            laws = []
            for i, (pred, law) in enumerate(material.pairs):
                match = np.broadcast_to(np.asarray(pred(*centre.T), dtype=bool), (ne,))
                hit = match & (idx < 0)
                if not hit.any():
                    raise MaterialError(f"Regions: region {i} ({law!r}) matches no element"
                                        + (" that an earlier region has not taken" if match.any() else "")
                                        + " (predicates are tested at the element centres); check its predicate")
                idx[hit] = len(laws)
                laws.append(law)
            if material.default is not None:
                idx[idx < 0] = len(laws)
                laws.append(material.default)
            if np.any(idx < 0):
                raise MaterialError(f"Regions: element(s) {np.flatnonzero(idx < 0)[:5].tolist()} match no predicate; "
                                    "give default=law")
            return cls(laws, idx)
        try:
            if isinstance(material, (str, bytes)):
                raise TypeError
            seq = list(material)
        except TypeError:
            raise MaterialError(f"material = {material!r}: expected a material law (ancf.Material, ...), "
                                "one law per element, or ancf.Regions") from None
        if len(seq) != ne or not all(isinstance(m, Law) for m in seq):
            raise MaterialError(f"materials: expected {ne} material laws (one per element), got {len(seq)} items "
                                f"({', '.join(sorted({type(m).__name__ for m in seq}))})")
        laws, index = [], []
        for m in seq:
            k = next((i for i, x in enumerate(laws) if x is m), None)
            if k is None:
                k = len(laws)
                laws.append(m)
            index.append(k)
        return cls(laws, index)

    def subset(self, idx):
        return MaterialMap(self.laws, self.index[idx])

    @property
    def uniform(self):
        return len(np.unique(self.index)) == 1

    @property
    def rho(self):
        """The smallest density of the laws used [kg/m^3] (> 0: every element has mass)."""
        return min(self.laws[k].rho for k in np.unique(self.index))

    def __repr__(self):
        return f"MaterialMap({len(self.index)} elements, {len(self.laws)} laws)"


# -- laws from case-file tables ---------------------------------------------------------------------
LAWS = ("svk", "orthotropic", "neo-hooke", "mooney-rivlin", "laminate")


def law_from_table(t, named=None, where="[material]", _seen=()):
    """The law of a case-file material table (keys as in docs/case-reference.md): ``law`` =
    "svk" (E, nu, rho, k_s), "orthotropic" (E, nu, G as three numbers each, rho, k_s),
    "neo-hooke" (E, nu, rho), "mooney-rivlin" (c10, c01, kappa, rho) or "laminate" (plies:
    tables with ``material``, a name of ``named``, ``thickness`` [m] and ``angle`` [deg]).
    ``named``: name -> table of the [materials.NAME] tables. Raises MaterialError naming the key."""
    named = named or {}
    law = t.get("law") or "svk"

    def need(*keys):
        for k in keys:
            if t.get(k) is None:
                raise MaterialError(f"{where}: law = {law!r} needs key {k!r}")
        return [t[k] for k in keys]

    def scalar(k):
        if isinstance(t.get(k), list):
            raise MaterialError(f"{where} {k} = {t[k]!r}: law = {law!r} takes one number")
        return t[k]
    rho = 0.0 if t.get("rho") is None else t["rho"]
    k_s = t.get("k_s")
    if law == "svk":
        need("E", "nu")
        return Material(scalar("E"), scalar("nu"), rho, k_s)
    if law == "orthotropic":
        E, nu, G = need("E", "nu", "G")
        return Orthotropic(E, nu, G, rho, k_s)
    if law == "neo-hooke":
        need("E", "nu")
        return NeoHookean(scalar("E"), scalar("nu"), rho)
    if law == "mooney-rivlin":
        return MooneyRivlin(*need("c10", "c01", "kappa"), rho)
    if law == "laminate":
        if t.get("rho") is not None:
            raise MaterialError(f"{where} rho: a laminate takes the densities of its plies' materials")
        plies = []
        for i, p in enumerate(need("plies")[0]):
            w = f"{where} plies[{i}]"
            if not isinstance(p, dict) or set(p) - {"material", "thickness", "angle"} or "material" not in p \
                    or "thickness" not in p:
                raise MaterialError(f"{w} = {p!r}: expected {{material = NAME, thickness = ..., angle = ...}}")
            name = p["material"]
            if name not in named:
                raise MaterialError(f"{w} material = {name!r}: no [materials.{name}] table "
                                    f"(defined: {', '.join(sorted(named)) or 'none'})")
            if name in _seen:
                raise MaterialError(f"{w} material = {name!r}: a laminate cannot contain itself")
            ply_law = law_from_table(named[name], named, f"[materials.{name}]", _seen + (name,))
            plies.append(Ply(ply_law, p["thickness"], p.get("angle", 0.0)))
        return Laminate(plies)
    raise MaterialError(f"{where} law = {law!r}: expected one of {', '.join(LAWS)}")
