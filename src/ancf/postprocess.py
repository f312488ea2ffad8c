"""Post-processing: modal strain-energy split and mode classes."""
import numpy as np

from .errors import InputError

#: Voigt groups of the strain-energy split
IN_PLANE = [0, 1, 5]
SHEAR = [3, 4]
THICKNESS = [2]


def linearised_strains(model, phi, e=None):
    """Strain increments dE/de . phi at the quadrature points (with the change of condensed
    enhanced parameters). Shape: (e, q, 6), or (m, e, q, 6) for several shapes phi (n_dof, m)."""
    e_el = model.dofmap.gather(model.e0 if e is None else e)
    phi = np.asarray(phi)
    if phi.ndim == 1:
        phis = model.dofmap.gather(phi)
    else:
        phis = np.stack([model.dofmap.gather(p) for p in phi.T])
    return model.element_set.strain_increment(e_el, phis)


def _quadratic(d, D, idx=None):
    """1/2 d^T D d at every point, D (6, 6) or per point (e, q, 6, 6), over Voigt indices idx."""
    if idx is not None:
        d = d[..., idx]
        D = D[..., idx, :][..., idx]
    Dd = d @ D if D.ndim == 2 else np.einsum("eqIJ,...eqJ->...eqI", D, d)
    return 0.5 * (Dd * d).sum(axis=-1)


def _stiffness(model):
    D = model.element_set.laws.single
    return D if D is not None else model.element_set.laws.reference_stiffness()


def modal_strain_energy(model, phi, e=None):
    """Strain energy 1/2 int dE^T D_0 dE dV of the linearised strains of phi (or of each column
    of phi), D_0 the reference stiffness of each point. [J]"""
    d = linearised_strains(model, phi, e)
    return (_quadratic(d, _stiffness(model)) * model.tables.dV).sum(axis=(-1, -2))


def energy_split(model, phi, e=None):
    """Strain energy of a mode shape ``phi`` (linearised about e) split into membrane,
    bending (normal), twisting, transverse shear and thickness parts. [J per unit amplitude^2]

    In-plane strains are split into the thickness mean (membrane) and the rest (bending);
    the bending part into normal (E_xx, E_yy) and twisting (E_xy) contributions.
    """
    t = model.tables
    d = linearised_strains(model, phi, e)
    ne = d.shape[0]
    D = _stiffness(model)
    dV = t.dV
    # thickness mean of in-plane strains at each in-plane point: group q by (xi, eta)
    key = np.round(t.points[:, :2], 12)
    _, inv = np.unique(key, axis=0, return_inverse=True)
    inv = inv.ravel()
    mean = np.zeros((ne, inv.max() + 1, 6))
    wsum = np.zeros((ne, inv.max() + 1))
    np.add.at(mean, (slice(None), inv), d * dV[..., None])
    np.add.at(wsum, (slice(None), inv), dV)
    mean = mean / wsum[..., None]
    membrane = np.zeros_like(d)
    membrane[..., IN_PLANE] = mean[:, inv][..., IN_PLANE]
    bending = np.zeros_like(d)
    bending[..., IN_PLANE] = d[..., IN_PLANE] - membrane[..., IN_PLANE]
    twist = np.zeros_like(d)
    twist[..., 5] = bending[..., 5]
    normal_bending = bending - twist

    def energy(x, idx=None):
        return (_quadratic(x, D, idx) * dV).sum()

    return {
        "membrane": energy(membrane, IN_PLANE),
        "bending": energy(normal_bending, IN_PLANE),
        "twisting": energy(twist, IN_PLANE),
        "transverse shear": energy(d, SHEAR),
        "thickness": energy(d, THICKNESS),
    }


_CLASS_OF = {"membrane": "in-plane", "bending": "bending", "twisting": "twisting",
             "transverse shear": "transverse shear", "thickness": "thickness"}


def classify_modes(modal):
    """Class of every mode by its dominant strain-energy part; rigid-body modes first."""
    out = []
    for i in range(modal.shapes.shape[1]):
        if modal.rigid[i]:
            out.append("rigid")
            continue
        parts = energy_split(modal.model, modal.shapes[:, i], modal.e)
        out.append(_CLASS_OF[max(parts, key=parts.get)])
    return out


def positions(model, e, points):
    """Positions r = sum_k S_k e_k at parametric ``points`` (n, 3) of every element. Shape: (e, n, 3) [m]"""
    from .basis import effective_shape
    S, _ = effective_shape(model.mesh, np.asarray(points, dtype=float))
    return np.einsum("epk,ekc->epc", S, model.dofmap.gather(e))


def von_mises(S):
    """von Mises equivalent of Voigt stresses [xx, yy, zz, yz, xz, xy]. Shape: (..., 6) -> (...) [Pa]"""
    sxx, syy, szz, syz, sxz, sxy = np.moveaxis(S, -1, 0)
    return np.sqrt(0.5 * ((sxx - syy) ** 2 + (syy - szz) ** 2 + (szz - sxx) ** 2)
                   + 3.0 * (syz ** 2 + sxz ** 2 + sxy ** 2))


def evaluate(model, e, element, xi, eta, zeta=0.0, linear=None):
    """Position, displacement, strain and 2nd Piola-Kirchhoff stress at parametric points
    (xi, eta, zeta) of one element (strain and stress in the local plate frame, Voigt).

    ``e``: a configuration (n_dof,) or a result with ``e`` (a StaticResult); ``linear``: the
    linearised strain E_lin = dE/de|_e0 . (e - e0) and S = D_0 E_lin of a linear analysis
    instead of the Green strain (default: True for a linear result and for its ``e``, a
    :class:`~ancf.results.LinearState`, else False).
    Returns a dict of arrays of shape (n, 3), (n, 3), (n, 6), (n, 6), (n,) for von Mises.
    """
    if linear is None:  # a linear result, or its coordinates (LinearState)
        linear = bool(getattr(e, "linear", False))
    e = getattr(e, "e", e)
    xi, eta, zeta = np.broadcast_arrays(*(np.atleast_1d(np.asarray(a, dtype=float)) for a in (xi, eta, zeta)))
    element = int(element)
    if not 0 <= element < model.mesh.n_elements:
        raise InputError(f"element {element}: does not exist (0..{model.mesh.n_elements - 1})")
    pts = np.column_stack([xi.ravel(), eta.ravel(), zeta.ravel()])
    s = model.element_set_of([element]).at_points(pts)
    t = s.tables
    dofs = model.dofmap.dofs[element]
    e_el = np.asarray(e)[dofs].reshape(1, 16, 3)
    e0_el = model.e0[dofs].reshape(1, 16, 3)
    r = np.einsum("eqk,ekc->qc", t.S, e_el)
    r0 = np.einsum("eqk,ekc->qc", t.S, e0_el)
    E, S = s.stresses(e_el, linear=linear)
    return {"position": r, "displacement": r - r0, "strain": E[0], "stress": S[0], "von_mises": von_mises(S[0])}


def locate(model, point, tol=1e-9, iterations=30):
    """(element, xi, eta, zeta) of a reference point (x, y, z): Newton inversion of the
    reference map r_bar(xi) in every element, the first that contains the point."""
    from .basis import effective_shape
    X = np.asarray(point, dtype=float)
    mesh = model.mesh
    e0 = model.dofmap.gather(model.e0)
    p = np.zeros((mesh.n_elements, 3))
    for _ in range(iterations):
        S, dS = effective_shape(mesh, p[:, None, :])  # each element at its own guess
        r = np.einsum("ek,ekc->ec", S[:, 0], e0)
        J = np.einsum("eka,ekc->eca", dS[:, 0], e0)
        dp = np.linalg.solve(J, (X - r)[..., None])[..., 0]
        p = np.clip(p + dp, -3, 3)
        if np.abs(dp).max() < 1e-13:
            break
    inside = np.all(np.abs(p) <= 1 + tol * 1e3, axis=1)
    if not inside.any():
        raise InputError(f"point {X.tolist()}: outside the reference plate")
    k = int(np.flatnonzero(inside)[0])
    return k, float(p[k, 0]), float(p[k, 1]), float(p[k, 2])

