"""The public API walkthrough in the package docstring runs as written."""
import doctest

import ancf


def test_package_docstring_walkthrough_runs():
    failures, tried = doctest.testmod(ancf, verbose=False)
    assert tried > 0 and failures == 0


def test_registry_lists_the_core_variants():
    assert {"P48", "P48ps"} <= set(ancf.element_names())
    import pytest
    with pytest.raises(ValueError, match="unknown"):
        ancf.Model(ancf.rectangle(1, 1, 1, 1, 0.01), ancf.Material(1e9, 0.3), element="Q9")
