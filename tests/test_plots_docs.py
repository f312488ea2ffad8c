"""Pictures and progress output: mode panels drawn with a bounded number of artists whatever
the mesh, each mode class shown by the section that shows it, progress lines for modal runs
and output writing (silenced by --quiet), labels that state what the data say."""
import os

import numpy as np
import pytest

import ancf
from ancf import plot
from ancf.cli.main import main


def free_plate_modes(n, k=4, element="P48"):
    mesh = ancf.rectangle(1.0, 1.0, n, n, 0.01)
    return ancf.Model(mesh, ancf.Material(2.1e11, 0.3, 7850.0), element=element).solve_modes(k)


def drawn_figure(monkeypatch, modal, indices, **kw):
    """The figure mode_panel saves (kept open to count its artists)."""
    kept = []
    monkeypatch.setattr(plot, "_save", lambda fig, path: kept.append(fig))
    plot.mode_panel(modal, indices, "unused.png", **kw)
    assert len(kept) == 1
    return kept[0]


def artists(ax):
    return {"lines": len(ax.lines), "collections": len(ax.collections), "patches": len(ax.patches),
            "images": len(ax.images)}


def polylines(ax):
    """Number of polylines drawn in the axes' line collections."""
    from matplotlib.collections import LineCollection
    return sum(len(c.get_segments()) for c in ax.collections if isinstance(c, LineCollection))


def test_mode_panel_artists_do_not_grow_with_the_mesh(monkeypatch):
    """2 x 2 and 16 x 16 free plates: each axes holds at most a few lines and collections (one
    collection per kind of line, not one line per element), the same bound for both meshes;
    the 16 x 16 plan view draws no element edges (only outlines and the section line)."""
    counts = {}
    for n in (2, 16):
        modal = free_plate_modes(n, k=3)
        fig = drawn_figure(monkeypatch, modal, [modal.n_rigid, modal.n_rigid + 1, modal.n_rigid + 2])
        counts[n] = [artists(ax) for ax in fig.axes]
        for c in counts[n]:
            assert c["lines"] <= 6 and c["collections"] <= 5 and c["patches"] <= 1, (n, c)
        plan = fig.axes[0]
        if n == 16:
            # outline before and after (4 x 16 element sides each) and at most 2 section lines
            assert polylines(plan) <= 2 * 4 * 16 + 2
        else:
            assert polylines(plan) > 2 * 4 * 2 + 2  # element edges and grid lines drawn
        fig.clf()
    assert [sum(c["lines"] for c in counts[2])] == [sum(c["lines"] for c in counts[16])]


def test_twisting_mode_section_shows_opposite_edges_turning_against_each_other():
    """The free plate's first elastic mode (twisting): its section runs along an edge and is
    drawn with the opposite edge; w changes sign along each, in opposite senses."""
    modal = free_plate_modes(2, k=1)
    i = modal.n_rigid
    assert modal.classes[i] == "twisting"
    smp = plot._Sampled(modal.model)
    sec = plot.mode_section(smp, smp.mode(modal.shapes[:, i]), modal.classes[i])
    assert sec["view"] == "twist" and sec["name"].startswith("edge")
    w, wp = sec["values"][:, 0], sec["partner"][2][:, 0]
    assert w[0] * w[-1] < 0 and wp[0] * wp[-1] < 0 and w[0] * wp[0] < 0
    np.testing.assert_allclose(wp, -w, atol=1e-6 * np.abs(w).max())  # the mode's symmetry


def test_transverse_shear_section_draws_the_shear_angle_of_the_fibres():
    """The one element's first transverse-shear mode: its panel draws the fibres' shear angle
    gamma = delta r_z . t + dw/ds along the section (not w), and gamma matches the engineering
    transverse shear strain of the element (ancf.postprocess.evaluate, linearised) at the
    section's points within 3 % of its largest value."""
    from ancf import postprocess
    modal = free_plate_modes(1, k=12)
    i = modal.classes.index("transverse shear")
    smp = plot._Sampled(modal.model)
    phi = modal.shapes[:, i]
    sec = plot.mode_section(smp, smp.mode(phi), "transverse shear")
    assert sec["view"] == "shear"
    twist = plot.mode_section(smp, smp.mode(modal.shapes[:, modal.n_rigid]), "twisting")
    assert twist["view"] == "twist"  # the two classes get different panels
    A, B = np.asarray(sec["start"]), np.asarray(sec["end"])
    t = (B - A) / np.linalg.norm(B - A)
    P = A + sec["s"][:, None] * t
    eps = 1e-7 / np.abs(phi).max()
    E = postprocess.evaluate(modal.model, modal.model.e0 + eps * phi, 0, 2 * P[:, 0] - 1, 2 * P[:, 1] - 1, 0.0)
    gamma = (E["strain"][:, 4] * t[0] + E["strain"][:, 3] * t[1]) / eps  # [.., yz, xz, ..] engineering
    g = sec["values"][:, 0]
    assert np.abs(g).max() > 0.1 * np.abs(gamma).max()
    np.testing.assert_allclose(g, gamma, atol=0.03 * np.abs(gamma).max())


def test_mode_panel_draws_buckling_modes_and_a_mechanism(tmp_path):
    """The panel takes the modes of a mechanism (body coordinates after the plate's) and any
    result with model and shapes (buckling modes have no classes: drawn as bending)."""
    mesh = ancf.rectangle(1.0, 0.1, 8, 1, 0.01)
    model = ancf.Model(mesh, ancf.Material(2.1e11, 0.3, 7850.0))
    model.fix(mesh.edge("x0"), "all")
    body = model.add_body(ancf.RigidBody(5.0, (0.05, 0.3, 0.3), position=(1.0, 0.05, 0.0)))
    for k in mesh.edge("x1"):
        model.add_joint("fixed", body, int(k))
    modal = model.solve_modes(2)
    plot.mode_panel(modal, [0, 1], tmp_path / "mech.png")
    assert (tmp_path / "mech.png").stat().st_size > 5000
    buckling = type("Buckled", (), {"model": model, "shapes": modal.shapes})()
    plot.mode_panel(buckling, [0], tmp_path / "buckled.png")
    assert (tmp_path / "buckled.png").stat().st_size > 5000


def test_mode_panel_of_a_panel_rolled_beyond_a_half_circle(monkeypatch):
    """Seen from above a 270-degree panel overlaps itself: no straight section is drawn (said
    in the panel's title), the plan view still is."""
    mesh = ancf.cylindrical_panel(0.3, 1.5 * np.pi, 1.0, 12, 2, 0.01)
    modal = ancf.Model(mesh, ancf.Material(2.1e11, 0.3, 7850.0)).solve_modes(1)
    fig = drawn_figure(monkeypatch, modal, [modal.n_rigid])
    assert fig.axes[1].get_title().startswith("no section") and len(fig.axes[0].collections) >= 3


def _modal_case(tmp_path):
    path = tmp_path / "modal.toml"
    path.write_text('title = "modes"\n[geometry]\ntype = "rectangle"\nlx = 1.0\nly = 1.0\nnx = 2\nny = 2\n'
                    'thickness = 0.01\n[material]\nE = 2.1e11\nnu = 0.3\nrho = 7850\n'
                    '[analysis]\ntype = "modal"\nmodes = 2\n')
    return str(path)


def test_modal_run_prints_progress_lines_and_quiet_silences_them(tmp_path, capsys):
    case = _modal_case(tmp_path)
    assert main(["run", case, "--out", str(tmp_path / "out")]) == 0
    err = capsys.readouterr().err
    assert "eigen-solve for the 2 lowest modes of 108 coordinates" in err
    assert "eigen-solve done" in err
    assert "writing 8 mode shapes as a VTK series" in err and "drawing 2 modes: modes.png" in err
    assert main(["run", case, "--out", str(tmp_path / "out2"), "--quiet"]) == 0
    assert capsys.readouterr().err == ""


def test_modes_command_prints_progress_lines_and_quiet_silences_them(tmp_path, capsys):
    png = tmp_path / "m.png"
    assert main(["modes", "--nx", "2", "--ny", "2", "-k", "3", "--png", str(png)]) == 0
    out, err = capsys.readouterr()
    assert "eigen-solve: the 3 lowest elastic modes of the free 2 x 2 plate (108 coordinates)" in err
    assert "eigen-solve done" in err and f"drawing 3 modes: {png}" in err
    assert "| 7 | 1 |" in out and err.count("\n") == 3
    assert main(["modes", "--nx", "2", "--ny", "2", "-k", "3", "--quiet"]) == 0
    assert capsys.readouterr().err == ""


def test_static_run_reports_writing_its_outputs(tmp_path, capsys):
    case = tmp_path / "static.toml"
    case.write_text('title = "static"\n[geometry]\ntype = "rectangle"\nlx = 1.0\nly = 0.5\nnx = 2\nny = 1\n'
                    'thickness = 0.01\n[material]\nE = 1e9\nnu = 0.3\nrho = 1000\n[[constraints]]\nedge = "x0"\n'
                    'fix = "all"\n[[loads]]\ntype = "point"\nnode = 2\nforce = [0, 0, -1]\n'
                    '[analysis]\ntype = "static"\nsteps = 2\n')
    assert main(["run", str(case), "--out", str(tmp_path / "out")]) == 0
    err = capsys.readouterr().err
    assert "writing 2 load steps as a VTK series" in err and "writing result.vtu" in err
    assert "drawing load_displacement.png" in err


def test_figure2_default_is_the_modes_of_one_element():
    """`ancf modes` without -k solves 42 elastic modes (all of one element, as its help says),
    also on a finer mesh (not every mode of it)."""
    from ancf.studies import figure2
    modal = figure2.run(nx=2, ny=2)
    assert len(modal.omega) - modal.n_rigid == 42


class _History:
    """The parts of a TimeHistory that plot.energies reads."""

    def __init__(self, t, **energy):
        self.t = np.asarray(t, float)
        self.energy = {k: np.asarray(energy.get(k, 0 * self.t), float)
                       for k in ("kinetic", "strain", "potential", "external_work", "dissipated")}
        en = self.energy
        self.total_energy = en["kinetic"] + en["strain"] + en["potential"] - en["external_work"] + en["dissipated"]


def _legend(monkeypatch, hist):
    kept = []
    monkeypatch.setattr(plot, "_save", lambda fig, path: kept.append(fig))
    plot.energies(hist, "unused.png")
    return [t.get_text() for t in kept[0].axes[0].get_legend().get_texts()]


def test_energy_plot_states_the_balance_error_of_the_data(monkeypatch):
    """An exchange of 2.28 J that loses 0.0096 J (the deployed panel's numbers) is not called
    conserved: the legend gives the error and its share of the largest energy; a history whose
    total stays within 1e-6 of it is."""
    t = np.linspace(0.0, 3.5, 71)
    bump = 2.28 * np.sin(np.pi * t / 3.5) ** 2
    lossy = _History(t, kinetic=bump - 0.0096 * t / 3.5, external_work=bump)
    text = [s for s in _legend(monkeypatch, lossy) if s.startswith("total")]
    assert text == ["total (balance error 0.0096 J = 0.42 % of the largest energy)"]
    exact = _History(t, kinetic=bump + 1e-9 * t / 3.5, external_work=bump)
    assert [s for s in _legend(monkeypatch, exact) if s.startswith("total")] == \
        ["total (conserved: balance error 1e-09 J)"]


ROOT = os.path.join(os.path.dirname(__file__), "..")


def _validation_script():
    import importlib.util
    spec = importlib.util.spec_from_file_location("multibody_validation",
                                                  os.path.join(ROOT, "examples", "multibody_validation.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _validation_table():
    """The header and the rows (cells) of docs/multibody.md's validation table."""
    with open(os.path.join(ROOT, "docs", "multibody.md"), encoding="utf-8") as fh:
        text = fh.read()
    section = text[text.index("## Validation"):text.index("## Benchmarks")]
    lines = [line for line in section.splitlines() if line.startswith("|")]
    return lines[:2], [[c.strip() for c in line.strip().strip("|").split("|")] for line in lines[2:]]


def test_multibody_validation_doc_lists_the_rows_of_its_script():
    """docs/multibody.md's table has the script's header and one row per problem the script
    computes, in its order (no row the script does not print, none left out)."""
    script = _validation_script()
    header, rows = _validation_table()
    assert header == script.HEADER
    assert [r[0] for r in rows] == [name for name, _ in script.PROBLEMS]
    assert all(len(r) == 5 for r in rows)


@pytest.mark.slow  # the script's thirteen problems, dynamics included: about a minute
def test_multibody_validation_doc_shows_the_values_the_script_prints():
    """Each row of the doc's table: the value, the exact one and the tolerance the script gives
    (relative rows to the 6 digits printed, 1e-5; round-off rows, exact value 0: both below the
    tolerance)."""
    script = _validation_script()
    _, rows = _validation_table()
    for (name, ours, ref, tol), cells in zip(script.rows(), rows):
        assert cells[0] == name and float(cells[4]) == tol
        if ref:
            assert float(cells[1]) == pytest.approx(ours, rel=1e-5)
            assert float(cells[2]) == pytest.approx(ref, rel=1e-5)
            assert abs(ours / ref - 1) <= tol
        else:
            assert abs(ours) <= tol and abs(float(cells[1])) <= tol and float(cells[2]) == 0
