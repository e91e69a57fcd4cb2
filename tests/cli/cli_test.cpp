// End-to-end tests of the command-line contract (../shared/design/CLI.md): exit codes, one-line
// errors naming the file, reports, determinism across thread counts.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_fixture.h"
#include "common/shortfall.h"
#include "scanfit/io/read.h"
#include "scanfit/synthetic/score.h"

namespace {

using scanfit::Shape;
using scanfit::read_shape;
using scanfit::test::Cli;
using scanfit::test::Outcome;
using scanfit::test::slurp;
namespace fs = std::filesystem;

// `scanfit --help` lists the commands a line each; `scanfit <command> --help` opens with that line
// and goes on with the whole explanation and the common options.
TEST_F(Cli, VersionAndHelp) {
  EXPECT_EQ(run("--version").status, 0);
  const Outcome help = run("--help");
  EXPECT_EQ(help.status, 0);
  EXPECT_LE(std::count(help.out.begin(), help.out.end(), '\n'), 40) << help.out;
  for (const char* command : {"info", "generate", "smooth", "analyze", "segment", "fit", "stitch", "reconstruct", "export",
                              "render", "compare", "view", "pipeline"}) {
    const std::string prefix = "\n  " + std::string(command) + " ";
    const std::size_t listed = help.out.find(prefix);
    ASSERT_NE(listed, std::string::npos) << command;
    const std::size_t end = help.out.find('\n', listed + 1);
    const std::string summary = help.out.substr(listed + prefix.size(), end - listed - prefix.size());
    const std::string trimmed = summary.substr(summary.find_first_not_of(' '));
    const Outcome o = run(std::string(command) + " --help");
    EXPECT_EQ(o.status, 0) << command;
    EXPECT_EQ(o.out.substr(0, o.out.find('\n')), trimmed) << command;
    EXPECT_GT(std::count(o.out.begin(), o.out.end(), '\n'), 10) << command;
    EXPECT_NE(o.out.find("--report"), std::string::npos) << command;
    EXPECT_NE(o.out.find("--threads"), std::string::npos) << command;
  }
}

TEST_F(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(run("").status, 2);
  EXPECT_EQ(run("no-such-command").status, 2);
  EXPECT_EQ(run("info").status, 2);
  EXPECT_EQ(run("generate no-such-kind x.ply").status, 2);
  EXPECT_EQ(run("info a.ply --threads -3").status, 2);
}

TEST_F(Cli, GenerateInfoAndReport) {
  const fs::path scan = dir_ / "panel.ply";
  const fs::path truth = dir_ / "truth.ply";
  const fs::path report = dir_ / "report.json";
  const Outcome g = run("generate panel " + scan.string() + " --n 20000 --truth " + truth.string() + " --report " +
                        report.string() + " --quiet");
  ASSERT_EQ(g.status, 0) << g.err;
  EXPECT_TRUE(g.err.empty()) << g.err;
  ASSERT_TRUE(fs::exists(scan));
  ASSERT_TRUE(fs::exists(truth));
  const auto r = nlohmann::json::parse(slurp(report));
  for (const char* key : {"command", "seconds", "input", "spacing", "threads", "peak_rss_bytes"})
    EXPECT_TRUE(r.contains(key)) << key;
  EXPECT_EQ(r["command"], "generate");

  const Outcome i = run("info " + scan.string());
  ASSERT_EQ(i.status, 0) << i.err;
  const auto info = nlohmann::json::parse(i.out);
  EXPECT_EQ(info["format"], "ply");
  EXPECT_EQ(info["points"], r["input"]["points"]);
  EXPECT_NEAR(info["points"].get<double>(), 20000.0, 2000.0);
  EXPECT_EQ(info["faces"], 0);
  EXPECT_GT(info["spacing"].get<double>(), 0.0);
  bool has_label = false;
  for (const auto& p : info["properties"]) has_label |= p["name"] == "label" && p["type"] == "int";
  EXPECT_TRUE(has_label) << info["properties"].dump();
  // The panel is about 1000 x 600 mm.
  const auto& bbox = info["bbox"];
  EXPECT_NEAR(bbox["max"][0].get<double>() - bbox["min"][0].get<double>(), 1000.0, 150.0);
}

TEST_F(Cli, OutputDoesNotDependOnThreads) {
  const fs::path one = dir_ / "one.ply";
  const fs::path two = dir_ / "two.ply";
  ASSERT_EQ(run("generate primitives " + one.string() + " --n 20000 --threads 1 -q").status, 0);
  ASSERT_EQ(run("generate primitives " + two.string() + " --n 20000 --threads 2 -q").status, 0);
  EXPECT_EQ(slurp(one), slurp(two));
}

TEST_F(Cli, PipelineOnTheBuiltInSample) {
  const fs::path out = dir_ / "out";
  const Outcome o = run("pipeline " + out.string() + " -q");
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_NE(o.out.find("wrote"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "scan.ply"));
  EXPECT_TRUE(fs::exists(out / "analyzed.ply"));
  const auto r = nlohmann::json::parse(slurp(out / "report.json"));
  EXPECT_EQ(r["command"], "pipeline");
  EXPECT_GT(r["input"]["points"].get<int>(), 10000);
  EXPECT_TRUE(r.contains("sharp_vertices") && r.contains("noise_g0_threshold") && r.contains("noise_g1_threshold"));
  for (const char* picture : {"reflection-input.png", "reflection-smoothed.png", "deviation.png", "curvature.png",
                              "regions.png", "continuity.png", "reflection-model.png", "reflection-reconstructed.png"})
    EXPECT_EQ(slurp(out / picture).substr(1, 3), "PNG") << picture;
  EXPECT_EQ(r["pictures"].size(), 8u);
  // Every stage in one browser page (tests/viewer/viewer_test.mjs opens one in chromium).
  const std::string page = slurp(out / "viewer.html");
  EXPECT_EQ(page.rfind("<!doctype html>", 0), 0u);
  EXPECT_EQ(r["viewer"]["page_bytes"].get<std::size_t>(), page.size());
  EXPECT_GT(r["deviation"]["rms"].get<double>(), 0.0);
  // Segmentation against the sample's truth (`label`, 4 surfaces), stitching reporting every
  // adjacent pair. Measured (mesh method on the smoothed 61k-vertex sample): 4 regions, ARI 0.9813,
  // purity 0.9906, none unassigned (a fifth region, a sliver along an edge, went with the specks of
  // tangent joins). Floors 1.6x the measured shortfall from 1 (a few hundred boundary vertices),
  // 0.1% unassigned.
  const Shape segmented = read_shape(out / "segmented.ply").shape;
  ASSERT_TRUE(segmented.attributes.contains("region") && segmented.attributes.contains("label"));
  const auto region = segmented.attributes.find("region")->values<std::int32_t>();
  const auto label = segmented.attributes.find("label")->values<std::int32_t>();
  const double ari = scanfit::adjusted_rand_index(region, label), purity = scanfit::purity(region, label);
  std::printf("pipeline sample: %d regions, ARI %.4f, purity %.4f, unassigned %g of %zu\n", r["regions"].get<int>(), ari,
              purity, r["unassigned"].get<double>(), segmented.size());
  EXPECT_GE(ari, 0.97);
  EXPECT_GE(purity, 0.985);
  EXPECT_EQ(r["regions"].get<int>(), 4);
  EXPECT_LE(r["unassigned"].get<double>(), 0.001 * static_cast<double>(segmented.size()));
  const auto surfaces = nlohmann::json::parse(slurp(out / "surfaces.json"));
  const auto stitched = nlohmann::json::parse(slurp(out / "surfaces-stitched.json"));
  EXPECT_EQ(surfaces["surfaces"].size(), r["regions"].get<std::size_t>());
  EXPECT_EQ(stitched["surfaces"].size(), surfaces["surfaces"].size());
  EXPECT_EQ(stitched["continuity"].size(), r["pairs"].size());
  EXPECT_GE(r["pairs"].size(), 3u);  // upper-lower, lower-fillet, fillet-flange at least
  // One straight chain: each stage's keys under its name, its time, and one of each build.
  for (const char* stage : {"smooth", "analyze", "segment", "stitch", "export", "reconstruct"}) {
    EXPECT_TRUE(r.contains(stage)) << stage;
    EXPECT_GE(r["stages"][stage].get<double>(), 0.0) << stage;
  }
  EXPECT_EQ(r["segment"]["regions"], r["regions"]);
  // The reconstruction: a mesh with faces, the one its keys describe, on the sample's truth. Measured:
  // 46354 vertices, 91786 faces, 2766 cells, data rms 0.014 (the smoothed scan), truth to mesh rms 0.012.
  const auto& reconstruct = r["reconstruct"];
  for (const char* key : {"vertices", "faces", "max_error", "rms_error", "cells"})
    EXPECT_TRUE(reconstruct.contains(key)) << key;
  const Shape reconstructed = read_shape(out / "reconstructed.ply").shape;
  EXPECT_GT(reconstructed.triangles.size(), 10000u);
  EXPECT_EQ(reconstructed.triangles.size(), reconstruct["faces"].get<std::size_t>());
  EXPECT_EQ(reconstructed.size(), reconstruct["vertices"].get<std::size_t>());
  EXPECT_GT(reconstruct["cells"].get<int>(), 0);
  EXPECT_GE(reconstruct["max_error"].get<double>(), reconstruct["rms_error"].get<double>());
  EXPECT_LT(reconstruct["rms_error"].get<double>(), r["noise_sigma"].get<double>());  // of the smoothed scan
  const Outcome c =
      run("compare " + (out / "sample-truth.ply").string() + " " + (out / "reconstructed.ply").string() + " -q");
  EXPECT_EQ(c.status, 0) << c.err;
  if (c.status == 0) {
    EXPECT_LT(nlohmann::json::parse(c.out)["rms"].get<double>(), 0.02);
  }
  // The CAD model: a face per region in one shell, in model.step, and its faces tessellated on the
  // sample's truth. Measured: 4 faces, 3 shared edges, seam gap 0.0009 against 0.151, valid; the
  // truth 0.052 RMS from model.ply (0.164 on the fillet, whose face OCCT meshes only at 100x the
  // deflection asked); the goal is 0.2 sigma (0.010).
  const auto& cad = r["export"];
  EXPECT_EQ(cad["faces"], r["regions"]);
  EXPECT_GE(cad["shared_edges"].get<int>(), 3);
  EXPECT_LE(cad["max_seam_gap"].get<double>(), cad["tolerance"].get<double>());
  EXPECT_EQ(slurp(out / "model.step").rfind("ISO-10303-21;", 0), 0u);
  const Outcome to_model =
      run("compare " + (out / "sample-truth.ply").string() + " " + (out / "model.ply").string() + " -q");
  ASSERT_EQ(to_model.status, 0) << to_model.err;
  const double model_rms = nlohmann::json::parse(to_model.out)["rms"].get<double>();
  scanfit::test::record_shortfall("truth_to_cad_model_rms", model_rms, 0.2 * r["noise_sigma"].get<double>(), false);
  EXPECT_LT(model_rms, 0.08);
  EXPECT_EQ(r["builds"]["kd_trees"], 1);
  EXPECT_EQ(r["builds"]["neighbor_graphs"], 1);
  EXPECT_EQ(r["builds"]["normal_estimations"], 1);
  EXPECT_EQ(r["input_normals"], "file");  // the sample carries its true normals
  // The displacement bound: 3 sigma of the input's noise, and no point moved farther.
  EXPECT_NEAR(r["tolerance"].get<double>(), 3.0 * r["noise_sigma"].get<double>(), 1e-12);
  EXPECT_LE(r["smooth"]["max_displacement"].get<double>(), r["tolerance"].get<double>() * (1.0 + 1e-6));
}

// The regions of a file's `region` column, or empty when it has none.
std::vector<std::int32_t> regions_of(const fs::path& file) {
  const Shape shape = read_shape(file).shape;
  const scanfit::Attribute* region = shape.attributes.find("region");
  if (!region) return {};
  const auto values = region->values<std::int32_t>();
  return {values.begin(), values.end()};
}

// `segment` on the file the pipeline's segment stage started from, at the tolerance the pipeline
// reported, gives the pipeline's regions point for point: one segmentation, whoever calls it. But
// for `differing` of the points: the pipeline's stages work in the spatial order of the input's
// positions, `segment` in that of the smoothed ones, and the mesh method breaks ties by that order.
void expect_segment_as_pipeline(const std::function<Outcome(const std::string&)>& run, const fs::path& out,
                                const fs::path& stage_input, double differing = 0.0) {
  const auto report = nlohmann::json::parse(slurp(out / "report.json"));
  std::ostringstream tolerance;
  tolerance.precision(17);
  tolerance << report["tolerance"].get<double>();
  const fs::path alone = out / "segment-alone.ply";
  const Outcome o =
      run("segment " + stage_input.string() + " " + alone.string() + " --tolerance " + tolerance.str() + " -q");
  ASSERT_EQ(o.status, 0) << o.err;
  const std::vector<std::int32_t> pipeline = regions_of(out / "segmented.ply"), segment = regions_of(alone);
  ASSERT_FALSE(pipeline.empty());
  ASSERT_EQ(pipeline.size(), segment.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < pipeline.size(); ++i) differ += pipeline[i] != segment[i] ? 1 : 0;
  EXPECT_LE(static_cast<double>(differ), differing * static_cast<double>(pipeline.size()));
  EXPECT_EQ(std::ranges::max(pipeline), std::ranges::max(segment));
  EXPECT_GE(report["regions"].get<int>(), 4);
}

// A mesh: its analysis is the segment stage's own, from the smoothed scan and its normals.
TEST_F(Cli, SegmentGivesThePipelinesRegionsOnAMesh) {
  const fs::path out = dir_ / "mesh";
  ASSERT_EQ(run("pipeline " + out.string() + " -q").status, 0);
  // 159 of the 61,120 differ (0.26%; 15 before spline regions refined their spans, whose fit
  // samples follow the order); the region counts are the same.
  expect_segment_as_pipeline([this](const std::string& args) { return run(args); }, out, out / "smoothed.ply", 0.004);
}

// A cloud: the point method from the analysed scan, whose kd-tree in the pipeline is the input's,
// moved with the smoothing.
TEST_F(Cli, SegmentGivesThePipelinesRegionsOnACloud) {
  const fs::path cloud = dir_ / "cloud.ply", out = dir_ / "cloud";
  ASSERT_EQ(run("generate primitives " + cloud.string() + " --n 30000 -q").status, 0);
  const Outcome o = run("pipeline " + cloud.string() + " " + out.string() + " -q");
  ASSERT_EQ(o.status, 0) << o.err;
  const auto report = nlohmann::json::parse(slurp(out / "report.json"));
  EXPECT_EQ(report["builds"]["kd_trees"], 1);
  EXPECT_EQ(report["builds"]["neighbor_graphs"], 1);
  EXPECT_EQ(report["builds"]["normal_estimations"], 1);
  expect_segment_as_pipeline([this](const std::string& args) { return run(args); }, out, out / "analyzed.ply");
}

TEST_F(Cli, RenderWritesPicturesAndSaysWhatIsMissing) {
  const fs::path mesh = dir_ / "panel.ply";
  ASSERT_EQ(run("generate panel " + mesh.string() + " --n 20000 --mesh -q").status, 0);
  for (const char* mode : {"shaded", "reflection"}) {
    const fs::path png = dir_ / (std::string(mode) + ".png");
    const Outcome o = run("render " + mesh.string() + " " + png.string() + " --mode " + mode +
                          " --view top --width 320 --height 240 -q");
    ASSERT_EQ(o.status, 0) << o.err;
    EXPECT_EQ(slurp(png).substr(0, 8), "\x89PNG\r\n\x1a\n") << mode;
  }
  EXPECT_EQ(run("render " + mesh.string() + " " + (dir_ / "label.png").string() + " --scalar label -q").status, 0);
  // A picture needing a property the file lacks: one line naming the file and what to run.
  const fs::path curvature = dir_ / "curvature.png";
  Outcome o = run("render " + mesh.string() + " " + curvature.string() + " --mode curvature");
  EXPECT_EQ(o.status, 1);
  EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
  EXPECT_NE(o.err.find("error: " + mesh.string()), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("analyze"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(curvature));
  o = run("render " + (dir_ / "missing.ply").string() + " " + curvature.string());
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.err.find("error: " + (dir_ / "missing.ply").string()), std::string::npos) << o.err;
  o = run("render " + mesh.string() + " " + (dir_ / "no-dir" / "x.png").string() + " -q");
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.err.find("no-dir"), std::string::npos) << o.err;
  EXPECT_EQ(run("render " + mesh.string() + " " + curvature.string() + " --view sideways").status, 2);
  EXPECT_EQ(run("render " + mesh.string() + " " + curvature.string() + " --mode zebra").status, 2);
  // Written whole or not at all: no temporary beside the pictures.
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
}

TEST_F(Cli, CompareReportsDeviationAndWritesIt) {
  const fs::path a = dir_ / "a.ply", b = dir_ / "b.ply", out = dir_ / "deviation.ply", report = dir_ / "compare.json";
  ASSERT_EQ(run("generate panel " + a.string() + " --n 20000 --mesh -q").status, 0);
  ASSERT_EQ(run("generate panel " + b.string() + " --n 20000 --mesh --seed 2 -q").status, 0);
  const Outcome o = run("compare " + a.string() + " " + b.string() + " " + out.string() + " --report " + report.string() + " -q");
  ASSERT_EQ(o.status, 0) << o.err;
  const auto printed = nlohmann::json::parse(o.out);
  const auto r = nlohmann::json::parse(slurp(report));
  for (const char* key : {"rms", "max", "hausdorff"}) {
    EXPECT_TRUE(r.contains(key)) << key;
    EXPECT_EQ(printed[key], r[key]) << key;
  }
  // Two noisy scans of one panel (noise 0.05 mm) differ by about the noise.
  EXPECT_GT(r["rms"].get<double>(), 0.02);
  EXPECT_LT(r["rms"].get<double>(), 0.2);
  EXPECT_GE(r["hausdorff"].get<double>(), r["max"].get<double>());
  const auto info = nlohmann::json::parse(run("info " + out.string()).out);
  bool has_deviation = false;
  for (const auto& p : info["properties"]) has_deviation |= p["name"] == "deviation" && p["type"] == "float";
  EXPECT_TRUE(has_deviation) << info["properties"].dump();
  EXPECT_EQ(run("render " + out.string() + " " + (dir_ / "dev.png").string() + " --mode deviation -q").status, 0);
  // Bad input: one line naming the file, exit 1; no OUT written.
  const fs::path broken = file("broken.off", "OFF\n3 1 0\n0 0 0\n");
  const fs::path out2 = dir_ / "out2.ply";
  const Outcome bad = run("compare " + a.string() + " " + broken.string() + " " + out2.string());
  EXPECT_EQ(bad.status, 1);
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  EXPECT_NE(bad.err.find("error: " + broken.string()), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(out2));
  EXPECT_EQ(run("compare " + a.string()).status, 2);
}

TEST_F(Cli, BadInputsAreOneLineErrors) {
  expect_input_error(dir_ / "missing.ply");
  expect_input_error(file("empty.ply", ""));
  expect_input_error(file("unknown.bin", std::string("\x01\x02\x03\x04garbage", 11)));
  expect_input_error(file("truncated.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                           "property float y\nproperty float z\nend_header\n0 0 0\n1 1 1\n"));
  expect_input_error(file("nan.xyz", "0 0 0\n1 nan 2\n"), "line 2");
  expect_input_error(file("word.off", "OFF\n3 1 0\n0 0 0\n1 0 zero\n0 1 0\n3 0 1 2\n"), "line 4");
  expect_input_error(file("index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"));
  expect_input_error(file("absurd.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000000\n"
                                        "property float x\nproperty float y\nproperty float z\nend_header\n"));
}

TEST_F(Cli, SmoothHonoursTheToleranceAndReportsIt) {
  const fs::path scan = dir_ / "panel.ply";
  const fs::path smoothed = dir_ / "smoothed.ply";
  const fs::path report = dir_ / "smooth.json";
  ASSERT_EQ(run("generate panel " + scan.string() + " --n 20000 --noise 0.2 -q").status, 0);
  const Outcome o = run("smooth " + scan.string() + " " + smoothed.string() + " --tolerance 0.1 --report " +
                        report.string() + " -q");
  ASSERT_EQ(o.status, 0) << o.err;
  const auto r = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(r["command"], "smooth");
  EXPECT_EQ(r["iterations"], 2);
  EXPECT_GT(r["max_displacement"].get<double>(), 0.05);  // noise 0.2: the tolerance is reached
  EXPECT_LE(r["max_displacement"].get<double>(), 0.1);
  EXPECT_LE(r["rms_displacement"].get<double>(), r["max_displacement"].get<double>());
  const auto info = nlohmann::json::parse(run("info " + smoothed.string()).out);
  bool has_displacement = false, has_label = false;
  for (const auto& p : info["properties"]) {
    has_displacement |= p["name"] == "displacement" && p["type"] == "float";
    has_label |= p["name"] == "label";  // carried through from the input
  }
  EXPECT_TRUE(has_displacement && has_label) << info["properties"].dump();
  // Lengths as multiples of the spacing are accepted; nonsense is a usage error.
  EXPECT_EQ(run("smooth " + scan.string() + " " + smoothed.string() + " --width 4x -q").status, 0);
  EXPECT_EQ(run("smooth " + scan.string() + " " + smoothed.string() + " --width 4y -q").status, 2);
  EXPECT_EQ(run("smooth " + scan.string() + " " + smoothed.string() + " --order 7 -q").status, 2);
}

TEST_F(Cli, AnalyzeWritesThePropertiesAndReport) {
  const fs::path scan = dir_ / "primitives.ply";
  const fs::path analyzed = dir_ / "analyzed.ply";
  const fs::path report = dir_ / "analyze.json";
  ASSERT_EQ(run("generate primitives " + scan.string() + " --n 20000 -q").status, 0);
  const Outcome o = run("analyze " + scan.string() + " " + analyzed.string() + " --radius 4x --percentile 80 --report " +
                        report.string() + " -q");
  ASSERT_EQ(o.status, 0) << o.err;
  const auto r = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(r["command"], "analyze");
  for (const char* key : {"sharp_vertices", "noise_g0_threshold", "noise_g1_threshold", "spacing", "radius", "hk_labels"})
    EXPECT_TRUE(r.contains(key)) << key;
  EXPECT_NEAR(r["radius"].get<double>(), 4 * r["spacing"].get<double>(), 1e-9);
  EXPECT_GT(r["sharp_vertices"].get<int>(), 0);  // a machined block has edges
  EXPECT_GT(r["noise_g0_threshold"].get<double>(), 0.0);
  const auto info = nlohmann::json::parse(run("info " + analyzed.string()).out);
  std::map<std::string, std::string> types;
  for (const auto& p : info["properties"]) types[p["name"]] = p["type"];
  for (const char* name : {"k1", "k2", "mean_curvature", "gaussian_curvature", "noise_g0", "noise_g1"})
    EXPECT_EQ(types[name], "float") << name;
  EXPECT_EQ(types["sharp"], "uchar");
  EXPECT_EQ(types["hk_label"], "int");
  EXPECT_EQ(types["red"], "uchar");
  EXPECT_EQ(types["label"], "int");  // carried through
  // Bad input is a one-line error, bad options a usage error.
  const Outcome bad = run("analyze " + file("bad.xyz", "0 0 0\n1 nan 2\n").string() + " " + analyzed.string() + " -q");
  EXPECT_EQ(bad.status, 1);
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  EXPECT_EQ(run("analyze " + scan.string() + " " + analyzed.string() + " --percentile 120 -q").status, 2);
}

TEST_F(Cli, FailedWritesLeaveNothingBehind) {
  const fs::path target = dir_ / "no-such-dir" / "scan.ply";
  const Outcome o = run("generate planes-gap " + target.string() + " -q");
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.err.find(target.string()), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(target.parent_path()));
  // A successful write leaves no temporary file beside it.
  ASSERT_EQ(run("generate planes-gap " + (dir_ / "ok.ply").string() + " -q").status, 0);
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) files += entry.path().extension() != ".txt";
  EXPECT_EQ(files, 1u);
}

}  // namespace
