"""The generated reference pages in docs/ are up to date with the schema and the parser."""
import os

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


def test_readme_first_model_rolls_the_strip_into_a_circle(capsys):
    """The README's snippet as written: the tip comes back to the clamp, displacement (-L, 0, 0),
    within the 0.2 % of L the README states."""
    import numpy as np
    ns = {}
    exec(compile(_python_blocks("README.md")[0], "README.md", "exec"), ns)
    u = ns["result"].displacement(ns["mesh"].edge("x1")[0])
    assert np.linalg.norm(u - [-ns["L"], 0.0, 0.0]) < 2e-3 * ns["L"]
    assert "StaticResult(12 load steps" in capsys.readouterr().out
    with open(os.path.join(ROOT, "README.md"), encoding="utf-8") as fh:
        text = fh.read()
    assert "(-1, 0, 0) m" in text and "within 0.2 % of L" in text


@pytest.mark.slow
def test_user_guide_tutorial_runs_as_shown(tmp_path, monkeypatch, capsys):
    """The user guide's Python blocks in order (tutorial, post-processing after ``import ancf``),
    the strip closing into a circle and ancf.postprocess reachable from the package."""
    import numpy as np
    monkeypatch.chdir(tmp_path)
    blocks = _python_blocks("docs/user-guide.md")
    ns = {}
    for code in blocks[:2]:
        exec(compile(code, "docs/user-guide.md", "exec"), ns)
    u = ns["result"].displacement(ns["tip"][0])
    assert np.linalg.norm(u - [-1.0, 0.0, 0.0]) < 1e-3
    # the located point (1, 0.05, 0) on the tip edge moved like the tip nodes
    assert ns["el"] == ns["mesh"].n_elements - 1 and abs(ns["xi"] - 1.0) < 1e-9
    at = ns["ancf"].postprocess.evaluate(ns["model"], ns["result"].e, ns["el"], ns["xi"], ns["eta"], ns["zeta"])
    # to 1e-5 of the 1 m the tip moves: the field itself varies across the width by ~1e-6 (the
    # discretisation's, nu = 0), so the point in the middle is not expected to match a corner closer
    np.testing.assert_allclose(at["displacement"][0], u, atol=1e-5)
    assert "StaticResult(12 load steps" in capsys.readouterr().out
