"""VTK output for ParaView: the bottom and top surface of every ply (one ply for a homogeneous
plate: the plate's bottom and top) evaluated with the shape functions (``refine`` x ``refine``
quads per element), with displacement, Green strain, second Piola-Kirchhoff stress (local plate
frame, Voigt order xx yy zz yz xz xy), the von Mises stress, and per ply the stress in the ply
frame (axis 1 along the ply's fibre angle, 3 the normal), the ply number and which face
(0 bottom, 1 top) as point data. For a linear result (``linear=True``) strain and stress are
the linearised ones, E_lin = dE/de|_e0 . (e - e0) and S = D_0 E_lin
(:meth:`ancf.elements.ElementSet.linear_stresses`); the field names stay."""
import os

import numpy as np

from ..solvers.checks import check_fields
from .atomic import atomic_path, write_text


def ply_frame(S, angle):
    """Voigt stresses S (..., 6) of the local frame in the frame turned by ``angle`` (...) [rad]
    about the normal: S' = Q^T S Q with Q = R_z(angle). [Pa]"""
    from ..kinematics import VOIGT, voigt_to_tensor
    c, s = np.cos(angle), np.sin(angle)
    Q = np.zeros(np.shape(angle) + (3, 3))
    Q[..., 0, 0], Q[..., 0, 1], Q[..., 1, 0], Q[..., 1, 1], Q[..., 2, 2] = c, -s, s, c, 1.0
    T = np.swapaxes(Q, -1, -2) @ voigt_to_tensor(S) @ Q
    return np.stack([T[..., i, j] for i, j in VOIGT], axis=-1)


class SurfaceGrid:
    """Output points on the faces of every ply of every element, bound once per model."""

    def __init__(self, model, refine=4):
        self.model = model
        s = np.linspace(-1, 1, refine + 1)
        X, Y = np.meshgrid(s, s)
        n1 = refine + 1
        i, j = np.meshgrid(np.arange(refine), np.arange(refine))
        q = (j * n1 + i).ravel()
        local = np.stack([q, q + 1, q + n1 + 1, q + n1], axis=1)
        mats = model.materials
        self.sheets, quads, base = [], [], 0  # (element indices, output ElementSet, ply, face)
        for k in np.unique(mats.index):
            els = np.flatnonzero(mats.index == k)
            parent = model.element_set if len(els) == model.mesh.n_elements else model.element_set_of(els)
            layers = model.element.law(mats.laws[k]).plies()
            for p, (_, z0, z1, _) in enumerate(layers):
                for face, zeta in ((0, z0), (1, z1)):
                    pts = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, zeta)])
                    self.sheets.append((els, parent.at_points(pts, plies=p), p, face))
                    quads.append((local[None, :, :] + (base + np.arange(len(els)) * n1 * n1)[:, None, None]).reshape(-1, 4))
                    base += len(els) * n1 * n1
        self.quads = np.vstack(quads)

    def fields(self, e, linear=False):
        """Points (n, 3) and point data for configuration e (``linear``: linearised strain and
        stress, for a linear analysis)."""
        from ..postprocess import von_mises
        model = self.model
        e_el = model.dofmap.gather(e)
        e0_el = model.dofmap.gather(model.e0)
        out = {k: [] for k in ("pts", "disp", "strain", "stress", "ply_stress", "ply", "face")}
        dalpha = {}  # linear: the enhanced parameters' change, once per parent set
        for els, s, p, face in self.sheets:
            t = s.tables
            x, x0 = e_el[els], e0_el[els]
            r = np.einsum("eqk,ekc->eqc", t.S, x).reshape(-1, 3)
            r0 = np.einsum("eqk,ekc->eqc", t.S, x0).reshape(-1, 3)
            if linear:
                if s.n_enhanced and id(s.parent) not in dalpha:
                    dalpha[id(s.parent)] = s.parent.enhanced_increment(x0, x - x0)
                E, S = s.linear_stresses(x, dalpha.get(id(s.parent)))
            else:
                E, S = s.stresses(x)
            out["pts"].append(r)
            out["disp"].append(r - r0)
            out["strain"].append(E.reshape(-1, 6))
            out["stress"].append(S.reshape(-1, 6))
            out["ply_stress"].append(ply_frame(S, s.laws.angle).reshape(-1, 6))
            out["ply"].append(np.full(len(r), p, dtype=np.int32))
            out["face"].append(np.full(len(r), face, dtype=np.int32))
        S = np.vstack(out["stress"])
        with np.errstate(over="ignore", invalid="ignore"):  # checked below
            vm = von_mises(S)
        pts = np.vstack(out["pts"])
        data = {"displacement": np.vstack(out["disp"]), "green_strain": np.vstack(out["strain"]),
                "pk2_stress": S, "von_mises": vm, "ply_stress": np.vstack(out["ply_stress"]),
                "ply": np.concatenate(out["ply"]), "face": np.concatenate(out["face"])}
        check_fields(model, {"positions": pts, **data}, "VTK output")
        return pts, data


def write_vtu(model, path, e, refine=4, grid=None, point_data=None, linear=None):
    """One .vtu file of configuration e (atomically); ``linear``: the linearised strain and
    stress of a linear analysis (default: True for the ``e`` of a linear result)."""
    import meshio
    if linear is None:  # the coordinates of a linear result say so (LinearState)
        linear = bool(getattr(e, "linear", False))
    grid = grid or SurfaceGrid(model, refine)
    pts, data = grid.fields(e, linear)
    data.update(point_data or {})
    mesh = meshio.Mesh(pts, [("quad", grid.quads)], point_data=data)
    with atomic_path(path) as tmp:
        meshio.write(tmp, mesh, file_format="vtu")


def write_series(model, folder, name, times, es, refine=4, linear=None):
    """One .vtu per time (or step, or mode) and a .pvd collection; returns the .pvd path
    (``linear``: linearised strains and stresses)."""
    os.makedirs(folder, exist_ok=True)
    grid = SurfaceGrid(model, refine)
    entries = []
    for k, (t, e) in enumerate(zip(times, es)):
        fname = f"{name}_{k:05d}.vtu"
        write_vtu(model, os.path.join(folder, fname), e, grid=grid, linear=linear)
        entries.append(f'    <DataSet timestep="{t:.9g}" group="" part="0" file="{fname}"/>')
    pvd = os.path.join(folder, f"{name}.pvd")
    write_text(pvd, '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
               + "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n")
    return pvd
