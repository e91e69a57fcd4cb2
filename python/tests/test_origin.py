"""Far coordinates (a plant or map frame): points in the scan's local frame, `origin` in the file's,
outputs written back in the file's frame."""

import numpy as np

import scanfit


def test_a_far_scan_reads_into_a_local_frame_and_writes_back(tmp_path, small_panel):
    scan = small_panel.scan
    far = scanfit.Scan(scan.points, normals=scan.normals, faces=scan.faces)
    far.origin = (3e6, 4e6, 0.0)
    path = tmp_path / "far.ply"
    scanfit.write(far, path)
    read = scanfit.read(path)
    assert read.origin[0] > 2.99e6 and read.origin[1] > 3.99e6
    assert np.abs(read.points).max() < 2000  # local: float offsets of the panel's size
    absolute = np.asarray(read.origin) + read.points.astype(np.float64)
    expected = np.asarray(far.origin) + scan.points.astype(np.float64)
    np.testing.assert_allclose(absolute, expected, rtol=0, atol=1e-9)
    # Stages work in the local frame and give their surfaces in the file's.
    segmented = scanfit.segment(read)
    planes = [s for s in segmented.model["surfaces"] if s["type"] == "plane"]
    for plane in planes:
        assert abs(plane["offset"]) > 1e5 or abs(plane["normal"][0]) + abs(plane["normal"][1]) < 1e-3
