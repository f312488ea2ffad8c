"""Matplotlib figures (imported lazily; the Agg back end, files only)."""
import numpy as np


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path):
    from .io.atomic import atomic_path
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    _plt().close(fig)


#: meshes with more elements per side than this are drawn without element edges (they would
#: darken the plan view); their outline is drawn
MESH_LINES_UP_TO = 8


def _grid_size(n_elements):
    """Parametric points per element side for drawing: ~48 cells across the plate, 3..9."""
    return int(np.clip(np.ceil(48 / np.sqrt(n_elements)) + 1, 3, 9))


class _Sampled:
    """The plate sampled at g x g parametric points of every element, the points shared by
    neighbouring elements merged: reference mid-surface points ``X`` (n, 3), ``triangles``
    (m, 3) over them, the element-edge and boundary polylines (point indices), and the fields
    of a coordinate vector ``phi`` at the points (:meth:`mode`)."""

    def __init__(self, model):
        from .basis import effective_shape
        self.model = model
        mesh = model.mesh
        g = self.g = _grid_size(mesh.n_elements)
        s = np.linspace(-1, 1, g)
        XI, ETA = np.meshgrid(s, s)  # [row = eta, column = xi]
        self._S = {z: effective_shape(mesh, np.column_stack([XI.ravel(), ETA.ravel(), np.full(XI.size, z)]))
                   for z in (-1.0, 0.0, 1.0)}  # (e, g*g, 16) and their d/d(xi, eta, zeta): r = S e (Eq. 3)
        X = self._map(model.e0, 0.0)
        J = self._map(model.e0, 0.0, derivative=True)[:, :2, :2]  # d(x, y)/d(xi, eta) at the points
        self._inv_J = np.linalg.pinv(J)  # (a plate seen edge-on in plan: no gradient)
        size = float(np.ptp(X[:, :2], axis=0).max())
        key = np.round(X / (1e-9 * max(size, 1e-300))).astype(np.int64)
        _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
        self._first = first
        self.X = X[first]
        self.size = size
        idx = inverse.ravel().reshape(mesh.n_elements, g, g)
        a, b, c, d = idx[:, :-1, :-1], idx[:, :-1, 1:], idx[:, 1:, 1:], idx[:, 1:, :-1]
        self.triangles = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3),
                                         np.stack([a, c, d], -1).reshape(-1, 3)])
        # element sides (eta = -1, xi = 1, eta = 1, xi = -1), each once; the boundary: sides of one element
        sides = {}
        for el in range(mesh.n_elements):
            nodes = mesh.elements[el]
            for k, line in enumerate((idx[el, 0, :], idx[el, :, -1], idx[el, -1, ::-1], idx[el, ::-1, 0])):
                edge = tuple(sorted((nodes[k], nodes[(k + 1) % 4])))
                sides.setdefault(edge, []).append(line)
        self.boundary = [v[0] for v in sides.values() if len(v) == 1]
        self.per_side = float(np.sqrt(mesh.n_elements))
        # element edges, and inside coarse meshes parametric lines: about 4 cells per plate side
        self.lines = [v[0] for v in sides.values()]
        step = max(1, (g - 1) // max(1, round(4 / self.per_side)))
        for j in range(step, g - 1, step):
            self.lines += [row for row in idx[:, j, :]] + [col for col in idx[:, :, j]]
        self._finder = None

    def mode(self, phi):
        """Fields of ``phi`` at the points (dict, per unit of phi): ``u`` (n, 3) the mid-surface
        displacement [m], ``rz`` (n, 3) the change of the fibre vector r_z = (u_top - u_bottom) / H,
        ``gamma`` (n, 2) the transverse shear angles (gamma_xz, gamma_yz) = rz_(x, y) + grad w,
        the linearised engineering shear strains at the mid-surface [rad]."""
        phi = np.asarray(phi, dtype=float)[:len(self.model.e0)]
        u = {z: self._map(phi, z)[self._first] for z in self._S}  # r is linear in e
        rz = (u[1.0] - u[-1.0]) / self.model.mesh.thickness
        dw = self._map(phi, 0.0, derivative=True)[:, 2, :2]  # dw/d(xi, eta)
        grad_w = np.einsum("pa,pac->pc", dw, self._inv_J)[self._first]
        return {"u": u[0.0], "rz": rz, "gamma": rz[:, :2] + grad_w}

    def _map(self, e, zeta, derivative=False):
        """r = S e at the points (n, 3), or with ``derivative`` dr/d(xi, eta, zeta) (n, 3, 3)."""
        S, dS = self._S[zeta]
        ee = self.model.dofmap.gather(e)
        if derivative:
            return np.einsum("epka,ekc->epca", dS, ee).reshape(-1, 3, 3)
        return np.einsum("epk,ekc->epc", S, ee).reshape(-1, 3)

    def along(self, A, B, fields, n=161):
        """Values of ``fields`` (each (n_points, c)) along the reference segment A-B: the arc
        length s (k,) [m] from A and the fields (k, c), linearly interpolated on the triangles;
        the longest run of samples inside the plate (None if fewer than 3)."""
        import matplotlib.tri as mtri
        if self._finder is None:
            self._tri = mtri.Triangulation(self.X[:, 0], self.X[:, 1], self.triangles)
            try:
                self._finder = self._tri.get_trifinder()
            except RuntimeError:  # the plate overlaps itself seen from above: no straight section
                self._finder = False
        if self._finder is False:
            return None
        A, B = np.asarray(A, float), np.asarray(B, float)
        t = np.linspace(0.0, 1.0, n)
        P = A + t[:, None] * (B - A)
        inside = self._finder(P[:, 0], P[:, 1]) >= 0
        if inside.sum() < 3:
            return None
        runs = np.split(np.arange(n), np.flatnonzero(np.diff(inside.astype(int))) + 1)
        run = max((r for r in runs if inside[r[0]]), key=len)
        if len(run) < 3:
            return None
        out = []
        for f in fields:
            cols = [mtri.LinearTriInterpolator(self._tri, f[:, c], trifinder=self._finder)(P[run, 0], P[run, 1])
                    for c in range(f.shape[1])]
            out.append(np.column_stack([np.ma.filled(c, np.nan) for c in cols]))
        return t[run] * np.linalg.norm(B - A), out


def _candidate_sections(X):
    """Straight section lines across the plate's reference bounding box in plan: (name,
    start, end, kind, partner) with kind "edge", "middle" or "diagonal" and partner the index of
    the opposite edge / the other diagonal (twisting modes are drawn along both)."""
    (x0, y0), (x1, y1) = X[:, :2].min(axis=0), X[:, :2].max(axis=0)
    ex, ey = 1e-7 * (x1 - x0), 1e-7 * (y1 - y0)
    xm, ym = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    return [(f"edge y = {y0:.3g}", (x0, y0 + ey), (x1, y0 + ey), "edge", 2),
            (f"y = {ym:.3g}", (x0, ym), (x1, ym), "middle", None),
            (f"edge y = {y1:.3g}", (x0, y1 - ey), (x1, y1 - ey), "edge", 0),
            (f"edge x = {x0:.3g}", (x0 + ex, y0), (x0 + ex, y1), "edge", 5),
            (f"x = {xm:.3g}", (xm, y0), (xm, y1), "middle", None),
            (f"edge x = {x1:.3g}", (x1 - ex, y0), (x1 - ex, y1), "edge", 3),
            ("a diagonal", (x0 + ex, y0 + ey), (x1 - ex, y1 - ey), "diagonal", 7),
            ("the other diagonal", (x0 + ex, y1 - ey), (x1 - ex, y0 + ey), "diagonal", 6)]


#: what the lower panel of each mode class shows (see :func:`mode_section`)
SECTION_VIEWS = {"bending": "side", "rigid": "side", "twisting": "twist", "transverse shear": "shear",
                 "in-plane": "plan", "thickness": "thickness"}


def mode_section(sampled, fields, kind="bending"):
    """The section that shows a mode (``fields`` from :meth:`_Sampled.mode`) of class ``kind``
    and what to draw along it (dict): ``view`` "side" (bending: the line along which w varies
    most, w drawn), "twist" (twisting: the edge or diagonal along which w varies most and the
    opposite one, w along both), "shear" (transverse shear: the line along which the shear
    angle gamma = delta r_z . t + dw/ds, the fibres' rotation relative to the mid-surface
    normal, varies most; gamma drawn, not w), "plan" (in-plane: the edge whose in-plane
    displacement across it is largest, seen from above) or "thickness" (the thickness change
    H delta r_z . n); ``name``, ``start``, ``end``, ``s`` [m], ``values`` (k, c) and for
    "twist" ``partner`` (name, s, values, start, end). The first line (edges and middles
    before diagonals) within 10 % of the largest variation is taken."""
    u, rz, gamma = fields["u"], fields["rz"], fields["gamma"]
    view = SECTION_VIEWS.get(kind, "side")
    n = np.array([0.0, 0.0, 1.0])
    H = sampled.model.mesh.thickness
    cands = _candidate_sections(sampled.X)
    found = {}
    for i, (name, A, B, where, partner) in enumerate(cands):
        if (view == "twist" and where == "middle") or (view == "plan" and where != "edge"):
            continue  # twisting: edges and diagonals; in-plane: the outline
        got = sampled.along(A, B, (u, rz, gamma))
        if got is None:
            continue
        s, (uu, rr, gg) = got
        t = np.r_[np.subtract(B, A), 0.0]
        t /= np.linalg.norm(t)
        m = np.cross(n, t)
        w = uu @ n
        if view == "shear":
            values = (gg @ t[:2])[:, None]
        elif view == "plan":
            values = np.column_stack([uu @ t, uu @ m])
        elif view == "thickness":
            values = (H * (rr @ n))[:, None]
        else:
            values = w[:, None]
        found[i] = (name, s, values, A, B, float(np.ptp(values[:, -1])))  # plan: across the line
    if not found:
        return None
    top = max(f[5] for f in found.values())
    best = min(i for i, f in found.items() if f[5] >= 0.9 * top)  # edges and middles before diagonals
    name, s, values, A, B, _ = found[best]
    out = {"view": view, "name": name, "s": s, "values": values, "start": A, "end": B}
    if view == "twist":
        p = cands[best][4]
        if p in found:
            out["partner"] = found[p]
        else:
            got = sampled.along(cands[p][1], cands[p][2], (u,))
            if got is not None:
                out["partner"] = (cands[p][0], got[0], (got[1][0] @ n)[:, None], cands[p][1], cands[p][2], 0.0)
    return out


def _draw_section(ax, sec):
    """The lower panel: ``sec`` from :func:`mode_section`, in a strip of height 0.32 x width
    (equal aspect: shapes and angles as drawn), amplitudes normalised (a mode's scale is free)."""
    from matplotlib.collections import LineCollection
    s, v, view = sec["s"], sec["values"], sec["view"]
    L = max(float(s[-1] - s[0]), 1e-300)
    x = s - s[0]
    hv = 0.035 * L  # drawn half thickness (exaggerated)
    amp = 0.09 * L
    ax.plot([0, L], [0, 0], color="0.55", lw=0.7, ls="--")
    if view in ("side", "twist", "thickness"):
        scale = max(float(np.abs(v).max()), 1e-300)
        if view == "thickness":
            mid = np.zeros_like(x)
            half = hv * (1 + 0.6 * v[:, 0] / scale)
            ax.plot([0, L], [hv, hv], color="0.55", lw=0.7, ls="--")
            ax.plot([0, L], [-hv, -hv], color="0.55", lw=0.7, ls="--")
        else:
            if view == "twist" and "partner" in sec:
                scale = max(scale, float(np.abs(sec["partner"][2]).max()))
            mid = amp * v[:, 0] / scale
            half = np.full_like(x, hv)
        ax.plot(x, mid + half, color="tab:green", lw=1.3)
        ax.plot(x, mid - half, color="tab:green", lw=1.3)
        if view == "twist" and "partner" in sec:
            ps, pv = sec["partner"][1], sec["partner"][2]
            ax.plot(ps - ps[0], amp * pv[:, 0] / scale, color="tab:orange", lw=1.3, ls="--")
        what = {"side": "w", "twist": "w", "thickness": "thickness change"}[view] + " along"
    elif view == "shear":
        g = v[:, 0] / max(float(np.abs(v).max()), 1e-300)
        ax.plot([0, L], [hv, hv], color="tab:green", lw=1.3)
        ax.plot([0, L], [-hv, -hv], color="tab:green", lw=1.3)
        k = np.linspace(0, len(x) - 1, 17).round().astype(int)
        tilt = np.tan(np.radians(35.0)) * g[k] * 1.6 * hv  # +-35 degrees at the largest |gamma|
        segs = np.stack([np.column_stack([x[k] - tilt, -1.6 * hv + 0 * x[k]]),
                         np.column_stack([x[k] + tilt, 1.6 * hv + 0 * x[k]])], axis=1)
        ax.add_collection(LineCollection(segs, colors="tab:purple", linewidths=1.1))
        what = "fibres' shear angle along"
    else:  # plan: the line seen from above, displaced in its plane
        scale = max(float(np.abs(v).max()), 1e-300)
        xd, yd = x + amp * v[:, 0] / scale, amp * v[:, 1] / scale
        ax.plot(xd, yd, color="k", lw=1.1)
        k = np.linspace(0, len(x) - 1, 17).round().astype(int)
        ax.add_collection(LineCollection(np.stack([np.column_stack([x[k], 0 * x[k]]),
                                                   np.column_stack([xd[k], yd[k]])], axis=1),
                                         colors="0.35", linewidths=0.6))
        what = "in-plane displacement of"
    ax.set_xlim(-0.12 * L, 1.12 * L)
    ax.set_ylim(-0.2 * L, 0.2 * L)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    title = f"{what} {sec['name']}"
    if view == "twist" and "partner" in sec:
        title += f"\nand {sec['partner'][0]} (dashed)"
    ax.set_title(title, fontsize=7)


def mode_figure(modal, indices, labels=None, amplitude=0.12, columns=4, classes=None):
    """The figure of :func:`mode_panel` (returned, not saved). Drawn with one collection per
    kind of line and panel, so that its cost does not grow with the number of elements."""
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    import matplotlib.tri as mtri
    plt = _plt()
    model = modal.model
    smp = _Sampled(model)
    size = smp.size
    if classes is None:
        classes = getattr(modal, "classes", None)
    mesh_lines = smp.per_side <= MESH_LINES_UP_TO
    n = len(indices)
    rows = int(np.ceil(n / columns))
    height = 4.3 * rows + 1.0
    fig = plt.figure(figsize=(3.3 * columns, height))
    gs = fig.add_gridspec(2 * rows, columns, height_ratios=[3.0, 1.3] * rows, hspace=0.6, wspace=0.2,
                          top=1 - 0.35 / height, bottom=0.85 / height)
    cmap = plt.get_cmap("coolwarm")
    X = smp.X
    views = set()
    for k, i in enumerate(indices):
        row, col = divmod(k, columns)
        fields = smp.mode(modal.shapes[:, i])
        u = fields["u"]
        umax = max(float(np.abs(u).max()), 1e-300)
        R = X + (amplitude * size / umax) * u
        ax = fig.add_subplot(gs[2 * row, col])
        tri = mtri.Triangulation(R[:, 0], R[:, 1], smp.triangles)
        ax.tripcolor(tri, u[:, 2] / umax, cmap=cmap, vmin=-1, vmax=1, shading="gouraud")
        if mesh_lines:
            ax.add_collection(LineCollection([R[line, :2] for line in smp.lines], colors="0.25",
                                             linewidths=0.3, alpha=0.45))
        ax.add_collection(LineCollection([X[line, :2] for line in smp.boundary], colors="0.45",
                                         linewidths=0.8, linestyles="--"))
        ax.add_collection(LineCollection([R[line, :2] for line in smp.boundary], colors="k", linewidths=0.8))
        kind = classes[i] if classes is not None else "bending"
        sec = mode_section(smp, fields, kind)
        if sec is not None:
            ax.add_collection(LineCollection([np.array([sec["start"], sec["end"]])] +
                                             ([np.array(sec["partner"][3:5])] if "partner" in sec else []),
                                             colors=["tab:green", "tab:orange"], linewidths=1.6, linestyles=":"))
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(labels[k] if labels else f"mode {i + 1}", fontsize=8)
        ax2 = fig.add_subplot(gs[2 * row + 1, col])
        if sec is not None:
            _draw_section(ax2, sec)
            views.add(sec["view"])
        else:
            ax2.set_axis_off()
            ax2.set_title("no section (the plate seen from above overlaps itself,\nor no straight line crosses it)",
                          fontsize=7)
    handles = [Line2D([], [], color="0.45", ls="--", lw=0.8, label="undeformed outline"),
               Line2D([], [], color="k", lw=0.8, label="deformed outline, seen from above")]
    if mesh_lines:
        handles.append(Line2D([], [], color="0.25", lw=0.3, alpha=0.45, label="element edges (and grid lines)"))
    handles += [Patch(facecolor=cmap(0.9), label="w > 0 (up)"), Patch(facecolor=cmap(0.1), label="w < 0 (down)"),
                Line2D([], [], color="tab:green", ls=":", lw=1.6, label="section line (panel below)")]
    if views & {"side", "twist", "thickness"}:
        handles.append(Line2D([], [], color="tab:green", lw=1.3,
                              label="top / bottom in the section (thickness and amplitude exaggerated)"))
    if "twist" in views:
        handles.append(Line2D([], [], color="tab:orange", ls="--", lw=1.3, label="mid-line along the opposite line"))
    if "shear" in views:
        handles.append(Line2D([], [], color="tab:purple", lw=1.1, label="fibres, tilted by their shear angle"))
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=8, frameon=False)
    return fig


def mode_panel(modal, indices, path, labels=None, amplitude=0.12, columns=4, classes=None):
    """Figure-2-like panel, two views per mode (0-based ``indices``): the mid-surface seen from
    above, deformed in its plane and coloured by the transverse displacement w (in-plane modes
    distort the outline; element edges drawn up to MESH_LINES_UP_TO elements per side), and
    below it the section that shows the mode's class (``classes``, default ``modal.classes``,
    else bending; :func:`mode_section`). One legend for the figure."""
    _save(mode_figure(modal, indices, labels, amplitude, columns, classes), path)


#: how the group keys of a convergence plot are written in its legend
LABELS = {"h_over_l": "H/L", "nu": "nu", "element": ""}


def convergence(rows, path, x="mesh", y="normalized", group=("element", "h_over_l"), title="", ylabel="",
                reference=1.0, reference_label="reference", ylim=None):
    """Convergence plot: ``y`` against ``x`` (log2 axis), one line per ``group``; the legend sits
    beside the axes so that it hides no point."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8.2, 4.4))
    keys = sorted({tuple(r[g] for g in group) for r in rows})
    for key in keys:
        sel = [r for r in rows if tuple(r[g] for g in group) == key and r[y] is not None]
        if not sel:
            continue
        label = ", ".join(f"{LABELS.get(g, g)} = {v}" if LABELS.get(g, g) else str(v) for g, v in zip(group, key))
        ax.plot([r[x] for r in sel], [r[y] for r in sel], "o-", ms=4, label=label)
    if reference is not None:
        ax.axhline(reference, color="k", lw=0.8, ls="--", label=reference_label)
    ax.set_xscale("log", base=2)
    xs = sorted({r[x] for r in rows})
    ax.set_xticks(xs)
    ax.set_xticklabels([str(v) for v in xs])
    ax.set_xlabel("mesh n (n x n elements)")
    ax.set_ylabel(ylabel or y)
    if ylim is not None:
        ax.set_ylim(*ylim)
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    fig.tight_layout()
    _save(fig, path)


#: the total energy is called conserved when its balance error is below this fraction of the
#: largest energy in the history
CONSERVED = 1e-6


def energy_label(hist):
    """Legend of the total energy, from the data: its balance error max |E(t) - E(0)| [J] and
    whether that is below CONSERVED times the largest energy (kinetic, strain, ...) reached."""
    total = np.asarray(hist.total_energy)
    err = float(np.abs(total - total[0]).max())
    scale = max(float(np.abs(v).max()) for v in hist.energy.values())
    if err <= CONSERVED * scale:
        return f"total (conserved: balance error {err:.2g} J)"
    return f"total (balance error {err:.2g} J = {100 * err / max(scale, 1e-300):.2g} % of the largest energy)"


def energies(hist, path, title=""):
    """Energy history: kinetic, strain, potential, external work and the total, labelled with
    its balance error (:func:`energy_label`)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    en = hist.energy
    for k in ("kinetic", "strain", "potential", "external_work", "dissipated"):
        if np.any(en[k]):
            ax.plot(hist.t, en[k], label=k)
    ax.plot(hist.t, hist.total_energy, "k--", label=energy_label(hist))
    ax.set_xlabel("t [s]")
    ax.set_ylabel("energy [J]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, path)


def trajectory(xyz, path, title="", t=None):
    """Trajectory of a point: its path in 3D and its x, y, z histories (against ``t`` [s], or
    the stored step), with few, readable ticks."""
    from matplotlib.ticker import MaxNLocator
    plt = _plt()
    xyz = np.asarray(xyz)
    fig = plt.figure(figsize=(9.0, 4.4))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    ax.plot(xyz[:, 0], xyz[:, 1], xyz[:, 2])
    ax.scatter(*xyz[0], color="g", label="start")
    ax.scatter(*xyz[-1], color="r", label="end")
    for axis, name in ((ax.xaxis, "x"), (ax.yaxis, "y"), (ax.zaxis, "z")):
        axis.set_major_locator(MaxNLocator(4))
    ax.tick_params(labelsize=7, pad=1)
    ax.set_xlabel("x [m]", fontsize=8, labelpad=2)
    ax.set_ylabel("y [m]", fontsize=8, labelpad=2)
    ax.set_zlabel("z [m]", fontsize=8, labelpad=2)
    ax.legend(fontsize=8, loc="upper left")
    ax2 = fig.add_subplot(1, 2, 2)
    tt = np.arange(len(xyz)) if t is None else np.asarray(t)
    for c, name in enumerate("xyz"):
        ax2.plot(tt, xyz[:, c], label=name)
    ax2.set_xlabel("t [s]" if t is not None else "stored step")
    ax2.set_ylabel("position [m]")
    ax2.yaxis.set_major_locator(MaxNLocator(6))
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    _save(fig, path)


def load_displacement(rows, path, title="Load-displacement curve"):
    """|u| of a node against the load factor."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.5, 4.0))
    ax.plot([r["u"] for r in rows], [r["mesh"] for r in rows], "o-", label=rows[0]["element"] if rows else "")
    ax.set_xlabel("|u| [m]")
    ax.set_ylabel("load factor")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, path)
