"""To Open3D's geometry and back, where open3d is installed (Debian: python3-open3d)."""

import numpy as np
import pytest

import scanfit

o3d = pytest.importorskip("open3d", reason="open3d is not installed (Debian: python3-open3d); round trip not tested")


def test_a_mesh_round_trips(small_panel):
    analyzed = scanfit.analyze(small_panel.scan).scan  # with red green blue
    mesh = scanfit.to_open3d(analyzed)
    assert isinstance(mesh, o3d.geometry.TriangleMesh)
    assert len(mesh.vertices) == len(analyzed) and len(mesh.triangles) == len(analyzed.faces)
    back = scanfit.from_open3d(mesh)
    np.testing.assert_array_equal(back.points, analyzed.points)  # float32 -> float64 -> float32 is exact
    np.testing.assert_array_equal(back.faces, analyzed.faces)
    np.testing.assert_array_equal(back.normals, analyzed.normals)
    for channel in ("red", "green", "blue"):
        np.testing.assert_array_equal(back.attributes[channel], analyzed.attributes[channel])


def test_a_cloud_round_trips_and_open3d_clouds_feed_the_stages(small_panel):
    cloud = scanfit.to_open3d(scanfit.Scan(small_panel.scan.points, normals=small_panel.scan.normals))
    assert isinstance(cloud, o3d.geometry.PointCloud) and cloud.has_normals()
    back = scanfit.from_open3d(cloud)
    np.testing.assert_array_equal(back.points, small_panel.scan.points)
    assert not back.is_mesh
    smoothed = scanfit.smooth(scanfit.from_open3d(cloud), iterations=1)
    assert isinstance(scanfit.to_open3d(smoothed.scan), o3d.geometry.PointCloud)
    with pytest.raises(TypeError):
        scanfit.from_open3d(o3d.geometry.LineSet())
