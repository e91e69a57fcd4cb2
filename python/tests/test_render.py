"""Pictures to an array and to a PNG."""

import numpy as np
import pytest

import scanfit


def test_a_picture_as_an_array_and_a_file(tmp_path, small_panel):
    path = tmp_path / "zebra.png"
    picture = scanfit.render(small_panel.scan, path, mode="reflection", width=320, height=240)
    image = picture.image
    assert image.shape == (240, 320, 3) and image.dtype == np.uint8
    assert picture.covered_pixels > 0.2 * 320 * 240
    background = image[0, 0]
    assert (image != background).any(axis=2).sum() >= picture.covered_pixels * 0.9
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and picture.file == str(path)
    assert picture.quantity and len(picture.light_direction) == 3


def test_colour_modes_read_the_scans_attributes(small_panel):
    analyzed = scanfit.analyze(small_panel.scan)
    curvature = scanfit.render(analyzed.scan, mode="curvature", width=200, height=150, no_legend=True)
    assert curvature.range > 0 and curvature.image.shape == (150, 200, 3)
    with pytest.raises(scanfit.InputError, match="region"):
        scanfit.render(small_panel.scan, mode="regions", width=200, height=150)
