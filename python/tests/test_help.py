"""Every function documents itself: signature with defaults, units, what it returns."""

import pydoc

import pytest

import scanfit

FUNCTIONS = ["read", "write", "generate", "smooth", "analyze", "segment", "fit", "stitch", "reconstruct", "export", "render",
             "distance_to_truth", "normal_angle_error", "adjusted_rand_index", "purity", "debug_positions_address",
             "to_open3d", "from_open3d"]


@pytest.mark.parametrize("name", FUNCTIONS)
def test_help_shows_the_signature_and_what_comes_back(name):
    text = pydoc.render_doc(getattr(scanfit, name), renderer=pydoc.plaintext)
    doc = getattr(scanfit, name).__doc__
    assert doc.startswith(name + "("), doc[:80]
    assert doc.split("\n")[0] in text
    assert len(doc) > 150


def test_the_stages_name_units_and_defaults():
    doc = scanfit.smooth.__doc__
    for words in ("width=None", "order=2", "iterations=2", "model units", "degrees", "Default 6x", "max_displacement"):
        assert words in doc
    assert "G0" in scanfit.segment.__doc__ and "radians" in scanfit.segment.__doc__
    assert "(height, width, 3) uint8" in scanfit.render.__doc__
    for name in ("Scan", "Result", "Error", "InputError"):
        assert getattr(scanfit, name).__doc__
    assert "smooth" in scanfit.__doc__
