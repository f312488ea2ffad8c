"""Strain treatments: how a variant forms the Green strain E and its variation at the quadrature
points, as a sequence of parts (the first forms the strain, the next ones correct it).

A part (:class:`StrainPart`) has a NumPy form (below) and, when it names one, a compiled form
(``compiled``: a namedtuple of arrays whose stage functions are registered in
:mod:`ancf.kernels.stages`). A treatment never sees the material law, and the integration
stage never sees which parts formed the strain. ``StrainTreatment(A(), B()) + C()`` extends a
treatment by one more part.

Array shapes: u = e_el - e0_el (e, 16, 3); E (e, q, 6); dE (e, q, 6, 16, 3); S_w (e, q, 6)
the weighted stress; geometric terms (e, 16, 16) acting as K16 (x) I_3.
"""
import numpy as np

from .. import kinematics as kin


class StrainPart:
    """One stage of a strain treatment. Override what the part changes."""

    def prepare(self, mesh, tables):
        """State-independent data of the part (tying points, projections), or None."""
        return None

    def strain(self, tables, data, u, E, dE):
        """The strain E and its variation dE after this part (E, dE from the previous parts)."""
        return E, dE

    def geometric(self, tables, data, u, S_w):
        """This part's share of sum_I S_I d^2 E_I / de de per element, (e, 16, 16), or None."""
        return None

    def geometric_full(self, tables, data, u, S_w):
        """The part of this part's sum_I S_I d^2 E_I / de de that is not of the form
        K16 (x) I_3 (a strain not quadratic in e), (e, 48, 48); None for none."""
        return None

    def increment(self, tables, data, u, phis, out):
        """Add this part's change of the linearised strain dE/de . phi for every direction phi of
        phis (m, e, 16, 3) to ``out`` (m, e, q, 6); None: not available (the treatment then
        contracts the full variation)."""
        return None

    def enhanced_modes(self, points):
        """Enhanced (incompatible) strain modes Gamma (q, 6, n_a) at parametric ``points`` (q, 3),
        added as E + Gamma alpha with n_a element parameters alpha condensed by the integration
        stage; None for none."""
        return None

    #: whether the strain after this part is quadratic in e (given a quadratic one): the
    #: tangent is then quadratic in e and all its second variations are of the form K16 (x) I_3
    quadratic = True

    #: the oldest numba (major, minor) that compiles this part's stage in reasonable time; with
    #: an older one the treatment runs the NumPy path
    min_numba = (0, 0)

    #: compiled form: a function (tables, data) -> stage namedtuple (registered in
    #: ancf.kernels.stages), or NO_STAGE for a part that only contributes enhanced modes
    compiled = None


#: marker of a part with nothing to do at the quadrature points in the compiled kernel
NO_STAGE = object()


class GreenStrain(StrainPart):
    """Green strain of Eq. 12 from the displacement gradient, E = (R^T H + H^T R + H^T H)/2 with
    H = du/dX and F = R + H (Eq. 13), and its variation dE_ij = (dF^T F + F^T dF)_ij / 2."""

    def strain(self, tables, data, u, E, dE):
        H = kin.deformation_gradient(tables.B, u)
        F = tables.R0 + H
        return kin.green_strain_from_displacement(tables.R0, H), kin.green_strain_variation(tables.B, F)

    def geometric(self, tables, data, u, S_w):
        return kin.green_geometric(tables.B, S_w)

    def increment(self, tables, data, u, phis, out):
        out[...] = green_strain_increments(tables, u, phis)
        return out

    @staticmethod
    def compiled(tables, data):
        from ..kernels.stages import Green
        return Green(tables.B, tables.R0)


def green_strain_increments(tables, u, phis):
    """Linearised Green strain sym(F^T dF(phi)) (Voigt, engineering shears) at displacement u for
    every direction phi of phis (m, e, 16, 3). Shape: (m, e, q, 6)."""
    F = tables.R0 + kin.deformation_gradient(tables.B, u)
    Ft = np.swapaxes(F, -1, -2)
    out = np.empty((len(phis),) + F.shape[:-2] + (6,))
    for p, phi in enumerate(phis):
        A = Ft @ kin.deformation_gradient(tables.B, phi)
        for I, (i, j) in enumerate(kin.VOIGT):
            out[p, ..., I] = A[..., i, i] if i == j else A[..., i, j] + A[..., j, i]
    return out


class StrainTreatment:
    """A sequence of strain parts; the first forms E and dE, the others correct them."""

    def __init__(self, *parts):
        if not parts or not all(isinstance(p, StrainPart) for p in parts):
            raise TypeError("StrainTreatment: expected one or more StrainPart instances")
        self.parts = tuple(parts)

    def __add__(self, part):
        """This treatment extended by one more part (applied last)."""
        return StrainTreatment(*self.parts, part)

    def __repr__(self):
        return " + ".join(type(p).__name__ for p in self.parts)

    @property
    def quadratic(self):
        """Whether the strain is quadratic in e (every part keeps it so)."""
        return all(p.quadratic for p in self.parts)

    @property
    def min_numba(self):
        return max(p.min_numba for p in self.parts)

    @property
    def has_compiled_form(self):
        return all(p.compiled is not None for p in self.parts)

    def prepare(self, mesh, tables):
        """Every part's state-independent data (a list, one entry per part)."""
        return [p.prepare(mesh, tables) for p in self.parts]

    def strain(self, tables, data, e_el):
        """E (e, q, 6) and dE (e, q, 6, 16, 3) at the points of ``tables``."""
        u = e_el - tables.e0_el
        E = dE = None
        for p, d in zip(self.parts, data):
            E, dE = p.strain(tables, d, u, E, dE)
        return E, dE

    def geometric(self, tables, data, e_el, S_w):
        """sum_q S_w : d^2 E / de de per element (e, 16, 16)."""
        return self._sum("geometric", tables, data, e_el, S_w)

    def geometric_full(self, tables, data, e_el, S_w):
        """The parts' full (e, 48, 48) geometric terms (strains not quadratic in e), or None."""
        return self._sum("geometric_full", tables, data, e_el, S_w)

    def _sum(self, method, tables, data, e_el, S_w):
        u = e_el - tables.e0_el
        K = None
        for p, d in zip(self.parts, data):
            k = getattr(p, method)(tables, d, u, S_w)
            if k is not None:
                K = k if K is None else K + k
        return K

    def increment(self, tables, data, e_el, phis):
        """Linearised strain dE/de . phi (m, e, q, 6) for directions phis (m, e, 16, 3)."""
        u = e_el - tables.e0_el
        out = np.zeros((len(phis),) + tables.dV.shape + (6,))
        for p, d in zip(self.parts, data):
            if p.increment(tables, d, u, phis, out) is None:  # contract the full variation
                dE = self.strain(tables, data, e_el)[1]
                dE = dE.reshape(dE.shape[:3] + (-1,))
                return np.einsum("eqIm,pem->peqI", dE, phis.reshape(len(phis), len(e_el), -1), optimize=True)
        return out

    def enhanced_modes(self, points):
        """Gamma (q, 6, n_a) of every part's enhanced modes (n_a = 0 for none)."""
        modes = [g for g in (p.enhanced_modes(points) for p in self.parts) if g is not None]
        if not modes:
            return np.zeros((len(points), 6, 0))
        return np.concatenate(modes, axis=2)

    def compiled(self, tables, data):
        """The compiled stage data (ancf.kernels.stages), every part's in order."""
        from ..kernels.stages import chain
        stages = [p.compiled(tables, d) for p, d in zip(self.parts, data)]
        return chain([s for s in stages if s is not NO_STAGE])
