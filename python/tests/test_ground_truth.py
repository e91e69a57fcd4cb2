"""The stages through Python against the generator's ground truth, with the C++ tests' bounds."""

import numpy as np
import pytest

import scanfit


def test_smoothing_a_panel_mesh_removes_three_quarters_of_the_noise(panel_mesh):
    # tests/smoothing/panel_smooth_test.cpp, SmoothPanel.MeshWithDefaults: the generator's true
    # normals are not given (a scan has none), defaults, RMS to the truth at most a quarter of the input's.
    scan = scanfit.Scan(panel_mesh.scan.points, faces=panel_mesh.scan.faces)
    smoothed = scanfit.smooth(scan)
    before = scanfit.distance_to_truth(scan.points, panel_mesh.truth).rms
    after = scanfit.distance_to_truth(smoothed.points, panel_mesh.truth).rms
    print(f"panel mesh {len(scan)} vertices: RMS to truth {before:.4f} -> {after:.4f} mm")
    assert before == pytest.approx(0.05, rel=0.1)
    assert after <= 0.25 * before
    assert smoothed.iterations == 2 and smoothed.order == 2
    assert smoothed.rms_displacement > 0 and smoothed.max_displacement >= smoothed.rms_displacement
    assert smoothed.displacement.shape == (len(scan),)
    assert np.abs(smoothed.displacement).max() <= smoothed.max_displacement * (1 + 1e-6)


def test_a_tolerance_bounds_every_move(small_panel):
    scan = scanfit.Scan(small_panel.scan.points, faces=small_panel.scan.faces)
    bounded = scanfit.smooth(scan, tolerance=0.02)
    moved = np.linalg.norm(bounded.points.astype(np.float64) - scan.points, axis=1)
    assert moved.max() <= 0.02 * (1 + 1e-6)
    assert bounded.clamped > 0 and bounded.tolerance == 0.02
    # A length in mean spacings, as the CLI's "3x".
    relative = scanfit.smooth(scan, width="3x", iterations=1)
    assert relative.width == pytest.approx(3 * relative.spacing)
    assert relative.width_spacings == pytest.approx(3.0)


def test_segmenting_a_panel_cloud_finds_its_surfaces(panel_cloud):
    # tests/segmentation/segment_points_test.cpp, SegmentPoints.PanelMatchesItsSurfaces: the points
    # alone, ARI >= 0.95 and purity >= 0.98 against the true labels, at most 2% unassigned.
    label = panel_cloud.scan.attributes["label"]
    segmented = scanfit.segment(panel_cloud.scan.points)
    ari = scanfit.adjusted_rand_index(segmented.region, label)
    purity = scanfit.purity(segmented.region, label)
    print(f"panel cloud: {segmented.regions} regions, ARI {ari:.4f}, purity {purity:.4f}, {segmented.unassigned} unassigned")
    assert ari >= 0.95
    assert purity >= 0.98
    assert segmented.unassigned <= 0.02 * len(label)
    assert segmented.method == "points"
    assert segmented.regions == len(segmented.model["surfaces"]) == sum(segmented.types.values())
    assert segmented.noise_g0_threshold > 0


def test_the_scores_are_the_libraries():
    labels = np.array([0, 0, 1, 1, 2, 2], dtype=np.int32)
    assert scanfit.adjusted_rand_index(labels, labels) == 1.0
    assert scanfit.adjusted_rand_index(labels, np.array([5, 5, 7, 7, 9, 9])) == 1.0
    # Region 0 holds labels 0, 0, 1 and region 1 labels 1, 2: three of the five points agree.
    assert scanfit.purity(np.array([0, 0, 0, 1, 1, -1]), labels) == pytest.approx(3 / 5)


def test_fitting_the_true_segments_recovers_the_radii():
    # The C0-collection paper's second experiment: a cylinder and a sphere, both of radius 2.
    scan = scanfit.generate("cylinder-sphere").scan
    fitted = scanfit.fit(scan, types=["plane", "sphere", "cylinder", "cone"])
    kinds = sorted(s["type"] for s in fitted.model["surfaces"])
    assert kinds == ["cylinder", "sphere"] and fitted.regions == 2 and fitted.unfitted_regions == []
    for surface in fitted.model["surfaces"]:
        assert surface["radius"] == pytest.approx(2.0, rel=0.005)


def test_stitching_closes_the_gap_between_two_planes():
    # The paper's first experiment: two segments of one plane, fitted as two planes with a gap.
    scan = scanfit.generate("planes-gap").scan
    fitted = scanfit.fit(scan, types="plane")
    stitched = scanfit.stitch(scan, fitted.model)
    (pair,) = stitched.pairs
    print(f"planes-gap: gap {pair['gap_before']:.3g} -> {pair['gap_after']:.3g}")
    assert pair["gap_after"] < 0.1 * pair["gap_before"]
    assert stitched.stitched.shape == (len(scan),) and (stitched.stitched >= 0).any()
    on_seam = np.isfinite(stitched.seam_gap)
    assert 0 < on_seam.sum() < len(scan) and np.nanmax(stitched.seam_gap) <= 2 * pair["gap_after"]
    assert "continuity" in stitched.model


def test_the_cad_model_of_the_primitives_is_one_shell_on_the_true_surfaces(tmp_path):
    # tests/export/cad_model_test.cpp, Export.PrimitivesAsStepAndIges (100k points): one face per
    # region, faces that share their seams, the seams where the surfaces meet; here smaller.
    generated = scanfit.generate("primitives", n=40000)
    fitted = scanfit.fit(generated.scan, types="plane,sphere,cylinder,cone")
    exported = scanfit.export(generated.scan, fitted.model, tmp_path / "model.step")
    text = (tmp_path / "model.step").read_text()
    print(f"primitives: {exported.faces} faces, {exported.shared_edges} shared and {exported.free_edges} free edges, "
          f"seam gap {exported.max_seam_gap:.2g}, valid {exported.valid}")
    assert text.startswith("ISO-10303-21;") and text.count("ADVANCED_FACE") == exported.faces
    assert exported.faces == fitted.regions and exported.shared_edges > exported.faces
    assert exported.max_seam_gap <= exported.tolerance and exported.valid
    mesh = exported.mesh
    assert len(mesh.faces) > 0 and set(np.unique(mesh.attributes["region"])) <= set(range(fitted.regions))
    assert scanfit.distance_to_truth(mesh, generated.truth).rms <= exported.tolerance


def test_reconstruction_lies_on_the_true_surface(panel_mesh):
    # tests/reconstruction/reconstruct_test.cpp, Reconstruct.PanelKeepsItsCharacterLineAndStaysOpen
    # (300k points): the input within 1.2 sigma of the mesh, the truth within 0.015 mm RMS of it away
    # from the crease; here the mesh's vertices against the truth, all of them.
    result = scanfit.reconstruct(panel_mesh.scan)
    mesh = result.mesh
    assert result.vertices == len(mesh) > 0 and result.faces == len(mesh.faces) > 0
    assert result.rms_error <= 1.2 * 0.05
    to_truth = scanfit.distance_to_truth(mesh, panel_mesh.truth)
    print(f"panel reconstruction: {len(mesh)} vertices, {result.faces} faces, vertices to truth RMS {to_truth.rms:.4f} mm")
    assert to_truth.rms <= 0.015
    assert mesh.faces.dtype == np.int32 and mesh.faces.min() >= 0 and mesh.faces.max() < len(mesh)


def test_curvature_of_the_sphere_is_one_over_its_radius():
    generated = scanfit.generate("cylinder-sphere", noise=0.0)
    sphere = next(item["label"] for item in generated.labels if "sphere" in item["surface"])
    analyzed = scanfit.analyze(generated.scan)
    on_sphere = generated.scan.attributes["label"] == sphere
    assert np.median(np.abs(analyzed.mean_curvature[on_sphere])) == pytest.approx(0.5, rel=0.02)
    assert analyzed.hk_label.dtype == np.int32 and analyzed.sharp.dtype == np.uint8
    assert set(analyzed.scan.attributes) >= {"label", "k1", "k2", "mean_curvature", "hk_label", "red"}


def test_the_points_order_changes_no_result():
    # The scene in scanner order and shuffled (generate's shuffle=True: the same points, permuted):
    # smooth, analyze and segment work in the library's own spatial order and give every point's
    # result back in the order it was given, the same point for point.
    ordered = scanfit.generate("scene", n=20000)
    mixed = scanfit.generate("scene", n=20000, shuffle=True)
    a, b = ordered.scan.points, mixed.scan.points
    order_a, order_b = np.lexsort(a.T[::-1]), np.lexsort(b.T[::-1])
    assert np.array_equal(a[order_a], b[order_b])
    assert not np.array_equal(a, b)
    for stage in (scanfit.smooth, scanfit.analyze, scanfit.segment):
        ra, rb = stage(a), stage(b)
        for name in ("points", "normals", "displacement", "mean_curvature", "region"):
            if hasattr(ra, name):
                # Bit for bit (a NaN of an unfitted point included).
                same = getattr(ra, name)[order_a].tobytes() == getattr(rb, name)[order_b].tobytes()
                assert same, (stage.__name__, name)
