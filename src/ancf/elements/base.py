"""Element variants: how to add one, and the generic kernel that evaluates every variant.

Checklist for a new variant (one file in ``ancf/elements/``):

1. Subclass :class:`ElementVariant` and set ``name`` (the string users pass as
   ``element=``); subclassing registers it, so the CLI, the case files and the tests see it.
2. ``constitutive(material)``: the 6 x 6 Voigt matrix D of its St. Venant-Kirchhoff law
   (S = D E), or override ``stress`` for a nonlinear law.
3. Optionally ``strain(tables, e_el)`` and ``geometric(tables, e_el, aux, S_w)`` when the
   variant forms its strains differently (assumed strains, other sampling points). The
   defaults are the Green strain of Eq. 12 at the quadrature points.
4. The kernel :func:`ElementVariant.response` then gives F_e (Eq. 21), the exact tangent
   and the strain energy; assembly, solvers and I/O never look at the variant's name.
"""
import numpy as np

from .. import kinematics as kin

_REGISTRY = {}


def green_strain_increments(tables, e_el, phis):
    """Linearised Green strain sym(F^T dF(phi)) (Voigt, engineering shears) at e_el for every
    direction phi of phis (m, e, 16, 3). Shape: (m, e, q, 6)."""
    F = tables.R0 + kin.deformation_gradient(tables.B, e_el - tables.e0_el)
    Ft = np.swapaxes(F, -1, -2)
    out = np.empty((len(phis),) + F.shape[:-2] + (6,))
    for p, phi in enumerate(phis):
        A = Ft @ kin.deformation_gradient(tables.B, phi)
        for I, (i, j) in enumerate(kin.VOIGT):
            out[p, ..., I] = A[..., i, i] if i == j else A[..., i, j] + A[..., j, i]
    return out


class ElementVariant:
    """Base class of the element variants (see the module docstring for the checklist)."""

    name = None
    description = ""

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if cls.name:
            _REGISTRY[cls.name] = cls

    # -- what a variant defines ------------------------------------------------------
    def constitutive(self, material):
        """6 x 6 Voigt matrix D with S = D E. [Pa]"""
        raise NotImplementedError

    def prepare(self, mesh, tables):
        """Hook for state-independent data a variant needs (tying points, projections)."""
        return None

    def strain(self, tables, e_el, data=None):
        """Voigt Green strain E (e, q, 6), its variation dE (e, q, 6, 16, 3) and auxiliary
        data for ``geometric`` (here F), at the quadrature points (Eq. 12-13)."""
        H = kin.deformation_gradient(tables.B, e_el - tables.e0_el)  # du/dX
        F = tables.R0 + H
        return kin.green_strain_from_displacement(tables.R0, H), kin.green_strain_variation(tables.B, F), F

    def strain_increment(self, tables, e_el, phi_el, data=None):
        """Linearised strain dE/de . phi at the quadrature points, (e, q, 6), for a direction
        phi_el (e, 16, 3); several directions (m, e, 16, 3) give (m, e, q, 6). The default Green
        strain uses sym(F^T dF) per direction; other variants contract one evaluation of their
        strain variation with every direction."""
        phi_el = np.asarray(phi_el)
        many = phi_el.ndim == 4
        phis = phi_el if many else phi_el[None]
        if type(self).strain is ElementVariant.strain:
            out = green_strain_increments(tables, e_el, phis)
        else:
            dE = self.strain(tables, e_el, data)[1]
            dE = dE.reshape(dE.shape[:3] + (-1,))
            out = np.einsum("eqIm,pem->peqI", dE, phis.reshape(len(phis), len(e_el), -1), optimize=True)
        return out if many else out[0]

    def geometric(self, tables, e_el, aux, S_w, data=None):
        """sum_I S_I d^2 E_I / de de per element, (e, 16, 16) (times the 3 x 3 identity)."""
        return kin.green_geometric(tables.B, S_w)

    def stress(self, E, D):
        """Second Piola-Kirchhoff stress S = D E (Voigt) and the material tangent dS/dE."""
        return E @ D, D

    # -- the generic kernel ----------------------------------------------------------
    def response(self, tables, e_el, D, tangent=True, data=None):
        """Element elastic forces F_e = int S : dE/de dV (Eq. 21) [N], their exact tangent
        dF_e/de [N/m] and the strain energy [J].

        Shape: e_el (e, 16, 3) -> f (e, 16, 3), K (e, 48, 48) or None, W (e,).
        """
        if self._uses_default_kernel():
            from ..kernels import green_response, preintegrated_for
            if green_response is not None:
                return green_response(tables, e_el, D, tangent)
            pre = preintegrated_for(tables, D)
            if pre is not None:
                return pre.response(e_el, tangent)
        return self.response_numpy(tables, e_el, D, tangent, data)

    def _uses_default_kernel(self):
        """True when the variant keeps the default strain, geometric term and linear stress,
        so the fused compiled kernel computes exactly the same thing."""
        cls = type(self)
        return (cls.strain is ElementVariant.strain and cls.geometric is ElementVariant.geometric
                and cls.stress is ElementVariant.stress)

    def kernel_name(self, tables=None, D=None):
        """Which kernel :meth:`response` runs: "numba" (compiled), "preintegrated" (given the
        tables and D it would use it for) or "numpy"."""
        from ..kernels import HAVE_NUMBA, preintegrated_for
        if HAVE_NUMBA and self._uses_default_kernel():
            return "numba"
        if tables is not None and self._uses_default_kernel() and preintegrated_for(tables, D) is not None:
            return "preintegrated"
        return "numpy"

    def response_numpy(self, tables, e_el, D, tangent=True, data=None):
        """The NumPy reference kernel of :meth:`response` (any variant)."""
        E, dE, aux = self.strain(tables, e_el, data)
        return self.integrate(tables, e_el, E, dE, aux, D, tangent, data)

    def integrate(self, tables, e_el, E, dE, aux, D, tangent=True, data=None):
        """F_e, tangent and energy from the strains E (e, q, 6) and their variations dE
        (e, q, 6, 16, 3) at the quadrature points: the quadrature sums of Eq. 20-21."""
        S, C = self.stress(E, D)
        dV = tables.dV
        S_w = S * dV[..., None]
        ne, nq = E.shape[:2]
        A = dE.reshape(ne, nq * 6, 48)
        f = (S_w.reshape(ne, 1, nq * 6) @ A).reshape(ne, 16, 3)
        W = 0.5 * np.einsum("eqI,eqI->e", E, S_w)
        if not tangent:
            return f, None, W
        # material part sum_q dE^T C dE dV as one (48 x 6q) @ (6q x 48) product per element
        CA = np.tensordot(dE.reshape(ne, nq, 6, 48) * dV[..., None, None], C, axes=([2], [1]))
        At = np.ascontiguousarray(A.transpose(0, 2, 1))  # (e, 48, 6q), contiguous for BLAS
        K = At @ np.ascontiguousarray(CA.transpose(0, 1, 3, 2)).reshape(ne, nq * 6, 48)
        Kg = self.geometric(tables, e_el, aux, S_w, data)  # (e, 16, 16)
        K4 = K.reshape(ne, 16, 3, 16, 3)
        for c in range(3):
            K4[:, :, c, :, c] += Kg
        return f, K, W

    def algorithmic_forces(self, tables, ea_el, eb_el, D, data=None):
        """Discrete gradient of the strain energy between two states, per element (e, 16, 3):
        int (dE/de at the midpoint)^T D (E_a + E_b)/2 dV (exact energy increment for strains
        quadratic in e and a linear stress law)."""
        if self._uses_default_kernel():
            from ..kernels import green_algorithmic
            if green_algorithmic is not None:
                return green_algorithmic(tables, ea_el, eb_el, D)
        Ea = self.strain(tables, ea_el, data)[0]
        Eb = self.strain(tables, eb_el, data)[0]
        _, dE, _ = self.strain(tables, 0.5 * (ea_el + eb_el), data)
        S_w = (0.5 * (Ea + Eb) @ D) * tables.dV[..., None]
        ne, nq = S_w.shape[:2]
        return np.einsum("eI,eIm->em", S_w.reshape(ne, nq * 6), dE.reshape(ne, nq * 6, 48)).reshape(ne, 16, 3)

    def viscous_forces(self, tables, e_el, v_el, D, data=None):
        """Kelvin-Voigt viscous stress D dE/dt: forces int dE^T D (dE v) dV per element (e, 16, 3)
        (times the retardation time eta [s] by the caller)."""
        _, dE, _ = self.strain(tables, e_el, data)
        ne, nq = dE.shape[:2]
        A = dE.reshape(ne, nq, 6, 48)
        Edot = np.einsum("eqIm,em->eqI", A, v_el.reshape(ne, 48))
        S_w = (Edot @ D) * tables.dV[..., None]
        return np.einsum("eqI,eqIm->em", S_w, A).reshape(ne, 16, 3)

    def stresses(self, tables, e_el, D, data=None):
        """Green strain E and second Piola-Kirchhoff stress S at the quadrature points, (e, q, 6)."""
        E, _, _ = self.strain(tables, e_el, data)
        return E, self.stress(E, D)[0]

    def __repr__(self):
        return f"<element {self.name}: {self.description}>"


def get_element(name):
    """The registered element variant called ``name`` (an instance)."""
    if isinstance(name, ElementVariant):
        return name
    try:
        return _REGISTRY[name]()
    except KeyError:
        raise ValueError(f"element {name!r}: unknown; registered variants are "
                         f"{', '.join(sorted(_REGISTRY))}") from None


def element_names():
    """Names of every registered element variant, sorted."""
    return sorted(_REGISTRY)
