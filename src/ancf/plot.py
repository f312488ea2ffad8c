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


def mode_panel(modal, indices, path, labels=None, grid=9, amplitude=0.15, columns=4):
    """Figure-2-like panel: deformed top and bottom surfaces of the chosen modes (0-based)."""
    from .postprocess import positions
    plt = _plt()
    model = modal.model
    s = np.linspace(-1, 1, grid)
    X, Y = np.meshgrid(s, s)
    size = np.ptp(model.mesh.nodes[:, :2], axis=0).max()
    rows = int(np.ceil(len(indices) / columns))
    fig = plt.figure(figsize=(3.2 * columns, 3.0 * rows))
    for n, i in enumerate(indices):
        ax = fig.add_subplot(rows, columns, n + 1, projection="3d")
        phi = modal.shapes[:, i]
        u = phi.reshape(-1, 4, 3)[:, 0]
        scale = amplitude * size / max(np.abs(phi).max(), np.abs(u).max(), 1e-300)
        for zeta, color in ((1.0, "tab:blue"), (-1.0, "tab:orange")):
            pts = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, zeta)])
            r = positions(model, model.e0 + scale * phi, pts)  # (e, n, 3)
            for el in range(r.shape[0]):
                R = r[el].reshape(grid, grid, 3)
                ax.plot_wireframe(R[..., 0], R[..., 1], R[..., 2], color=color, linewidth=0.5)
        ax.set_title(labels[n] if labels else f"mode {i + 1}", fontsize=8)
        ax.set_axis_off()
        ax.set_box_aspect((1, 1, 0.5))
    fig.tight_layout()
    _save(fig, path)


def convergence(rows, path, x="mesh", y="normalized", group=("element", "h_over_l"), title="", ylabel="",
                reference=1.0):
    """Convergence plot: ``y`` against ``x`` (log2 axis), one line per ``group``."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.0, 4.2))
    keys = sorted({tuple(r[g] for g in group) for r in rows})
    for key in keys:
        sel = [r for r in rows if tuple(r[g] for g in group) == key and r[y] is not None]
        if not sel:
            continue
        ax.plot([r[x] for r in sel], [r[y] for r in sel], "o-",
                label=", ".join(f"{g} = {v}" if g != "element" else str(v) for g, v in zip(group, key)))
    if reference is not None:
        ax.axhline(reference, color="k", lw=0.8, ls="--")
    ax.set_xscale("log", base=2)
    ax.set_xlabel("mesh n (n x n elements)")
    ax.set_ylabel(ylabel or y)
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, path)


def energies(hist, path, title=""):
    """Energy history: kinetic, strain, potential, external work and the total."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    en = hist.energy
    for k in ("kinetic", "strain", "potential", "external_work", "dissipated"):
        if np.any(en[k]):
            ax.plot(hist.t, en[k], label=k)
    ax.plot(hist.t, hist.total_energy, "k--", label="total (conserved)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("energy [J]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, path)


def trajectory(xyz, path, title=""):
    """Trajectory of a point in 3D and its x, y, z histories."""
    plt = _plt()
    xyz = np.asarray(xyz)
    fig = plt.figure(figsize=(6.0, 4.5))
    ax = fig.add_subplot(projection="3d")
    ax.plot(xyz[:, 0], xyz[:, 1], xyz[:, 2])
    ax.scatter(*xyz[0], color="g", label="start")
    ax.scatter(*xyz[-1], color="r", label="end")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title(title)
    ax.legend(fontsize=8)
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
