"""Figure 2 of the paper: eigenmodes of one free element (1 x 1 x 0.01 m, nu 0.3, rho 7850).

The paper numbers the elastic modes only (rigid-body modes excluded): with that numbering its
modes 28, 31 and 42 are the in-plane, transverse-shear and thickness modes it describes.
"""
from ..materials import Material
from ..mesh import rectangle
from ..model import Model

#: the paper's statement: elastic mode number -> class
PAPER_CLASSES = {28: "in-plane", 31: "transverse shear", 42: "thickness"}


#: elastic modes of one free element (48 coordinates, 6 rigid-body modes)
ONE_ELEMENT = 42


def run(element="P48", lx=1.0, ly=1.0, thickness=0.01, E=210e9, nu=0.3, rho=7850.0, nx=1, ny=1, k=None):
    """The k lowest elastic modes of the free plate (default as many as one element has, 42:
    all of them for the paper's single element) and its rigid-body modes."""
    mesh = rectangle(lx, ly, nx, ny, thickness)
    model = Model(mesh, Material(E, nu, rho), element=element)
    k = k or min(ONE_ELEMENT, model.n_dof - 6)
    return model.solve_modes(k)


def describe(nx=1, ny=1, k=None):
    """One line: what :func:`run` solves (for progress output)."""
    n_dof = 12 * (nx + 1) * (ny + 1)
    k = k or min(ONE_ELEMENT, n_dof - 6)
    return f"eigen-solve: the {k} lowest elastic modes of the free {nx} x {ny} plate ({n_dof} coordinates)"


def table_rows(modal):
    rows = modal.rows()
    elastic = 0
    for r in rows:
        if r["class"] != "rigid":
            elastic += 1
            r["elastic_index"] = elastic
        else:
            r["elastic_index"] = None
    return rows


def format_table(rows):
    lines = ["| mode | elastic mode | omega [rad/s] | f [Hz] | class | paper |", "|---|---|---|---|---|---|"]
    for r in rows:
        paper = PAPER_CLASSES.get(r["elastic_index"], "")
        lines.append(f"| {r['index']} | {r['elastic_index'] or ''} | {r['omega']:.6g} | {r['hz']:.6g} | "
                     f"{r['class']} | {paper} |")
    return "\n".join(lines)


def panel_indices(modal, n_first=9):
    """The first ``n_first`` elastic modes and the paper's 28, 31, 42 (0-based indices, labels)."""
    idx = list(range(modal.n_rigid, min(modal.n_rigid + n_first, len(modal.omega))))
    for m in PAPER_CLASSES:
        if modal.n_rigid + m - 1 < len(modal.omega):
            idx.append(modal.n_rigid + m - 1)
    labels = [f"elastic mode {i - modal.n_rigid + 1}: {modal.classes[i]}\n{modal.hz[i]:.4g} Hz" for i in idx]
    return idx, labels
