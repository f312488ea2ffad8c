"""VTK output of mechanisms for ParaView: rigid bodies as boxes with their frame axes, joints
as points carrying their reaction force and torque, beside the plate surfaces of
:mod:`ancf.io.vtk`; one ``.pvd`` collection with three parts per time (plate, bodies, joints)."""
import os

import numpy as np

from .atomic import atomic_path, write_text

#: the 8 corners of the unit box [-1/2, 1/2]^3 in VTK hexahedron order
_CORNERS = 0.5 * np.array([[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1],
                           [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]], dtype=float)


def body_geometry(mech, q):
    """Points and cells of the bodies at q: per body a box of its ``size`` (8 points, one
    hexahedron) and three frame axes from the centre of mass (lines of 0.75 times the largest
    edge). Returns (points, hexahedra, lines, cell data)."""
    pts, hexes, lines, body_hex, body_line, axis_line = [], [], [], [], [], []
    for i, b in enumerate(mech.bodies):
        qb = mech.body_coordinates(b, q)
        r, A = qb[:3], qb[3:].reshape(3, 3).T
        base = sum(len(p) for p in pts)
        pts.append(r + (_CORNERS * b.size) @ A.T)
        hexes.append(base + np.arange(8))
        body_hex.append(i)
        ell = 0.75 * max(b.size.max(), 1e-12)
        axes = [r] + [r + ell * A[:, k] / max(np.linalg.norm(A[:, k]), 1e-300) for k in range(3)]
        pts.append(np.array(axes))
        for k in range(3):
            lines.append([base + 8, base + 9 + k])
            body_line.append(i)
            axis_line.append(k + 1)
    if not pts:
        return np.zeros((0, 3)), np.zeros((0, 8), dtype=np.int64), np.zeros((0, 2), dtype=np.int64), {}
    data = {"body": [np.array(body_hex), np.array(body_line)], "axis": [np.zeros(len(body_hex)), np.array(axis_line)]}
    return np.vstack(pts), np.array(hexes), np.array(lines), data


def write_bodies_vtu(mech, path, q):
    """The bodies at q as one .vtu (hexahedra and frame lines; cell data ``body``, ``axis``:
    0 for the box, 1-3 for a_1..a_3)."""
    import meshio
    pts, hexes, lines, data = body_geometry(mech, q)
    cells = [("hexahedron", hexes), ("line", lines)] if len(hexes) else [("vertex", np.zeros((1, 1), dtype=np.int64))]
    if not len(hexes):
        pts, data = np.zeros((1, 3)), {"body": [np.array([-1])], "axis": [np.array([-1])]}
    with atomic_path(path) as tmp:
        meshio.write(tmp, meshio.Mesh(pts, cells, cell_data=data), file_format="vtu")


def write_joints_vtu(mech, path, q, lam, t=0.0):
    """The joints at q as points (the joint point on side b) with point data ``joint`` (index),
    ``reaction_force`` [N] and ``reaction_torque`` [N m] (what side a exerts on side b)."""
    import meshio
    pts = mech.joint_points(q)
    reactions = mech.reactions(q, lam, t) if mech.joints else {}
    F = np.array([reactions[j][0] for j in mech.joints]).reshape(-1, 3)
    T = np.array([reactions[j][1] for j in mech.joints]).reshape(-1, 3)
    if not len(pts):
        pts, F, T, idx = np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 3)), np.array([-1])
    else:
        idx = np.arange(len(pts))
    cells = [("vertex", np.arange(len(pts))[:, None])]
    mesh = meshio.Mesh(pts, cells, point_data={"joint": idx, "reaction_force": F, "reaction_torque": T})
    with atomic_path(path) as tmp:
        meshio.write(tmp, mesh, file_format="vtu")


def write_mechanism_series(mech, folder, name, times, qs, lams, refine=4, linear=False):
    """Plate, bodies and joints at every time: ``folder/name.pvd`` (parts 0, 1, 2) and three
    .vtu files per time; returns the .pvd path (``linear``: the plate's linearised strains and
    stresses)."""
    from .vtk import SurfaceGrid, write_vtu
    os.makedirs(folder, exist_ok=True)
    grid = SurfaceGrid(mech.plate, refine)
    n_p = mech.n_plate
    entries = []
    for k, (t, q, lam) in enumerate(zip(times, qs, lams)):
        files = (f"{name}_plate_{k:05d}.vtu", f"{name}_bodies_{k:05d}.vtu", f"{name}_joints_{k:05d}.vtu")
        write_vtu(mech.plate, os.path.join(folder, files[0]), q[:n_p], grid=grid, linear=linear)
        write_bodies_vtu(mech, os.path.join(folder, files[1]), q)
        write_joints_vtu(mech, os.path.join(folder, files[2]), q, lam, t)
        for part, f in enumerate(files):
            entries.append(f'    <DataSet timestep="{t:.9g}" group="" part="{part}" file="{f}"/>')
    pvd = os.path.join(folder, f"{name}.pvd")
    write_text(pvd, '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
               + "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n")
    return pvd
