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
