"""The generated reference pages in docs/ are up to date with the schema and the parser."""
import glob
import os

import numpy as np
import pytest

from ancf.docs import pages

DOCS = os.path.join(os.path.dirname(__file__), "..", "docs")


@pytest.mark.parametrize("name", sorted(pages()))
def test_generated_reference_page_is_current(name):
    with open(os.path.join(DOCS, name), encoding="utf-8") as fh:
        committed = fh.read()
    assert committed == pages()[name], f"docs/{name} is stale: run `python -m ancf.docs docs`"


ROOT = os.path.join(os.path.dirname(__file__), "..")


def _python_blocks(name):
    import re
    with open(os.path.join(ROOT, name), encoding="utf-8") as fh:
        return re.findall(r"```python\n(.*?)```", fh.read(), flags=re.S)


#: every page with ```python blocks: the README and docs/*.md
DOC_FILES = [name for name in ["README.md"] + sorted(os.path.relpath(p, ROOT).replace(os.sep, "/")
                                                      for p in glob.glob(os.path.join(ROOT, "docs", "*.md")))
             if _python_blocks(name)]

#: pages whose blocks take too long for the default run (`pytest -m slow` runs them), and why
SLOW = {
    "docs/user-guide.md": "the 64 x 1 roll-up in 12 load steps, its modes and 500 pendulum steps: 1-2 min",
    "docs/multibody.md": "500 time steps of the welded mechanism (model.integrate(0.5, 1e-3)): 30-50 s",
}


def run_blocks(name):
    """Execute the page's python blocks in order in one namespace (in the current folder);
    returns a copy of the namespace after each block."""
    ns, after = {"__name__": "__doc_snippet__"}, []
    for i, code in enumerate(_python_blocks(name)):
        exec(compile(code, f"{name}, python block {i + 1}", "exec"), ns)
        after.append(dict(ns))
    return after


def _table_value(name, row_start, column=1):
    """A number of the page's markdown table row that starts with ``row_start``."""
    with open(os.path.join(ROOT, name), encoding="utf-8") as fh:
        rows = [line for line in fh if line.startswith("| " + row_start)]
    assert len(rows) == 1, f"{name}: no single table row starting {row_start!r}"
    return float(rows[0].split("|")[column + 1].split()[0])


def _readme(ns, out):
    """The strip rolls into a circle: the tip back at the clamp, displacement (-L, 0, 0),
    within the 0.2 % of L the README states."""
    ns = ns[-1]
    u = ns["result"].displacement(ns["mesh"].edge("x1")[0])
    assert np.linalg.norm(u - [-ns["L"], 0.0, 0.0]) < 2e-3 * ns["L"]
    assert "StaticResult(12 load steps" in out
    with open(os.path.join(ROOT, "README.md"), encoding="utf-8") as fh:
        text = fh.read()
    assert "(-1, 0, 0) m" in text and "within 0.2 % of L" in text


def _materials(ns, out):
    """The laminate plate is built, and the strip is steel where x < 0.5, rubber beyond."""
    ns = ns[-1]
    assert ns["model"].mesh.n_elements == 32
    mixed = ns["mixed"].materials
    centre = ns["mesh"].nodes[ns["mesh"].elements].mean(axis=1)[:, 0]
    laws = [mixed.laws[i] for i in mixed.index]
    assert [law is ns["steel"] for law in laws] == list(centre < 0.5)
    assert all(law is ns["rubber"] for law, x in zip(laws, centre) if x > 0.5)


def _multibody(ns, out):
    """The welded tip body deflects as the validation table's first row says (the same model);
    the VTK series is written."""
    ns = ns[-1]
    z = ns["static"].body_position(ns["tip"])[2]
    assert z == pytest.approx(_table_value("docs/multibody.md", "cantilever (16 x 1"), rel=1e-4)
    assert len(ns["modes"].omega) >= 3 and ns["hist"].constraint_residual.max() < 1e-9
    assert os.path.exists(os.path.join("out", "vtk", "welded.pvd"))


def _solvers(ns, out):
    """One step, then on to 0.5 s: the cantilever sags (gravity) and the history ends at 0.5 s."""
    ns = ns[-1]
    assert ns["it"].t == pytest.approx(0.5) and ns["history"].t[-1] == pytest.approx(0.5)
    tip = ns["mesh"].edge("x1")[0]
    assert ns["history"].positions(tip)[:, 2].min() < -1e-5


def _user_guide(ns, out):
    """Tutorial: the tip about (-0.9996, 0, 0) as the comment says; the located point on the tip
    edge moves like the tip nodes; the half plate's mid-span sag as stated (tests/test_symmetry.py
    checks it against the full plate); the pendulum's total energy conserved (trapezoidal rule)."""
    strip, post, symmetry, pendulum = ns
    sag = symmetry["half"].displacement(symmetry["mesh"].edge("x1")[0])
    ancf = symmetry["ancf"]  # the plate clamped at both ends, whose half the page models
    mesh = ancf.rectangle(2.0, 0.5, 6, 2, thickness=0.02)
    full = ancf.Model(mesh, ancf.Material(2e7, 0.3, 1000.0)).fix(mesh.edge("x0"), "all").fix(mesh.edge("x1"), "all")
    full.add_gravity()
    mid = full.solve_static(steps=2).displacement(mesh.nearest_node((1.0, 0.0, 0.0)))
    np.testing.assert_allclose(sag, mid, atol=1e-8 * abs(mid[2]))
    assert abs(sag[2]) > 0.05  # the stated sag of about 6 cm: beyond the linear range
    u = strip["result"].displacement(strip["tip"][0])
    np.testing.assert_allclose(u, [-0.9996, 0.0, 0.0], atol=5e-4)
    assert post["el"] == strip["mesh"].n_elements - 1 and abs(post["xi"] - 1.0) < 1e-9
    at = post["ancf"].postprocess.evaluate(strip["model"], strip["result"].e, post["el"], post["xi"], post["eta"],
                                           post["zeta"])
    # to 1e-5 of the 1 m the tip moves: the field itself varies across the width by ~1e-6 (the
    # discretisation's, nu = 0), so the point in the middle is not expected to match a corner closer
    np.testing.assert_allclose(at["displacement"][0], u, atol=1e-5)
    assert "StaticResult(12 load steps" in out
    hist = pendulum["hist"]
    E = hist.total_energy
    assert abs(E[-1] - E[0]) < 1e-6 * max(np.abs(v).max() for v in hist.energy.values())


#: what each page states about its blocks' results, checked after they ran
CHECKS = {"README.md": _readme, "docs/materials.md": _materials, "docs/multibody.md": _multibody,
          "docs/solvers.md": _solvers, "docs/user-guide.md": _user_guide}


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n in SLOW else n for n in DOC_FILES])
def test_every_python_block_of_the_docs_runs_as_shown(name, tmp_path, monkeypatch, capsys):
    """Each page's python blocks in order, sharing a namespace, in a fresh folder; then what
    the page states about the results (CHECKS)."""
    monkeypatch.chdir(tmp_path)
    ns = run_blocks(name)
    CHECKS[name](ns, capsys.readouterr().out)


def test_every_page_with_python_blocks_is_run_and_checked():
    """No page is left out silently: the pages found are the README and docs pages with python
    blocks, each has its check, and every slow page names its reason."""
    assert "README.md" in DOC_FILES and "docs/materials.md" in DOC_FILES
    assert set(CHECKS) == set(DOC_FILES)
    assert set(SLOW) <= set(DOC_FILES) and all(len(reason) > 10 for reason in SLOW.values())
