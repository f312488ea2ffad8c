"""Assumed transverse shear (ANS) and enhanced assumed thickness strain (EAS) variants.

``P48ans``: P48 with the covariant transverse shear strains E_xi-zeta, E_eta-zeta replaced by
an assumed field: along each edge direction the exact covariant shear is tied at the two nodes
and the edge midpoint (quadratic along the edge), and interpolated linearly across, e.g.
E_xz(xi, eta) = sum_i sum_j L_i(xi) (1 -+ eta)/2 E_xz(xi_i, -+1). The tying uses the same Green
strain as P48 (large deformation), and the covariant components are transformed to the local
frame at each quadrature point, as MITC elements do. It is free of shear locking (the deflection
of a thin plate does not depend on H/L) and has no spurious zero-energy modes.

``P48ans-eas``: P48ans plus an enhanced thickness strain E_zz + zeta (a1 + a2 xi + a3 eta +
a4 xi eta) whose four internal parameters are condensed exactly per element (Buechter, Ramm &
Roehl 1994): with St. Venant-Kirchhoff the energy is quadratic in them, so they are eliminated
in closed form for every configuration and the element stays a pure function F_e(e). The
linear-in-thickness E_zz removes Poisson thickness locking while keeping full 3D elasticity.
"""
import numpy as np

from .. import kinematics as kin
from ..basis import Tables, det3, inv3
from ..materials import svk_3d
from .base import ElementVariant, green_strain_increments

_TIE_ALONG = (-1.0, 0.0, 1.0)  # nodes and edge midpoint along the edge direction
_TIE_ACROSS = (-1.0, 1.0)  # the two edges


def _lagrange(nodes, x):
    L = np.ones(np.shape(x) + (len(nodes),))
    for i, a in enumerate(nodes):
        for j, b in enumerate(nodes):
            if i != j:
                L[..., i] *= (x - b) / (a - b)
    return L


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


class P48ans(ElementVariant):
    name = "P48ans"
    description = "P48 with assumed covariant transverse shear (edge tying at nodes and midpoints)"

    def constitutive(self, material):
        return svk_3d(material)

    def prepare(self, mesh, tables):
        data = _TyingData(mesh, tables)
        data.c = np.ascontiguousarray(np.moveaxis(self._coefficients(data.T), 0, 1))  # (e, 2, q, 6)
        return data

    _eas = False

    def _G(self, tables):
        return np.zeros((len(tables.points), 1))

    def kernel_name(self, tables=None, D=None):
        from ..kernels import assumed_response
        return "numba" if assumed_response is not None else "numpy"

    def response(self, tables, e_el, D, tangent=True, data=None):
        """The fused compiled kernel when numba is installed, else the NumPy path."""
        from ..kernels import assumed_response
        if assumed_response is not None and data is not None and hasattr(data, "c"):
            return assumed_response(tables, data, data.c, e_el, D, self._G(tables), self._eas, tangent)
        return self.response_numpy(tables, e_el, D, tangent, data)

    @staticmethod
    def _coefficients(T):
        """Voigt coefficients c[a] (e, q, 6) of the covariant shear E_a-zeta in the local strain:
        E_loc = T^T E_cov T, so a change delta of E_a-zeta adds c[a] delta (Voigt)."""
        c = np.empty((2,) + T.shape[:2] + (6,))
        for a in (0, 1):
            for I, (i, j) in enumerate(kin.VOIGT):
                v = T[:, :, a, i] * T[:, :, 2, j] + T[:, :, 2, i] * T[:, :, a, j]
                c[a, :, :, I] = v if i == j else 2.0 * v
        return c

    def strain(self, tables, e_el, data=None):
        """Green strain of P48 plus c[a] (assumed - actual covariant shear E_a-zeta): only the
        transverse shears change; the rest is the P48 strain."""
        d = data
        u = e_el - tables.e0_el
        H = kin.deformation_gradient(tables.B, u)
        F = tables.R0 + H
        E = kin.green_strain_from_displacement(tables.R0, H)
        dE = kin.green_strain_variation(tables.B, F)
        vq, dq = _shear_cov(tables.dS, tables.J0, u)
        vt, dt = _shear_cov(d.tables.dS, d.tables.J0, u)
        c = self._coefficients(d.T)
        for a in (0, 1):
            N = d.N[a]
            delta = np.einsum("qt,et->eq", N, vt[..., a]) - vq[..., a]
            ddelta = np.einsum("qt,etkc->eqkc", N, dt[:, :, a]) - dq[:, :, a]
            E += c[a] * delta[..., None]
            dE += c[a][..., None, None] * ddelta[:, :, None]
        return E, dE, F

    def strain_increment(self, tables, e_el, phi_el, data=None):
        """Linearised strain along phi (see the base class), directly: the P48 part sym(F^T dF)
        plus c[a] (N d(assumed) - d(actual)) of the covariant shears, where
        d E_a-zeta = (dg_a . g_zeta + g_a . dg_zeta) / 2, without the full variation dE/de."""
        phi_el = np.asarray(phi_el)
        many = phi_el.ndim == 4
        phis = phi_el if many else phi_el[None]
        d = data
        out = green_strain_increments(tables, e_el, phis)
        u = e_el - tables.e0_el
        c = self._coefficients(d.T)
        frames = [(t.dS, t.J0 + kin.deformation_gradient(t.dS, u)) for t in (tables, d.tables)]
        for p, phi in enumerate(phis):
            dv = []  # d E_a-zeta at the quadrature and at the tying points, (e, points, 2)
            for dS, g in frames:
                dg = kin.deformation_gradient(dS, phi)
                dv.append(np.stack([0.5 * (np.einsum("epc,epc->ep", dg[..., a], g[..., 2])
                                           + np.einsum("epc,epc->ep", g[..., a], dg[..., 2])) for a in (0, 1)], -1))
            for a in (0, 1):
                delta = np.einsum("qt,et->eq", d.N[a], dv[1][..., a]) - dv[0][..., a]
                out[p] += c[a] * delta[..., None]
        return out if many else out[0]

    def geometric(self, tables, e_el, aux, S_w, data=None):
        d = data
        K = kin.green_geometric(tables.B, S_w)
        c = self._coefficients(d.T)
        dS, dSt = tables.dS, d.tables.dS
        for a in (0, 1):
            s_a = np.einsum("eqI,eqI->eq", S_w, c[a])  # stress conjugate to E_a-zeta (weighted)
            Wt = np.einsum("qt,eq->et", d.N[a], s_a)
            K += 0.5 * (np.einsum("et,etk,etm->ekm", Wt, dSt[..., a], dSt[..., 2])
                        + np.einsum("et,etk,etm->ekm", Wt, dSt[..., 2], dSt[..., a]))
            K -= 0.5 * (np.einsum("eq,eqk,eqm->ekm", s_a, dS[..., a], dS[..., 2])
                        + np.einsum("eq,eqk,eqm->ekm", s_a, dS[..., 2], dS[..., a]))
        return K


class P48ansEAS(P48ans):
    name = "P48ans-eas"
    description = "P48ans + enhanced linear-in-thickness E_zz (4 condensed parameters): no shear or thickness locking"

    _eas = True

    def _G(self, tables):
        p = tables.points
        return p[:, 2, None] * np.stack([np.ones(len(p)), p[:, 0], p[:, 1], p[:, 0] * p[:, 1]], axis=1)  # (q, 4)

    def _condensed(self, tables, e_el, D, data):
        E, dE, aux = self.strain(tables, e_el, data)
        G = self._G(tables)  # enhanced E_zz = E_zz + G alpha
        dV = tables.dV
        Dzz = D[2, 2]
        Kaa = Dzz * np.einsum("qa,qb,eq->eab", G, G, dV)
        DE = E @ D  # (e, q, 6)
        fa = np.einsum("qa,eq,eq->ea", G, DE[..., 2], dV)
        alpha = -np.linalg.solve(Kaa, fa[..., None])[..., 0]
        Eenh = E.copy()
        Eenh[..., 2] += np.einsum("qa,ea->eq", G, alpha)
        return E, dE, aux, G, Kaa, Eenh

    def response_numpy(self, tables, e_el, D, tangent=True, data=None):
        E, dE, aux, G, Kaa, Eenh = self._condensed(tables, e_el, D, data)
        # forces and tangent with the enhanced stress D (E + G alpha); dE/de is unchanged
        f, K, W = self.integrate(tables, e_el, Eenh, dE, aux, D, tangent, data)
        if tangent:
            # static condensation of the enhanced parameters: K - K_ea K_aa^-1 K_ae
            ne, nq = E.shape[:2]
            DdE = np.einsum("eqIm,I->eqm", dE.reshape(ne, nq, 6, 48), D[:, 2])
            Kea = np.einsum("eqm,qa,eq->ema", DdE, G, tables.dV)
            K -= Kea @ np.linalg.solve(Kaa, np.swapaxes(Kea, 1, 2))
        return f, K, W

    def stresses(self, tables, e_el, D, data=None):
        _, _, _, _, _, Eenh = self._condensed(tables, e_el, D, data)
        return Eenh, Eenh @ D

    def algorithmic_forces(self, tables, ea_el, eb_el, D, data=None):
        # midpoint force (energy-consistent only to second order for the condensed element)
        e_mid = 0.5 * (ea_el + eb_el)
        return self.response(tables, e_mid, D, tangent=False, data=data)[0]
