"""Bad input raises scanfit's exceptions, which are also Python's ValueError/RuntimeError, with the
library's message."""

import numpy as np
import pytest

import scanfit


def test_the_hierarchy():
    assert issubclass(scanfit.Error, RuntimeError)
    for error in (scanfit.InputError, scanfit.TopologyError):
        assert issubclass(error, scanfit.Error) and issubclass(error, ValueError)
    assert issubclass(scanfit.FitError, scanfit.Error) and not issubclass(scanfit.FitError, ValueError)


def test_arrays_of_the_wrong_shape_or_type():
    with pytest.raises(scanfit.InputError, match=r"points: expected an N x 3 array of numbers, got \(10, 2\)"):
        scanfit.smooth(np.zeros((10, 2), dtype=np.float32))
    with pytest.raises(ValueError, match="points: expected a numpy array"):
        scanfit.smooth(object())
    with pytest.raises(scanfit.InputError, match="points: row 3 is not finite"):
        points = np.random.default_rng(1).random((50, 3), dtype=np.float32)
        points[3, 1] = np.nan
        scanfit.smooth(points)
    points = np.random.default_rng(2).random((50, 3), dtype=np.float32)
    with pytest.raises(scanfit.InputError, match=r"faces: face 1: face index 50 out of range \(50 vertices\)"):
        scanfit.smooth(scanfit.Scan(points, faces=np.array([[0, 1, 2], [3, 4, 50]])))
    with pytest.raises(scanfit.InputError, match="faces: expected an M x 3 array of integer vertex indices"):
        scanfit.smooth(scanfit.Scan(points, faces=np.zeros((4, 3), dtype=np.float64)))
    with pytest.raises(scanfit.InputError, match="normals: 10 rows for 50 points"):
        scanfit.smooth(scanfit.Scan(points, normals=np.zeros((10, 3))))
    with pytest.raises(scanfit.InputError, match=r"attributes\['w'\]: expected 50 numbers"):
        scanfit.write(scanfit.Scan(points, attributes={"w": np.zeros(3)}), "unused.ply")


def test_parameters_out_of_range_carry_the_library_message():
    points = np.random.default_rng(3).random((200, 3), dtype=np.float32)
    with pytest.raises(scanfit.InputError, match="^smooth: order must be 1 to 4, not 7$"):
        scanfit.smooth(points, order=7)
    with pytest.raises(scanfit.InputError, match="smooth: width: 'wide' is not a length"):
        scanfit.smooth(points, width="wide")
    with pytest.raises(scanfit.InputError, match="the mesh method needs a mesh"):
        scanfit.segment(points, method="mesh")
    with pytest.raises(scanfit.InputError, match="unknown surface type 'torus'"):
        scanfit.fit(points, region=np.zeros(200, dtype=np.int32), types="plane,torus")
    with pytest.raises(scanfit.InputError, match="render: unknown mode 'zebra'"):
        scanfit.render(points, mode="zebra")
    with pytest.raises(scanfit.InputError, match="no region ids"):
        scanfit.fit(points)
    with pytest.raises(scanfit.InputError, match="unknown kind|kind"):
        scanfit.generate("teapot")


def test_files(tmp_path):
    missing = tmp_path / "missing.ply"
    with pytest.raises(scanfit.InputError, match="missing.ply"):
        scanfit.read(missing)
    bad = tmp_path / "bad.xyz"
    bad.write_text("1 2 3\n4 five 6\n")
    with pytest.raises(scanfit.InputError, match=r"bad.xyz: line 2"):
        scanfit.read(bad)
    with pytest.raises(scanfit.InputError, match="surfaces.json"):
        scanfit.stitch(np.zeros((10, 3), dtype=np.float32), tmp_path / "surfaces.json", region=np.zeros(10, dtype=int))
