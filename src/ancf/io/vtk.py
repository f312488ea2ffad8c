"""VTK output for ParaView: the plate's bottom and top surfaces evaluated with the shape
functions (``refine`` x ``refine`` quads per element), with displacement, Green strain,
second Piola-Kirchhoff stress (local plate frame, Voigt order xx yy zz yz xz xy) and the von
Mises stress as point data."""
import os

import numpy as np

from .atomic import atomic_path, write_text


class SurfaceGrid:
    """Output points on zeta = -1 and +1 of every element, built once per model."""

    def __init__(self, model, refine=4):
        from ..basis import Tables
        self.model = model
        s = np.linspace(-1, 1, refine + 1)
        X, Y = np.meshgrid(s, s)
        n1 = refine + 1
        ne = model.mesh.n_elements
        self.tables, quads, base = [], [], 0
        i, j = np.meshgrid(np.arange(refine), np.arange(refine))
        q = (j * n1 + i).ravel()
        local = np.stack([q, q + 1, q + n1 + 1, q + n1], axis=1)
        for zeta in (-1.0, 1.0):
            pts = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, zeta)])
            self.tables.append(Tables(model.mesh, points=pts))
            quads.append((local[None, :, :] + (base + np.arange(ne) * n1 * n1)[:, None, None]).reshape(-1, 4))
            base += ne * n1 * n1
        self.quads = np.vstack(quads)

    def fields(self, e):
        """Points (n, 3) and point data for configuration e."""
        from ..postprocess import von_mises
        model = self.model
        e_el = model.dofmap.gather(e)
        e0_el = model.dofmap.gather(model.e0)
        pts, disp, strain, stress = [], [], [], []
        for t in self.tables:
            r = np.einsum("eqk,ekc->eqc", t.S, e_el).reshape(-1, 3)
            r0 = np.einsum("eqk,ekc->eqc", t.S, e0_el).reshape(-1, 3)
            E, S = model.element.stresses(t, e_el, model.D, model.element.prepare(model.mesh, t))
            pts.append(r)
            disp.append(r - r0)
            strain.append(E.reshape(-1, 6))
            stress.append(S.reshape(-1, 6))
        S = np.vstack(stress)
        return np.vstack(pts), {"displacement": np.vstack(disp), "green_strain": np.vstack(strain),
                                "pk2_stress": S, "von_mises": von_mises(S)}


def write_vtu(model, path, e, refine=4, grid=None, point_data=None):
    """One .vtu file of configuration e (atomically)."""
    import meshio
    grid = grid or SurfaceGrid(model, refine)
    pts, data = grid.fields(e)
    data.update(point_data or {})
    mesh = meshio.Mesh(pts, [("quad", grid.quads)], point_data=data)
    with atomic_path(path) as tmp:
        meshio.write(tmp, mesh, file_format="vtu")


def write_series(model, folder, name, times, es, refine=4):
    """One .vtu per time (or step, or mode) and a .pvd collection; returns the .pvd path."""
    os.makedirs(folder, exist_ok=True)
    grid = SurfaceGrid(model, refine)
    entries = []
    for k, (t, e) in enumerate(zip(times, es)):
        fname = f"{name}_{k:05d}.vtu"
        write_vtu(model, os.path.join(folder, fname), e, grid=grid)
        entries.append(f'    <DataSet timestep="{t:.9g}" group="" part="0" file="{fname}"/>')
    pvd = os.path.join(folder, f"{name}.pvd")
    write_text(pvd, '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
               + "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n")
    return pvd
