"""Assumed transverse shear (ANS) and enhanced assumed thickness strain (EAS) variants.

``P48ans``: P48 with the covariant transverse shear strains E_xi-zeta, E_eta-zeta replaced by
an assumed field: along each edge direction the exact covariant shear is tied at the two nodes
and the edge midpoint (quadratic along the edge), and interpolated linearly across, e.g.
E_xz(xi, eta) = sum_i sum_j L_i(xi) (1 -+ eta)/2 E_xz(xi_i, -+1). The tying uses the same Green
strain as P48 (large deformation), and the covariant components are transformed to the local
frame at each quadrature point, as MITC elements do; the Green shear is kept beside the tied one
with the weight s = H / sqrt(H^2 + l^2) (:func:`~ancf.elements.director.shear_stabilization`),
which keeps elements much wider than long stable under bending. It is free of shear locking (the
deflection of a thin plate does not depend on H/L) and has no spurious zero-energy modes.

``P48ans-eas``: the Green strain with the director-consistent thickness kinematics of
:mod:`ancf.elements.director` (thickness strain tied at the nodes, bending at the nodal fibre
length, mid-surface shear tied as in P48ans), plus an enhanced thickness strain E_zz + zeta (a1 + a2 xi + a3 eta +
a4 xi eta) whose four internal parameters are condensed per element (Buechter, Ramm & Roehl
1994) by the integration stage: in one step for a linear law, by a local Newton iteration for
the others, so the element stays a pure function F_e(e). The linear-in-thickness E_zz removes
Poisson thickness locking while keeping full 3D elasticity.

Both are strain treatments (:mod:`ancf.elements.strains`): P48ans = Green strain + assumed
shear, P48ans-eas = Green strain + director kinematics + enhanced thickness strain; any material
law combines with them.
"""
import numpy as np

from .. import kinematics as kin
from ..basis import Tables, det3, inv3
from .base import ElementVariant
from .director import _TIE_ALONG, DirectorKinematics, shear_stabilization
from .director import lagrange as _lagrange
from .strains import NO_STAGE, GreenStrain, StrainPart, StrainTreatment

_TIE_ACROSS = (-1.0, 1.0)  # the two edges


class _TyingData:
    """Tying points per thickness level and interpolation weights to the quadrature points."""

    def __init__(self, mesh, tables):
        pts = tables.points
        levels = np.unique(np.round(pts[:, 2], 14))
        tie, owner = [], []
        for comp in (0, 1):  # 0: E_xi-zeta (along xi), 1: E_eta-zeta (along eta)
            for z in levels:
                for c in _TIE_ACROSS:
                    for a in _TIE_ALONG:
                        p = (a, c, z) if comp == 0 else (c, a, z)
                        tie.append(p)
                        owner.append(comp)
        self.points = np.array(tie)
        self.comp = np.array(owner)
        self.tables = Tables(mesh, points=self.points)
        nq, nt = len(pts), len(tie)
        N = np.zeros((2, nq, nt))
        for t, (p, comp) in enumerate(zip(self.points, self.comp)):
            along, across = (pts[:, 0], pts[:, 1]) if comp == 0 else (pts[:, 1], pts[:, 0])
            ta, tc = (p[0], p[1]) if comp == 0 else (p[1], p[0])
            same_level = np.isclose(pts[:, 2], p[2])
            wa = _lagrange(_TIE_ALONG, along)[:, _TIE_ALONG.index(ta)]
            wc = 0.5 * (1 + tc * across)
            N[comp, :, t] = wa * wc * same_level
        self.N = N  # (2, q, t)
        # T = (d rbar/d xi)^-1 R maps local Cartesian to covariant components: E_loc = T^T E_cov T
        self.T = inv3(tables.J0, det3(tables.J0)) @ tables.R


def _shear_cov(dS, J0, u_el):
    """Covariant transverse shears E_a-zeta (a = xi, eta) without cancellation, their variations
    and the parametric derivatives involved.

    Shape: values (e, p, 2), variations (e, p, 2, 16, 3)."""
    h = np.einsum("ekc,epka->epca", u_el, dS)  # displacement part of g_a
    g = J0 + h
    val = np.empty(h.shape[:2] + (2,))
    var = np.empty(h.shape[:2] + (2,) + u_el.shape[1:])
    for a in (0, 1):
        val[..., a] = 0.5 * (np.einsum("epc,epc->ep", J0[..., a], h[..., 2]) + np.einsum("epc,epc->ep", h[..., a], J0[..., 2])
                             + np.einsum("epc,epc->ep", h[..., a], h[..., 2]))
        var[:, :, a] = 0.5 * (dS[:, :, :, a, None] * g[:, :, None, :, 2] + dS[:, :, :, 2, None] * g[:, :, None, :, a])
    return val, var


def _coefficients(T):
    """Voigt coefficients c[a] (e, q, 6) of the covariant shear E_a-zeta in the local strain:
    E_loc = T^T E_cov T, so a change delta of E_a-zeta adds c[a] delta (Voigt)."""
    c = np.empty((2,) + T.shape[:2] + (6,))
    for a in (0, 1):
        for I, (i, j) in enumerate(kin.VOIGT):
            v = T[:, :, a, i] * T[:, :, 2, j] + T[:, :, 2, i] * T[:, :, a, j]
            c[a, :, :, I] = v if i == j else 2.0 * v
    return c


class AssumedShear(StrainPart):
    """Replaces the covariant transverse shears of the strain formed so far by the tied field:
    E += c[a] (sum_t N[a, q, t] E_a-zeta(tying point t) - E_a-zeta(q)), a = xi, eta."""

    def prepare(self, mesh, tables):
        data = _TyingData(mesh, tables)
        c = np.moveaxis(_coefficients(data.T), 0, 1)  # (e, 2, q, 6)
        c = c * (1.0 - shear_stabilization(tables.J0))[:, None, None, None]
        data.c = np.ascontiguousarray(c)
        return data

    def strain(self, tables, d, u, E, dE):
        vq, dq = _shear_cov(tables.dS, tables.J0, u)
        vt, dt = _shear_cov(d.tables.dS, d.tables.J0, u)
        for a in (0, 1):
            c = d.c[:, a]
            delta = np.einsum("qt,et->eq", d.N[a], vt[..., a]) - vq[..., a]
            ddelta = np.einsum("qt,etkc->eqkc", d.N[a], dt[:, :, a]) - dq[:, :, a]
            E += c * delta[..., None]  # the treatment owns E and dE: parts correct them in place
            dE += c[..., None, None] * ddelta[:, :, None]
        return E, dE

    def increment(self, tables, d, u, phis, out):
        """c[a] (N d(assumed) - d(actual)) of the covariant shears along every phi, where
        d E_a-zeta = (dg_a . g_zeta + g_a . dg_zeta) / 2, without the full variation dE/de."""
        frames = [(t.dS, t.J0 + kin.deformation_gradient(t.dS, u)) for t in (tables, d.tables)]
        for p, phi in enumerate(phis):
            dv = []  # d E_a-zeta at the quadrature and at the tying points, (e, points, 2)
            for dS, g in frames:
                dg = kin.deformation_gradient(dS, phi)
                dv.append(np.stack([0.5 * (np.einsum("epc,epc->ep", dg[..., a], g[..., 2])
                                           + np.einsum("epc,epc->ep", g[..., a], dg[..., 2])) for a in (0, 1)], -1))
            for a in (0, 1):
                delta = np.einsum("qt,et->eq", d.N[a], dv[1][..., a]) - dv[0][..., a]
                out[p] += d.c[:, a] * delta[..., None]
        return out

    def geometric(self, tables, d, u, S_w):
        K = np.zeros((len(S_w), 16, 16))
        dS, dSt = tables.dS, d.tables.dS
        for a in (0, 1):
            s_a = np.einsum("eqI,eqI->eq", S_w, d.c[:, a])  # stress conjugate to E_a-zeta (weighted)
            Wt = np.einsum("qt,eq->et", d.N[a], s_a)
            K += 0.5 * (np.einsum("et,etk,etm->ekm", Wt, dSt[..., a], dSt[..., 2])
                        + np.einsum("et,etk,etm->ekm", Wt, dSt[..., 2], dSt[..., a]))
            K -= 0.5 * (np.einsum("eq,eqk,eqm->ekm", s_a, dS[..., a], dS[..., 2])
                        + np.einsum("eq,eqk,eqm->ekm", s_a, dS[..., 2], dS[..., a]))
        return K

    @staticmethod
    def compiled(tables, d):
        from ..kernels.assumed_numba import AssumedShearStage
        tt = d.tables
        return AssumedShearStage(np.ascontiguousarray(tables.dS), np.ascontiguousarray(tables.J0),
                                 np.ascontiguousarray(tt.dS), np.ascontiguousarray(tt.J0),
                                 np.ascontiguousarray(d.N), d.c)


class EnhancedThickness(StrainPart):
    """Enhanced thickness strain E_zz + zeta (a1 + a2 xi + a3 eta + a4 xi eta): four modes with
    zero mean through the thickness (the patch tests still pass), condensed per element."""

    def enhanced_modes(self, points):
        p = np.asarray(points, dtype=float)
        G = np.zeros((len(p), 6, 4))
        G[:, 2] = p[:, 2, None] * np.stack([np.ones(len(p)), p[:, 0], p[:, 1], p[:, 0] * p[:, 1]], axis=1)
        return G

    @staticmethod
    def compiled(tables, data):
        return NO_STAGE


class P48ans(ElementVariant):
    name = "P48ans"
    description = "P48 with assumed covariant transverse shear (edge tying at nodes and midpoints)"
    strain = StrainTreatment(GreenStrain(), AssumedShear())
    kernel = "compiled"


class P48ansEAS(ElementVariant):
    name = "P48ans-eas"
    description = ("director-consistent thickness kinematics (E_zz tied at the nodes, bending at the nodal fibre "
                   "length, tied mid-surface shear) + enhanced linear-in-thickness E_zz: no shear, thickness or "
                   "curvature-thickness locking")
    strain = StrainTreatment(GreenStrain(), DirectorKinematics(), EnhancedThickness())
    kernel = "compiled"
