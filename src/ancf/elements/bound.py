"""The bound element set: a variant, quadrature tables, the variant's prepared data and the
material law at every point, with the integration stage that turns strains and stresses into
forces, the exact tangent and the energy (Eq. 20-21).

``ElementSet(variant, mesh, material, order)`` binds the elements of ``mesh`` (a whole mesh or
``mesh.subset(idx)``); ``at_points(points)`` binds output points of the same elements, whose
enhanced parameters come from the quadrature set. Everything that evaluates elements (model,
PETSc ranks, VTK output, post-processing) goes through these methods:

- ``response(e_el, tangent)``: F_e (e, 16, 3) [N], K_t (e, 48, 48) [N/m] or None, W (e,) [J]
- ``stresses(e_el)``: Green strain E and 2nd Piola-Kirchhoff stress S (e, q, 6) [Pa], local frame
  (``linear=True``: the linearised ones of ``linear_stresses``)
- ``linear_stresses(e_el)``: E_lin = dE/de|_e0 . (e - e0) and S = D_0 E_lin (linear analyses)
- ``strain_increment(e_el, phi)``: dE/de . phi, with the condensed parameters' change
- ``algorithmic_forces(ea_el, eb_el)``: discrete gradient of the strain energy (e, 16, 3) [N]
- ``viscous_forces(e_el, v_el)``: Kelvin-Voigt forces with the reference stiffness (e, 16, 3)
- ``mass()``: element mass matrices int rho S^T S dV (e, 16, 16) [kg] (Eq. 17)
"""
import functools

import numpy as np

from .. import materials as mat
from ..basis import Tables
from ..errors import MaterialError, SolverError
from ..quadrature import layered_rule
from .base import get_element

#: enhanced-parameter condensation: |d alpha| <= TOL (|alpha| + max |E|) per element, at most MAXIT steps
TOL, MAXIT = 1e-12, 30
#: the condensation status of an element whose K_aa is exactly singular (other failures: -1)
SINGULAR = -2
#: discrete gradient: the Gonzalez correction is applied where |E_b - E_a| exceeds this
DG_THRESHOLD = 1e-7


def _interp_rx(mesh, e0_el, points):
    """The reference r_x vectors of each element's nodes interpolated bilinearly at ``points``
    (q, 3). Shape: (e, q, 3)."""
    from ..shape import NODE_XI
    xi, eta = points[:, 0], points[:, 1]
    N = 0.25 * (1 + NODE_XI[:, 0, None] * xi) * (1 + NODE_XI[:, 1, None] * eta)  # (4, q)
    return np.einsum("nq,enc->eqc", N, e0_el[:, 1::4])


def _enhanced_solves(method):
    """``method`` with a singular enhanced-strain matrix K_aa = int Gamma^T D Gamma dV (LAPACK's
    "Singular matrix", from the NumPy or the compiled kernel) as one SolverError line."""
    @functools.wraps(method)
    def wrapped(self, *args, **kwargs):
        try:
            return method(self, *args, **kwargs)
        except np.linalg.LinAlgError as exc:
            raise SolverError(f"{self.variant.name}: the enhanced-strain matrix K_aa of an element is singular "
                              f"({exc}): the thickness or the material stiffness is out of range (check H, E "
                              "and the ply thicknesses)") from None
    return wrapped


class PointLaws:
    """The law at every point of a set: rows of (code, D in the local frame, parameters) and
    ``index`` (e, q) into them; density ``rho`` (e, q) [kg/m^3]; ``ply`` (e, q) the ply of each
    point; ``angle`` (e, q) [rad] the ply's axis 1 from the local x axis.

    Ply angles are measured from the element's reference r_x direction (the nodal r_x vectors of
    e0 interpolated bilinearly) projected on the mid-surface tangent plane of the local frame."""

    def __init__(self, laws, materials, tables, mesh, plies=None):
        ne, nq = tables.dV.shape
        zeta = tables.points[:, 2]
        self.index = np.zeros((ne, nq), dtype=np.int64)
        self.rho = np.zeros((ne, nq))
        self.ply = np.zeros((ne, nq), dtype=np.int64)
        self.angle = np.zeros((ne, nq))
        rows_code, rows_D, rows_p = [], [], []
        psi = None
        for k, law in laws.items():
            els = np.flatnonzero(materials.index == k)
            if not len(els):
                continue
            layers = law.plies()
            if plies is None:
                bottoms = np.array([z0 for _, z0, _, _ in layers])
                which = np.clip(np.searchsorted(bottoms, zeta, side="right") - 1, 0, len(layers) - 1)
            else:
                which = np.broadcast_to(np.asarray(plies, dtype=np.int64), (nq,))
                if which.min() < 0 or which.max() >= len(layers):
                    raise MaterialError(f"plies {np.unique(which).tolist()}: {law!r} has {len(layers)} plies")
            for p, (ply_law, _, _, theta) in enumerate(layers):
                cols = np.flatnonzero(which == p)
                if not len(cols):
                    continue
                sel = np.ix_(els, cols)
                self.ply[sel] = p
                self.rho[sel] = ply_law.rho
                D0 = np.asarray(ply_law.stiffness(), dtype=float)
                if ply_law.isotropic:
                    if theta != 0.0:
                        if psi is None:
                            psi = self._reference_angle(tables, mesh)
                        self.angle[sel] = psi[sel] + theta
                    self.index[sel] = len(rows_code)
                    rows_code.append(ply_law.code)
                    rows_D.append(D0)
                    rows_p.append(ply_law.parameters())
                    continue
                if psi is None:
                    psi = self._reference_angle(tables, mesh)
                phi = psi[sel] + theta
                key, inv = np.unique(np.round(phi, 12), return_inverse=True)
                self.angle[sel] = phi
                self.index[sel] = len(rows_code) + inv.reshape(phi.shape)
                for D in mat.rotate_about_normal(D0, key):
                    rows_code.append(ply_law.code)
                    rows_D.append(D)
                    rows_p.append(ply_law.parameters())
        self.code = np.array(rows_code, dtype=np.int64)
        self.D = np.ascontiguousarray(np.array(rows_D, dtype=float).reshape(-1, 6, 6))
        self.params = np.ascontiguousarray(np.array(rows_p, dtype=float).reshape(-1, 4))
        self.linear = bool(np.all(self.code == mat.LINEAR))

    @staticmethod
    def _reference_angle(tables, mesh):
        v = _interp_rx(mesh, tables.e0_el, tables.points)
        R = tables.R
        return np.arctan2(np.einsum("eqc,eqc->eq", v, R[..., 1]), np.einsum("eqc,eqc->eq", v, R[..., 0]))

    @property
    def single(self):
        """The one linear D of every point, or None."""
        return self.D[0] if self.linear and len(self.code) == 1 else None

    def reference_stiffness(self):
        """D at every point (linear laws: S = D E; others: the tangent at E = 0). (e, q, 6, 6) [Pa]"""
        return self.D[self.index]

    def evaluate(self, E):
        """psi (e, q) [J/m^3], S (e, q, 6) [Pa] and dS/dE (e, q, 6, 6) (or (6, 6) for one linear
        law) at strains E (e, q, 6) (NumPy reference)."""
        D = self.single
        if D is not None:
            S = E @ D
            return 0.5 * np.einsum("eqI,eqI->eq", E, S), S, D
        code = self.code[self.index]
        psi = np.empty(E.shape[:-1])
        S = np.empty_like(E)
        C = np.empty(E.shape + (6,))
        for c in np.unique(code):
            m = code == c
            rows = self.index[m]
            if c == mat.LINEAR:
                Dm = self.D[rows]
                S[m] = np.einsum("nIJ,nJ->nI", Dm, E[m])
                C[m] = Dm
                psi[m] = 0.5 * np.einsum("nI,nI->n", E[m], S[m])
            else:
                psi[m], S[m], C[m] = mat.hyperelastic_response(int(c), self.params[rows], E[m])
        return psi, S, C

    def discrete_gradient(self, Ea, Eb):
        """Stress S_d with S_d . (E_b - E_a) = psi(E_b) - psi(E_a) at every point: the mean stress
        D (E_a + E_b)/2 for linear laws, Gonzalez's S((E_a + E_b)/2) + (psi_b - psi_a -
        S_mid . dE) dE / |dE|^2 for the others (the correction where |dE| > DG_THRESHOLD)."""
        _, S, _ = self.evaluate(0.5 * (Ea + Eb))
        if self.linear:
            return S
        dE = Eb - Ea
        nonlin = self.code[self.index] != mat.LINEAR
        n2 = np.einsum("eqI,eqI->eq", dE, dE)
        use = nonlin & (n2 > DG_THRESHOLD ** 2)
        if use.any():
            psi_a = self.evaluate(Ea)[0]
            psi_b = self.evaluate(Eb)[0]
            corr = (psi_b - psi_a - np.einsum("eqI,eqI->eq", S, dE)) / np.where(use, n2, 1.0)
            S = S + np.where(use, corr, 0.0)[..., None] * dE
        return S


def _refuse_unused_k_s(variant, law):
    """MaterialError when ``law`` (or a ply of it) was given a shear correction factor k_s that
    ``variant`` does not use."""
    for ply_law, *_ in law.plies():
        if getattr(ply_law, "k_s_given", False):
            raise MaterialError(f"k_s = {ply_law.k_s:g} of {ply_law!r}: element {variant.name} uses the full 3D law, "
                                "which has no shear correction factor (only the plane-stress law of P48ps uses k_s); "
                                "remove k_s or use element P48ps")


class ElementSet:
    """An element variant bound to elements, a quadrature rule and their materials.

    ``variant``: an ElementVariant or its name; ``mesh``: the bound elements (a Mesh or
    ``mesh.subset(idx)``); ``material``: a law, one law per element, ``ancf.Regions`` or a
    MaterialMap; ``order``: Gauss points (n_xi, n_eta, n_zeta), n_zeta inside each ply of the
    laminates used; ``points`` (n, 3) / ``plies`` (n,): output points instead (and which ply
    each belongs to, default the ply containing it, the upper one on an interface); ``parent``:
    the quadrature set whose enhanced parameters output points use."""

    def __init__(self, variant, mesh, material, order=(4, 4, 2), points=None, plies=None, parent=None):
        self.variant = get_element(variant)
        self.mesh = mesh
        self.materials = mat.MaterialMap.of(material, mesh)
        self.order = tuple(order)
        used = np.unique(self.materials.index)
        self.forms = {int(k): self.variant.law(self.materials.laws[k]) for k in used}  # the variant's law forms
        if not self.variant.uses_k_s():
            for k in used:
                _refuse_unused_k_s(self.variant, self.materials.laws[k])
        for law in self.forms.values():
            if law.thickness is not None and abs(law.thickness - mesh.thickness) > 1e-6 * mesh.thickness:
                raise MaterialError(f"{law!r}: its plies add up to {law.thickness:g} but the plate is "
                                    f"{mesh.thickness:g} thick; give plies that add up to the mesh thickness")
        if points is None:
            breaks = np.unique(np.concatenate([[z for _, z0, z1, _ in law.plies() for z in (z0, z1)]
                                               for law in self.forms.values()]))
            breaks = breaks[np.concatenate([[True], np.diff(breaks) > 1e-12])]
            breaks[0], breaks[-1] = -1.0, 1.0
            if len(breaks) == 2:
                self.tables = Tables(mesh, self.order)
            else:
                pts, wts = layered_rule(self.order, breaks)
                self.tables = Tables(mesh, points=pts, weights=wts)
        else:
            self.tables = Tables(mesh, points=points)
        self.points_given = points is not None
        self.plies_given = plies
        self.parent = parent
        self.data = self.variant.strain.prepare(mesh, self.tables)
        self.laws = PointLaws(self.forms, self.materials, self.tables, mesh, plies)
        self.Gamma = np.ascontiguousarray(self.variant.strain.enhanced_modes(self.tables.points))
        self._stage = None

    # -- binding other points and elements ----------------------------------------------------
    def at_points(self, points, plies=None):
        """The same elements at output points (n, 3) (enhanced parameters from this set)."""
        return ElementSet(self.variant, self.mesh, self.materials, self.order,
                          points=np.asarray(points, dtype=float).reshape(-1, 3), plies=plies, parent=self)

    def subset(self, idx):
        """The elements ``idx`` of this set (same rule or points)."""
        mesh, materials = self.mesh.subset(idx), self.materials.subset(idx)
        if not self.points_given:
            return ElementSet(self.variant, mesh, materials, self.order)
        return ElementSet(self.variant, mesh, materials, self.order, self.tables.points, self.plies_given,
                          self.parent.subset(idx) if self.parent is not None else None)

    @property
    def n_elements(self):
        return self.mesh.n_elements

    @property
    def n_enhanced(self):
        return self.Gamma.shape[2]

    @property
    def kernel(self):
        """The kernel the methods run: "compiled" (staged numba kernel) or "numpy"."""
        from .. import kernels
        ok = self.variant.kernel == "compiled" and kernels.compiled()
        return "compiled" if ok and kernels.NUMBA_VERSION >= self.variant.strain.min_numba else "numpy"

    def __repr__(self):
        return (f"ElementSet({self.variant.name}, {self.n_elements} elements x {self.tables.dV.shape[1]} points, "
                f"{len(self.laws.code)} point laws, kernel {self.kernel})")

    def _compiled(self):
        if self._stage is None:
            self._stage = self.variant.strain.compiled(self.tables, self.data)
        return self._stage

    # -- the element quantities -------------------------------------------------------------------
    @_enhanced_solves
    def response(self, e_el, tangent=True):
        """F_e = int dE^T S dV (Eq. 21) [N], the exact tangent dF_e/de [N/m] and the strain
        energy [J] per element. Shape: e_el (e, 16, 3) -> (e, 16, 3), (e, 48, 48) or None, (e,)."""
        if self.kernel == "compiled":
            from ..kernels import staged
            f, K, W, status = staged.response(self._compiled(), self.tables, self.laws, self.Gamma, e_el, tangent,
                                                self.variant.name)
            return self._failed(status, f, K, W)
        return self._response_numpy(e_el, tangent)

    @_enhanced_solves
    def enhanced_parameters(self, e_el):
        """The condensed enhanced parameters alpha (e, n_a) of the elements at e_el."""
        if self.parent is not None:
            return self.parent.enhanced_parameters(e_el)
        if self.n_enhanced == 0:
            return np.zeros((len(e_el), 0))
        if self.kernel == "compiled":
            from ..kernels import staged
            _, _, alpha, status = staged.stresses(self._compiled(), self.tables, self.laws, self.Gamma, e_el, None,
                                              label=self.variant.name)
            return self._failed(status, alpha)[0]
        E, _ = self.variant.strain.strain(self.tables, self.data, e_el)
        return self._condense(E)[0]

    @_enhanced_solves
    def stresses(self, e_el, linear=False):
        """Green strain E (enhanced where the variant has enhanced modes) and the second
        Piola-Kirchhoff stress S at this set's points, local frame. Shape: (e, q, 6) each [-], [Pa].
        ``linear=True``: the linearised strain and stress of :meth:`linear_stresses` instead."""
        if linear:
            return self.linear_stresses(e_el)
        alpha = self.parent.enhanced_parameters(e_el) if (self.parent is not None and self.n_enhanced) else None
        if self.kernel == "compiled":
            from ..kernels import staged
            E, S, _, status = staged.stresses(self._compiled(), self.tables, self.laws, self.Gamma, e_el, alpha,
                                              label=self.variant.name)
            return self._failed(status, E, S)
        E, dE = self.variant.strain.strain(self.tables, self.data, e_el)
        if self.n_enhanced:
            E = self._condense(E)[1] if alpha is None else E + np.einsum("qIa,ea->eqI", self.Gamma, alpha)
        return E, self.laws.evaluate(E)[1]

    @_enhanced_solves
    def strain_increment(self, e_el, phi_el, dalpha=None):
        """Linearised strain dE/de . phi (e, q, 6) at e_el for a direction phi_el (e, 16, 3), or
        (m, e, q, 6) for directions (m, e, 16, 3); with enhanced modes it includes the change of
        the condensed parameters, Gamma d alpha (:meth:`enhanced_increment`, or ``dalpha`` when
        the caller has it: (e, n_a), or (m, e, n_a) for several directions)."""
        phi_el = np.asarray(phi_el, dtype=float)
        many = phi_el.ndim == 4
        phis = phi_el if many else phi_el[None]
        out = self.variant.strain.increment(self.tables, self.data, e_el, phis)
        if self.n_enhanced:
            if dalpha is not None:
                dalpha = np.asarray(dalpha, dtype=float).reshape(len(phis), len(e_el), -1)
            elif self.parent is not None:
                dalpha = self.parent.enhanced_increment(e_el, phis)
            else:
                dalpha = self._enhanced_increment(e_el, out)
            out = out + np.einsum("qIa,pea->peqI", self.Gamma, dalpha)
        return out if many else out[0]

    @_enhanced_solves
    def enhanced_increment(self, e_el, phi_el):
        """The change of the condensed enhanced parameters d alpha = -K_aa^-1 K_ae phi at e_el
        for a direction phi_el (e, 16, 3) -> (e, n_a), or directions (m, e, 16, 3) -> (m, e, n_a);
        for output points those of the parent set (whose quadrature condenses them)."""
        if self.parent is not None:
            return self.parent.enhanced_increment(e_el, phi_el)
        phi_el = np.asarray(phi_el, dtype=float)
        many = phi_el.ndim == 4
        phis = phi_el if many else phi_el[None]
        if self.n_enhanced:
            dalpha = self._enhanced_increment(e_el, self.variant.strain.increment(self.tables, self.data, e_el, phis))
        else:
            dalpha = np.zeros((len(phis), len(e_el), 0))
        return dalpha if many else dalpha[0]

    def _enhanced_increment(self, e_el, dE_phi):
        """d alpha (m, e, n_a) of the compatible strain increments dE_phi (m, e, q, 6) at e_el
        (at e0 the strain is zero: not formed)."""
        if np.array_equal(e_el, self.tables.e0_el):
            E = np.zeros(self.tables.dV.shape + (6,))
        else:
            E, _ = self.variant.strain.strain(self.tables, self.data, e_el)
        _, _, _, _, C, Kaa = self._condense(E)
        G, dV = self.Gamma, self.tables.dV
        Cd = dE_phi @ C if np.ndim(C) == 2 else np.einsum("eqIJ,peqJ->peqI", C, dE_phi)
        Kae_phi = np.einsum("qIa,peqI,eq->pea", G, Cd, dV)
        return -np.linalg.solve(Kaa[None], Kae_phi[..., None])[..., 0]

    def linear_stresses(self, e_el, dalpha=None):
        """The strains and stresses of a linear analysis (K_0 u = F): the linearised strain
        E_lin = dE/de|_e0 . (e - e0), with the linearised change of the condensed enhanced
        parameters (``dalpha`` when the caller has it, see :meth:`strain_increment`), and
        S = D_0 E_lin with D_0 the reference stiffness of each point
        (:meth:`PointLaws.reference_stiffness`), local frame. Both are linear in e - e0.
        Shape: (e, q, 6) each [-], [Pa]."""
        e0_el = self.tables.e0_el
        E = self.strain_increment(e0_el, np.asarray(e_el, dtype=float) - e0_el, dalpha)
        D = self.laws.single
        S = E @ D if D is not None else np.einsum("eqIJ,eqJ->eqI", self.laws.reference_stiffness(), E)
        return E, S

    @_enhanced_solves
    def algorithmic_forces(self, ea_el, eb_el):
        """Discrete gradient of the strain energy between two states, per element (e, 16, 3):
        int (dE/de at the midpoint)^T S_d dV with S_d . (E_b - E_a) = psi_b - psi_a at every point
        (PointLaws.discrete_gradient). F . (e_b - e_a) = W(e_b) - W(e_a) exactly when the
        compatible strain is quadratic in e (E_b - E_a = dE(e_mid) (e_b - e_a)) and, with enhanced
        modes, for linear laws; to third order in the step otherwise (docs/materials.md). [N]"""
        if self.kernel == "compiled":
            from ..kernels import staged
            f, status = staged.algorithmic(self._compiled(), self.tables, self.laws, self.Gamma, ea_el, eb_el,
                                           self.variant.name)
            return self._failed(status, f)[0]
        strain = self.variant.strain
        Ea, _ = strain.strain(self.tables, self.data, ea_el)
        Eb, _ = strain.strain(self.tables, self.data, eb_el)
        if self.n_enhanced:
            Ea, Eb = self._condense(Ea)[1], self._condense(Eb)[1]
        _, dE = strain.strain(self.tables, self.data, 0.5 * (ea_el + eb_el))
        S_w = self.laws.discrete_gradient(Ea, Eb) * self.tables.dV[..., None]
        ne, nq = S_w.shape[:2]
        return np.einsum("eI,eIm->em", S_w.reshape(ne, nq * 6), dE.reshape(ne, nq * 6, 48)).reshape(ne, 16, 3)

    def viscous_forces(self, e_el, v_el):
        """Kelvin-Voigt viscous stress D_0 dE/dt with the reference stiffness D_0 of each point:
        forces int dE^T D_0 (dE v) dV per element (e, 16, 3) (times the retardation time eta [s]
        by the caller); the compatible strain rate (enhanced parameters held)."""
        _, dE = self.variant.strain.strain(self.tables, self.data, e_el)
        ne, nq = dE.shape[:2]
        A = dE.reshape(ne, nq, 6, 48)
        Edot = np.einsum("eqIm,em->eqI", A, np.asarray(v_el).reshape(ne, 48))
        D = self.laws.single
        S = Edot @ D if D is not None else np.einsum("eqIJ,eqJ->eqI", self.laws.reference_stiffness(), Edot)
        return np.einsum("eqI,eqIm->em", S * self.tables.dV[..., None], A).reshape(ne, 16, 3)

    def mass(self):
        """Element mass matrices int rho S_m^T S_m dV (Eq. 17) with the density of every point,
        (e, 16, 16), acting as M16 (x) I_3 on the coordinates. [kg]"""
        t = self.tables
        return np.einsum("eqk,eq,eqm->ekm", t.S, t.dV * self.laws.rho, t.S)

    # -- the NumPy integration stage --------------------------------------------------------------
    def _failed(self, status, *arrays):
        """Elements whose enhanced parameters did not converge (status < 0: a strain state the law
        cannot carry, e.g. det C <= 0, as in a diverging Newton iterate) get NaN in ``arrays``: the
        solvers take a non-finite residual as a failed iteration and cut the step."""
        status = np.asarray(status)
        bad = status < 0
        if bad.any() and (status == SINGULAR).any():  # the compiled kernels' singular K_aa
            raise np.linalg.LinAlgError("Matrix is singular to machine precision.")
        if bad.any():
            for a in arrays:
                if a is not None:
                    a[bad] = np.nan
        return arrays

    def _condense(self, E):
        """Enhanced parameters alpha (e, n_a) with int Gamma^T S(E + Gamma alpha) dV = 0 by Newton
        (one step for linear laws; else until |d alpha| <= TOL (|alpha| + max |E|); NaN for an
        element that does not converge in MAXIT steps), and at the converged state: the enhanced strain, psi, S, dS/dE
        and K_aa = int Gamma^T (dS/dE) Gamma dV."""
        G, dV = self.Gamma, self.tables.dV
        ne = len(E)
        alpha = np.zeros((ne, G.shape[2]))
        emax = np.abs(E).max(axis=(1, 2))  # the strain scale of each element: alpha is a strain
        active = np.ones(ne, dtype=bool)
        failed = np.zeros(ne, dtype=bool)
        for it in range(MAXIT + 1):
            Eenh = E + np.einsum("qIa,ea->eqI", G, alpha)
            with np.errstate(invalid="ignore", divide="ignore"):
                psi, S, C = self.laws.evaluate(Eenh)
            if np.ndim(C) == 2:
                Kaa = np.einsum("qIa,qIb,eq->eab", G, np.einsum("IJ,qJb->qIb", C, G), dV)
            else:
                Kaa = np.einsum("qIa,eqIJ,qJb,eq->eab", G, C, G, dV, optimize=True)
            if not active.any() or it == MAXIT:
                failed |= active
                if failed.any():
                    for a in (alpha, Eenh, psi, S, Kaa) + ((C,) if np.ndim(C) > 2 else ()):
                        a[failed] = np.nan
                return alpha, Eenh, psi, S, C, Kaa
            r = np.einsum("qIa,eqI,eq->ea", G, S, dV)
            ok = np.isfinite(r).all(axis=1) & np.isfinite(Kaa).all(axis=(1, 2))
            d = np.zeros_like(r)
            d[ok] = -np.linalg.solve(Kaa[ok], r[ok][..., None])[..., 0]
            failed |= active & ~ok  # no step halving here: such a state is far from any solution
            active &= ok
            alpha[active] += d[active]
            done = np.abs(d).max(axis=1) <= TOL * (np.abs(alpha).max(axis=1) + emax)
            active &= ~done
            if self.laws.linear:
                active[:] = False

    def _response_numpy(self, e_el, tangent=True):
        strain, t = self.variant.strain, self.tables
        E, dE = strain.strain(t, self.data, e_el)
        if self.n_enhanced:
            _, E, psi, S, C, Kaa = self._condense(E)
        else:
            psi, S, C = self.laws.evaluate(E)
        dV = t.dV
        S_w = S * dV[..., None]
        ne, nq = E.shape[:2]
        A = dE.reshape(ne, nq * 6, 48)
        f = (S_w.reshape(ne, 1, nq * 6) @ A).reshape(ne, 16, 3)
        W = np.einsum("eq,eq->e", psi, dV)
        if not tangent:
            return f, None, W
        # material part sum_q dE^T C dE dV as one (48 x 6q) @ (6q x 48) product per element
        dEw = dE.reshape(ne, nq, 6, 48) * dV[..., None, None]
        if np.ndim(C) == 2:
            CA = np.tensordot(dEw, C, axes=([2], [1])).transpose(0, 1, 3, 2)  # (e, q, 6, 48)
        else:
            CA = np.einsum("eqIJ,eqJm->eqIm", C, dEw)
        At = np.ascontiguousarray(A.transpose(0, 2, 1))  # (e, 48, 6q), contiguous for BLAS
        K = At @ np.ascontiguousarray(CA).reshape(ne, nq * 6, 48)
        Kg = strain.geometric(t, self.data, e_el, S_w)  # (e, 16, 16)
        K4 = K.reshape(ne, 16, 3, 16, 3)
        for c in range(3):
            K4[:, :, c, :, c] += Kg
        Kfull = strain.geometric_full(t, self.data, e_el, S_w)
        if Kfull is not None:
            K += Kfull
        if self.n_enhanced:
            # static condensation at the converged parameters: K - K_ea K_aa^-1 K_ae
            Kea = np.einsum("eqIm,qIa->ema", CA, self.Gamma)
            K -= Kea @ np.linalg.solve(Kaa, np.swapaxes(Kea, 1, 2))
        return f, K, W
