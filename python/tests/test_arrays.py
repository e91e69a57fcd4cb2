"""numpy in without a copy where the layout allows it, converted once where it does not; numpy out
owning the library's memory."""

import gc

import numpy as np
import pytest

import scanfit


def cloud(n=3000, seed=4):
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-1.0, 1.0, size=(n, 2))
    z = 0.1 * np.sin(3 * xy[:, 0]) + 0.002 * rng.standard_normal(n)
    return np.column_stack([xy, z]).astype(np.float32)


def test_float32_points_reach_the_library_in_place():
    points = cloud()
    assert scanfit.debug_positions_address(points) == points.ctypes.data
    scan = scanfit.Scan(points)
    assert scan.points is points
    assert scanfit.debug_positions_address(scan) == points.ctypes.data
    before = points.copy()
    scanfit.smooth(scan)
    np.testing.assert_array_equal(points, before)  # read, never written


def test_read_only_points_are_used_in_place_too():
    points = cloud()
    points.flags.writeable = False
    assert scanfit.debug_positions_address(points) == points.ctypes.data
    assert scanfit.smooth(points).points.shape == points.shape


def test_float64_points_are_converted_once_and_give_the_float32_result():
    points = cloud().astype(np.float64)
    assert scanfit.debug_positions_address(points) != points.ctypes.data
    scan = scanfit.Scan(points)  # converted here, once; the stages then use the Scan's array in place
    assert scan.points.dtype == np.float32 and scan.points.flags.c_contiguous
    assert scanfit.debug_positions_address(scan) == scan.points.ctypes.data
    from64 = scanfit.smooth(points)
    from32 = scanfit.smooth(points.astype(np.float32))
    np.testing.assert_array_equal(from64.points, from32.points)
    assert "converted to float32 once" in scanfit.smooth.__doc__


def test_other_layouts_are_converted():
    points = cloud()
    strided = np.asfortranarray(points)
    assert scanfit.debug_positions_address(strided) != strided.ctypes.data
    every_other = points[::2]
    np.testing.assert_array_equal(scanfit.smooth(every_other).points, scanfit.smooth(every_other.copy()).points)
    assert scanfit.smooth(points.tolist(), iterations=1).points.shape == points.shape


def test_results_own_their_memory():
    result = scanfit.smooth(cloud())
    points, displacement = result.points, result.displacement
    assert points.dtype == np.float32 and points.shape == (3000, 3) and points.flags.c_contiguous
    assert not points.flags.owndata and type(points.base).__name__ == "PyCapsule"
    assert points.flags.writeable
    del result
    gc.collect()
    assert np.isfinite(points).all() and np.isfinite(displacement).all()
    points[0] = 0.0  # the array's own memory


def test_a_scan_keeps_the_borrowed_points_alive_while_the_library_reads_them():
    scan = scanfit.Scan(cloud())
    address = scan.points.ctypes.data
    smoothed = scanfit.smooth(scan)
    scan.points = cloud(seed=5)  # the old array may go now
    gc.collect()
    assert scan.points.ctypes.data != address
    assert smoothed.scan.points is smoothed.points


def test_faces_of_any_integer_type():
    mesh = scanfit.generate("panel", n=5000, mesh=True).scan
    for dtype in (np.int32, np.int64, np.uint32):
        faces = mesh.faces.astype(dtype)
        result = scanfit.smooth(scanfit.Scan(mesh.points, faces=faces), iterations=1)
        assert result.input == {"points": len(mesh), "faces": len(faces)}


def test_attributes_round_trip_through_a_file(tmp_path):
    points = cloud(200)
    attributes = {
        "label": np.arange(200, dtype=np.int64) % 3,  # numpy's default integers become PLY int
        "weight": np.linspace(0, 1, 200, dtype=np.float64),
        "flag": np.arange(200) % 2 == 0,
        "grey": np.full(200, 7, dtype=np.uint8),
    }
    path = tmp_path / "cloud.ply"
    scanfit.write(scanfit.Scan(points, attributes=attributes), path)
    back = scanfit.read(path)
    np.testing.assert_array_equal(back.points, points)
    assert back.attributes["label"].dtype == np.int32
    np.testing.assert_array_equal(back.attributes["label"], attributes["label"])
    np.testing.assert_array_equal(back.attributes["weight"], attributes["weight"])
    assert back.attributes["flag"].dtype == np.uint8 and back.attributes["flag"].sum() == 100
    assert back.attributes["grey"].dtype == np.uint8
    assert back.normals is None and back.faces is None and not back.is_mesh


def test_a_mesh_round_trips_through_every_format(tmp_path, small_panel):
    for extension in ("ply", "obj", "off", "stl"):
        path = tmp_path / f"panel.{extension}"
        scanfit.write(small_panel.scan, path)
        back = scanfit.read(str(path))
        assert back.is_mesh and len(back.faces) == len(small_panel.scan.faces), extension
