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
    [-], density ``rho`` [kg/m^3], shear correction factor ``k_s`` [-] (plane-stress law only)."""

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
        self.rho = _check("rho", rho, lambda v: v >= 0, "must be >= 0 (density in kg/m^3)")
        self.isotropic = bool(isotropic)
        self._name = name

    def stiffness(self):
        return self.D

    def plane_stress(self):
        return self

    def __repr__(self):
        return self._name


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
    elements, as ``Mesh.nodes_where``), else ``default``."""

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
            for pred, law in material.pairs:
                hit = np.asarray(pred(*centre.T), dtype=bool) & (idx < 0)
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
