"""VTK output for ParaView: the plate's top and bottom surfaces evaluated with the shape
functions (``refine`` x ``refine`` quads per element), displacement as point data."""
import os

import numpy as np

from .atomic import atomic_path, write_text


def surface_grid(model, e, refine=4):
    """Points (n, 3), displacements (n, 3) and quads (m, 4) of the mid, top and bottom surfaces."""
    from ..postprocess import positions
    s = np.linspace(-1, 1, refine + 1)
    X, Y = np.meshgrid(s, s)
    pts, disp, quads = [], [], []
    base = 0
    ne = model.mesh.n_elements
    for zeta in (-1.0, 1.0):
        p = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, zeta)])
        r = positions(model, e, p).reshape(-1, 3)
        r0 = positions(model, model.e0, p).reshape(-1, 3)
        pts.append(r)
        disp.append(r - r0)
        n1 = refine + 1
        i, j = np.meshgrid(np.arange(refine), np.arange(refine))
        q = (j * n1 + i).ravel()
        local = np.stack([q, q + 1, q + n1 + 1, q + n1], axis=1)
        quads.append((local[None, :, :] + (base + np.arange(ne) * n1 * n1)[:, None, None]).reshape(-1, 4))
        base += ne * n1 * n1
    return np.vstack(pts), np.vstack(disp), np.vstack(quads)


def write_vtu(model, path, e, refine=4, point_data=None):
    import meshio
    pts, disp, quads = surface_grid(model, e, refine)
    data = {"displacement": disp}
    data.update(point_data or {})
    mesh = meshio.Mesh(pts, [("quad", quads)], point_data=data)
    with atomic_path(path) as tmp:
        meshio.write(tmp, mesh, file_format="vtu")


def write_series(model, folder, name, times, es, refine=4):
    """One .vtu per time and a .pvd collection; returns the .pvd path."""
    os.makedirs(folder, exist_ok=True)
    entries = []
    for k, (t, e) in enumerate(zip(times, es)):
        fname = f"{name}_{k:05d}.vtu"
        write_vtu(model, os.path.join(folder, fname), e, refine)
        entries.append(f'    <DataSet timestep="{t:.9g}" group="" part="0" file="{fname}"/>')
    pvd = os.path.join(folder, f"{name}.pvd")
    write_text(pvd, '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
               + "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n")
    return pvd
