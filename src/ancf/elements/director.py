"""Director-consistent thickness kinematics: the strain part that keeps a coarse ANCF plate exact
under large rotation (P48ans-eas).

The bilinear fibre vector g_zeta = d = sum_k dS_k,zeta e_k of the element shortens between two
nodes whose directors d_n are rotated against each other (by about 1 - cos of half the angle
between them), although no fibre is compressed. Three things in the Green strain see that
shortening; the part replaces each, in the covariant components E_ab of the parametric
directions (xi, eta, zeta), as corrections added to the strain formed so far (the Green strain):

1. thickness strain tied at the nodes (Betsch, Gruttmann & Stein 1996; Bischoff & Ramm 1997):
   E_zz = sum_n N_n(xi, eta) (|d_n|^2 - |D_n|^2) / 2, bilinear N_n; capital letters are the
   reference (e0);
2. bending with the lever arm of the nodal fibre length: the part of the in-plane strain linear
   in zeta, k_ab = sym(a_a . d_,b) (a_a = g_a at zeta = 0, d_,b = dg_b/dzeta), is scaled by
   rho = l / |d| with l^2 = sum_n N_n |d_n|^2 (and the reference by rho0 from e0):
   E_ab += zeta ((rho - 1) k_ab - (rho0 - 1) K_ab);
3. transverse shear: the mid-surface covariant shear (a_a . d - A_a . D) / 2 tied along the
   edges (nodes and mid-points along, linear across, as P48ans) plus zeta times half the
   derivative of the tied E_zz, the term the Green strain has as zeta (d_,a . d - D_,a . D) / 2
   = zeta d(|d|^2 - |D|^2)/4 / d a; the Green shear is kept beside it with the small weight
   of :func:`shear_stabilization` (H / l), which keeps wide elements stable.

For a flat reference the stiffness at e0 equals the one without the part (items 1 and 3 change
only terms that vanish there, item 2 scales by 1 at e0); the strain energy of a pure bending
state is exact to O(angle^4) per element instead of O(angle^2). Items 1 and 3 are quadratic in
e; item 2 is not, and its second variation has, besides terms of the form K16 (x) I_3, a full
48 x 48 part (:meth:`geometric_full`).

Shapes: in-plane points p of the quadrature rule (np), nodes n (4), shear tying points t (12);
u = e_el - e0_el (e, 16, 3).
"""
import numpy as np

from .. import kinematics as kin
from ..basis import det3, effective_shape, inv3
from .strains import StrainPart

#: covariant components in Voigt order: (0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)
COV = kin.VOIGT
BEND = (0, 1, 5)  # in-plane components (a, b) = (0, 0), (1, 1), (0, 1)
SHEAR = {0: 4, 1: 3}  # a -> index of (a, zeta)
_NODES = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
_TIE_ALONG = (-1.0, 0.0, 1.0)  # nodes and edge midpoint along an edge
_TIE_ACROSS = (-1.0, 1.0)


def lagrange(nodes, x):
    """Lagrange polynomials through ``nodes`` at x: (..., len(nodes))."""
    L = np.ones(np.shape(x) + (len(nodes),))
    for i, a in enumerate(nodes):
        for j, b in enumerate(nodes):
            if i != j:
                L[..., i] *= (x - b) / (a - b)
    return L


def bilinear(p2):
    """Nodal bilinear functions N_n (np, 4) and their derivatives (np, 4, 2) at points (np, 2)."""
    x, y = p2[:, 0, None], p2[:, 1, None]
    X, Y = _NODES[None, :, 0], _NODES[None, :, 1]
    N = 0.25 * (1 + x * X) * (1 + y * Y)
    dN = np.stack([0.25 * X * (1 + y * Y), 0.25 * Y * (1 + x * X)], axis=-1)
    return N, dN


def shear_tying(p2):
    """Tying points (12, 2) of the covariant shears at zeta = 0 and interpolation (2, np, 12):
    component a = 0 (xi-zeta) at points 0..5, a = 1 (eta-zeta) at 6..11."""
    tie, N = [], np.zeros((2, len(p2), 12))
    for comp in (0, 1):
        for c in _TIE_ACROSS:
            for a in _TIE_ALONG:
                t = len(tie)
                tie.append((a, c) if comp == 0 else (c, a))
                along, across = (p2[:, 0], p2[:, 1]) if comp == 0 else (p2[:, 1], p2[:, 0])
                N[comp, :, t] = lagrange(_TIE_ALONG, along)[:, _TIE_ALONG.index(a)] * 0.5 * (1 + c * across)
    return np.array(tie), N


def shear_stabilization(J0):
    """Weight s (e,) of the Green transverse shear kept beside the tied one,
    E_a-zeta = (1 - s) E_tied + s E_Green, so the shear energy the tying misses is kept with the
    weight s^2 = H^2 / (H^2 + l^2) of Lyly, Stenberg & Vihinen (1993), H the element's
    thickness and l its shorter edge (the diameter would leave the elongated elements, the ones
    that need it, without it). The tying sees nothing of a mid-surface slope that varies across
    the element as 1 - eta^2 (the bilinear fibres cannot follow it); on wide elements bent
    along their short side the bending moment makes that mode unstable. s vanishes like H / l
    for thin elements, so the weight of the Green shear's locking term, s^2 (l / H)^2, stays
    below one in any thin limit; s -> 1 (the Green shear) for elements shorter than thick.
    J0 (e, q, 3, 3) at the quadrature points; the lengths are their means."""
    L = 2.0 * np.linalg.norm(J0, axis=-2).mean(axis=1)  # (e, 3): lengths along xi, eta, zeta
    H, ell = L[:, 2], L[:, :2].min(axis=1)
    return H / np.sqrt(H ** 2 + ell ** 2)


def covariant_coefficients(T):
    """c (e, q, 6, 6): Voigt local strain added by a unit covariant component (row, COV order),
    E_loc = T^T E_cov T with T = (d rbar/d xi)^-1 R."""
    c = np.empty(T.shape[:2] + (6, 6))
    for A, (a, b) in enumerate(COV):
        for I, (i, j) in enumerate(kin.VOIGT):
            if a == b:
                v = T[:, :, a, i] * T[:, :, a, j]
            else:
                v = T[:, :, a, i] * T[:, :, b, j] + T[:, :, b, i] * T[:, :, a, j]
            c[:, :, A, I] = v if i == j else 2.0 * v
    return c


class _Data:
    """State-independent tables of the part for one element set."""

    def __init__(self, mesh, tables):
        pts = tables.points
        key = np.round(pts[:, :2], 12)
        p2, self.pidx = np.unique(key, axis=0, return_inverse=True)
        self.pidx = self.pidx.ravel()
        self.z = pts[:, 2].copy()
        self.np = len(p2)
        _, dS0 = effective_shape(mesh, np.column_stack([p2, np.zeros(len(p2))]))
        _, dS1 = effective_shape(mesh, np.column_stack([p2, np.ones(len(p2))]))
        _, dSn = effective_shape(mesh, np.column_stack([_NODES, np.zeros(4)]))
        tie, self.Nsh = shear_tying(p2)
        _, dSt = effective_shape(mesh, np.column_stack([tie, np.zeros(len(tie))]))
        self.Ba = np.ascontiguousarray(np.moveaxis(dS0[..., :2], -1, 2))  # (e, p, 2, 16)
        self.Bd = np.ascontiguousarray(dS0[..., 2])  # (e, p, 16)
        self.Bdd = np.ascontiguousarray(np.moveaxis(dS1[..., :2] - dS0[..., :2], -1, 2))  # (e, p, 2, 16)
        self.Bn = np.ascontiguousarray(dSn[..., 2])  # (e, 4, 16)
        comp = np.repeat([0, 1], 6)
        self.Bta = np.ascontiguousarray(np.stack([dSt[:, t, :, comp[t]] for t in range(12)], axis=1))  # (e, t, 16)
        self.Btd = np.ascontiguousarray(dSt[..., 2])  # (e, t, 16)
        self.N, self.dN = bilinear(p2)
        T = inv3(tables.J0, det3(tables.J0)) @ tables.R
        c = covariant_coefficients(T)  # (e, q, 6, 6)
        s = shear_stabilization(tables.J0)
        for al in (0, 1):
            c[:, :, SHEAR[al]] *= (1.0 - s)[:, None, None]
        self.c = np.ascontiguousarray(c)
        x0 = tables.e0_el
        ref = _vectors(self, x0)
        self.A, self.D, self.DD, self.Dn, self.At, self.Dt = ref
        K = _bending(self.A, self.DD)
        rho0 = np.sqrt(np.einsum("pn,en->ep", self.N, np.einsum("enc,enc->en", self.Dn, self.Dn))
                       / np.einsum("epc,epc->ep", self.D, self.D))
        self.rho0 = rho0
        self.K_ref = (rho0 - 1.0)[..., None] * K  # (e, p, 3): (rho0 - 1) K_ab in BEND order


def _vectors(d, x):
    """a_a (e, p, 2, 3), d (e, p, 3), d_,a (e, p, 2, 3), nodal d_n (e, 4, 3), tied a_a and d
    (e, t, 3) of coordinates x (e, 16, 3) (linear in x)."""
    return (np.einsum("epak,ekc->epac", d.Ba, x), np.einsum("epk,ekc->epc", d.Bd, x),
            np.einsum("epak,ekc->epac", d.Bdd, x), np.einsum("enk,ekc->enc", d.Bn, x),
            np.einsum("etk,ekc->etc", d.Bta, x), np.einsum("etk,ekc->etc", d.Btd, x))


def _dot_change(V, hv, W, hw):
    """v . w - V . W without cancellation (v = V + hv, w = W + hw)."""
    return np.einsum("...c,...c->...", V, hw) + np.einsum("...c,...c->...", hv, W) + np.einsum("...c,...c->...", hv, hw)


def _bending(a, dd):
    """k_ab = sym(a_a . d_,b) in BEND order (e, p, 3)."""
    return np.stack([np.einsum("epc,epc->ep", a[:, :, 0], dd[:, :, 0]),
                     np.einsum("epc,epc->ep", a[:, :, 1], dd[:, :, 1]),
                     0.5 * (np.einsum("epc,epc->ep", a[:, :, 0], dd[:, :, 1])
                            + np.einsum("epc,epc->ep", a[:, :, 1], dd[:, :, 0]))], axis=-1)


def _outer(B, v):
    """Variation rows B[..., k] v[..., c] -> (..., 16, 3)."""
    return B[..., :, None] * v[..., None, :]


class DirectorKinematics(StrainPart):
    """Corrections of the covariant thickness strain, bending strain and transverse shears of
    the Green strain (module docstring, items 1-3); applied after :class:`GreenStrain`, in place
    of :class:`AssumedShear`."""

    quadratic = False  # the bending strain scaled by rho = l / |d|
    #: numba 0.56 (Debian 12) takes many minutes to compile the stage inlined into the staged
    #: kernels, and fails on it not inlined; 0.68 compiles it in about a minute (cached after)
    min_numba = (0, 60)

    def prepare(self, mesh, tables):
        return _Data(mesh, tables)

    def _state(self, d, u):
        """Current vectors, their changes and the point quantities shared by strain and tangent."""
        x0 = d.A, d.D, d.DD, d.Dn, d.At, d.Dt
        h = _vectors(d, u)
        cur = tuple(X + H for X, H in zip(x0, h))
        a, dv, dd, dn, at, dt = cur
        l2 = np.einsum("pn,en->ep", d.N, np.einsum("enc,enc->en", dn, dn))
        t2 = np.einsum("epc,epc->ep", dv, dv)
        rho = np.sqrt(l2 / t2)
        return x0, h, cur, l2, t2, rho

    def strain(self, tables, d, u, E, dE):
        (A, D, DD, Dn, At, Dt), (ha, hd, hdd, hn, hat, hdt), (a, dv, dd, dn, at, dt), l2, t2, rho = self._state(d, u)
        ne, nq = E.shape[:2]
        P, z = d.pidx, d.z
        delta = np.zeros((ne, nq, 6))
        ddelta = np.zeros((ne, nq, 6, 16, 3))
        # 1. thickness strain tied at the nodes
        ezn = 0.5 * _dot_change(Dn, hn, Dn, hn)  # (e, 4)
        ezz = 0.5 * _dot_change(D, hd, D, hd)  # (e, p)
        Ebar = ezn @ d.N.T  # (e, p)
        var_n = _outer(d.Bn, dn)  # d(|d_n|^2 / 2): (e, 4, 16, 3)
        var_zz = np.einsum("pn,enkc->epkc", d.N, var_n) - _outer(d.Bd, dv)
        delta[..., 2] = (Ebar - ezz)[:, P]
        ddelta[:, :, 2] = var_zz[:, P]
        # 3. transverse shear: tied mid-surface shear + zeta d(Ebar)/da / 2 - the Green shear
        st = 0.5 * _dot_change(At, hat, Dt, hdt)  # (e, t)
        var_t = 0.5 * (_outer(d.Bta, dt) + _outer(d.Btd, at))  # (e, t, 16, 3)
        for al in (0, 1):
            tied = st @ d.Nsh[al].T  # (e, p)
            grad = ezn @ d.dN[:, :, al].T  # (e, p)
            own = 0.5 * _dot_change(A[:, :, al], ha[:, :, al], D, hd)
            own_z = 0.5 * _dot_change(DD[:, :, al], hdd[:, :, al], D, hd)
            I = SHEAR[al]
            delta[..., I] = (tied - own)[:, P] + z * (0.5 * grad - own_z)[:, P]
            v_tied = np.einsum("pt,etkc->epkc", d.Nsh[al], var_t)
            v_grad = np.einsum("pn,enkc->epkc", d.dN[:, :, al], var_n)
            v_own = 0.5 * (_outer(d.Ba[:, :, al], dv) + _outer(d.Bd, a[:, :, al]))
            v_own_z = 0.5 * (_outer(d.Bdd[:, :, al], dv) + _outer(d.Bd, dd[:, :, al]))
            ddelta[:, :, I] = (v_tied - v_own)[:, P] + z[None, :, None, None] * (0.5 * v_grad - v_own_z)[:, P]
        # 2. bending with the nodal fibre length
        k = _bending(a, dd)  # (e, p, 3)
        dk = self._bending_variation(d, a, dd)  # (e, p, 3, 16, 3)
        drho = 0.5 * rho[..., None, None] * self._v(d, dn, dv, l2, t2)[0]
        for j, I in enumerate(BEND):
            delta[..., I] = z * ((rho - 1.0) * k[..., j] - d.K_ref[..., j])[:, P]
            ddelta[:, :, I] = z[None, :, None, None] * (drho * k[..., j, None, None]
                                                        + (rho - 1.0)[..., None, None] * dk[:, :, j])[:, P]
        E += np.einsum("eqA,eqAI->eqI", delta, d.c)
        dE += np.einsum("eqAkc,eqAI->eqIkc", ddelta, d.c)
        return E, dE

    @staticmethod
    def _bending_variation(d, a, dd):
        Ba, Bdd = d.Ba, d.Bdd
        rows = []
        for (x, y) in ((0, 0), (1, 1), (0, 1)):
            rows.append(0.5 * (_outer(Ba[:, :, x], dd[:, :, y]) + _outer(Bdd[:, :, y], a[:, :, x])
                               + _outer(Ba[:, :, y], dd[:, :, x]) + _outer(Bdd[:, :, x], a[:, :, y])))
        return np.stack(rows, axis=2)

    @staticmethod
    def _v(d, dn, dv, l2, t2):
        """v = dl2 / l2 - dt2 / t2 (e, p, 16, 3), d rho = rho v / 2."""
        dl2 = 2.0 * np.einsum("pn,enkc->epkc", d.N, _outer(d.Bn, dn))
        dt2 = 2.0 * _outer(d.Bd, dv)
        return dl2 / l2[..., None, None] - dt2 / t2[..., None, None], dl2, dt2

    def _conjugates(self, d, S_w):
        """Stresses conjugate to the covariant corrections summed over the points of each
        in-plane point: s (e, p, 6) and zeta-weighted sz (e, p, 6)."""
        s = np.einsum("eqI,eqAI->eqA", S_w, d.c)
        ne = len(S_w)
        sp = np.zeros((ne, d.np, 6))
        sz = np.zeros((ne, d.np, 6))
        np.add.at(sp, (slice(None), d.pidx), s)
        np.add.at(sz, (slice(None), d.pidx), s * d.z[None, :, None])
        return sp, sz

    def geometric(self, tables, d, u, S_w):
        _, _, (a, dv, dd, dn, at, dt), l2, t2, rho = self._state(d, u)
        sp, sz = self._conjugates(d, S_w)
        Bn, Bd, Ba, Bdd = d.Bn, d.Bd, d.Ba, d.Bdd

        def sym(w, X, Y):  # sum_p w_p (X_p (x) Y_p + Y_p (x) X_p)
            G = np.einsum("ep,epk,epm->ekm", w, X, Y)
            return G + np.swapaxes(G, 1, 2)

        nn = np.einsum("enk,enm->enkm", Bn, Bn)  # (e, 4, 16, 16)
        # 1. thickness
        wn = np.einsum("ep,pn->en", sp[..., 2], d.N)
        K = np.einsum("en,enkm->ekm", wn, nn) - np.einsum("ep,epk,epm->ekm", sp[..., 2], Bd, Bd)
        # 3. shear
        for al in (0, 1):
            I = SHEAR[al]
            Wt = np.einsum("ep,pt->et", sp[..., I], d.Nsh[al])
            G = 0.5 * np.einsum("et,etk,etm->ekm", Wt, d.Bta, d.Btd)
            K += G + np.swapaxes(G, 1, 2)
            wg = 0.5 * np.einsum("ep,pn->en", sz[..., I], d.dN[:, :, al])
            K += np.einsum("en,enkm->ekm", wg, nn)
            K -= 0.5 * sym(sp[..., I], Ba[:, :, al], Bd) + 0.5 * sym(sz[..., I], Bdd[:, :, al], Bd)
        # 2. bending: the K16 (x) I_3 part
        k = _bending(a, dd)
        sb = sz[..., list(BEND)]  # (e, p, 3)
        r1 = rho - 1.0
        K += (sym(r1 * sb[..., 0], Ba[:, :, 0], Bdd[:, :, 0]) + sym(r1 * sb[..., 1], Ba[:, :, 1], Bdd[:, :, 1])
              + 0.5 * (sym(r1 * sb[..., 2], Ba[:, :, 0], Bdd[:, :, 1]) + sym(r1 * sb[..., 2], Ba[:, :, 1], Bdd[:, :, 0])))
        sigma = np.einsum("epj,epj->ep", sb, k)
        f = sigma * rho  # sigma rho / 2 (d2 l2 / l2 - d2 t2 / t2), d2 l2 = 2 sum N_n Bn Bn, d2 t2 = 2 Bd Bd
        K += np.einsum("en,enkm->ekm", np.einsum("ep,pn->en", f / l2, d.N), nn)
        K -= np.einsum("ep,epk,epm->ekm", f / t2, Bd, Bd)
        return K

    def geometric_full(self, tables, d, u, S_w):
        """The part of sum S_w : d^2 E / de de that is not of the form K16 (x) I_3 (bending, item
        2): rho/2 (v w^T + w v^T) + sigma (rho/4 v v^T - rho/2 (dl2 dl2^T / l2^2 - dt2 dt2^T / t2^2))
        per in-plane point, w = sum_ab s_ab dk_ab, sigma = sum_ab s_ab k_ab. Shape (e, 48, 48)."""
        _, _, (a, dv, dd, dn, at, dt), l2, t2, rho = self._state(d, u)
        _, sz = self._conjugates(d, S_w)
        sb = sz[..., list(BEND)]
        k = _bending(a, dd)
        dk = self._bending_variation(d, a, dd)
        ne = len(S_w)
        v, dl2, dt2 = self._v(d, dn, dv, l2, t2)
        v, dl2, dt2 = (x.reshape(ne, d.np, 48) for x in (v, dl2, dt2))
        w = np.einsum("epj,epjm->epm", sb, dk.reshape(ne, d.np, 3, 48))
        sigma = np.einsum("epj,epj->ep", sb, k)
        K = np.einsum("ep,epk,epm->ekm", 0.5 * rho, v, w)
        K += np.swapaxes(K, 1, 2)
        K += np.einsum("ep,epk,epm->ekm", 0.25 * sigma * rho, v, v)
        K -= np.einsum("ep,epk,epm->ekm", 0.5 * sigma * rho / l2 ** 2, dl2, dl2)
        K += np.einsum("ep,epk,epm->ekm", 0.5 * sigma * rho / t2 ** 2, dt2, dt2)
        return K

    @staticmethod
    def compiled(tables, d):
        from ..kernels.director_numba import DirectorStage
        arr = np.ascontiguousarray
        return DirectorStage(arr(d.Ba), arr(d.Bd), arr(d.Bdd), arr(d.Bn), arr(d.Bta), arr(d.Btd), arr(d.Nsh), arr(d.N),
                             arr(d.dN), arr(d.c), np.ascontiguousarray(d.pidx, dtype=np.int64), arr(d.z), arr(d.A),
                             arr(d.D), arr(d.DD), arr(d.Dn), arr(d.At), arr(d.Dt), arr(d.K_ref))
