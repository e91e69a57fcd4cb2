// End-to-end tests of `reconstruct` (CLI.md): the mesh and its report against the generator's truth,
// with and without the surfaces of `segment`, and bad inputs as one-line errors that write nothing.

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_fixture.h"
#include "common/shortfall.h"
#include "scanfit/io/read.h"
#include "scanfit/io/write.h"

namespace {

using scanfit::read_shape;
using scanfit::Shape;
using scanfit::test::Cli;
using scanfit::test::Outcome;
using scanfit::test::slurp;
namespace fs = std::filesystem;

// The generator's noise along the normal, mm (`generate`'s default).
constexpr double k_noise = 0.05;

class Reconstruct : public Cli {
 protected:
  // `generate KIND` with its noise-free truth beside it.
  void generate(const std::string& kind, int n, const fs::path& scan, const fs::path& truth) const {
    const Outcome o =
        run("generate " + kind + " " + scan.string() + " --n " + std::to_string(n) + " --truth " + truth.string() + " -q");
    ASSERT_EQ(o.status, 0) << o.err;
  }

  // `reconstruct ARGS --report`; the report, after checking that the mesh written is the one it describes.
  nlohmann::json reconstruct(const std::string& args, const fs::path& mesh) const {
    const fs::path report = dir_ / (mesh.stem().string() + "-report.json");
    const Outcome o = run("reconstruct " + args + " --report " + report.string() + " -q");
    EXPECT_EQ(o.status, 0) << o.err;
    EXPECT_TRUE(o.err.empty()) << o.err;  // --quiet
    if (o.status != 0) return {};
    auto r = nlohmann::json::parse(slurp(report));
    EXPECT_EQ(r["command"], "reconstruct");
    for (const char* key :
         {"vertices", "faces", "max_error", "rms_error", "cells", "sharp_cells", "lattice_cells", "trimmed_vertices",
          "depth", "cell_size", "tolerance", "stage_seconds", "seconds", "threads", "peak_rss_bytes", "input", "spacing"})
      EXPECT_TRUE(r.contains(key)) << key;
    for (const char* stage : {"octree", "contour", "error"})
      EXPECT_GE(r["stage_seconds"][stage].get<double>(), 0.0) << stage;
    const Shape shape = read_shape(mesh).shape;
    EXPECT_EQ(shape.triangles.size(), r["faces"].get<std::size_t>());
    EXPECT_EQ(shape.size(), r["vertices"].get<std::size_t>());
    EXPECT_GT(shape.triangles.size(), 1000u);
    EXPECT_EQ(shape.normals.size(), shape.size());  // oriented: a unit normal per vertex
    EXPECT_GT(r["cells"].get<int>(), 0);
    EXPECT_GE(r["sharp_cells"].get<int>(), 0);
    EXPECT_LE(r["sharp_cells"].get<int>(), r["cells"].get<int>());
    EXPECT_GE(r["depth"].get<int>(), 1);
    EXPECT_LE(r["depth"].get<int>(), 20);
    EXPECT_GT(r["cell_size"].get<double>(), 0.0);
    EXPECT_GT(r["tolerance"].get<double>(), 0.0);
    EXPECT_GT(r["spacing"].get<double>(), 0.0);
    EXPECT_GT(r["input"]["points"].get<int>(), 0);
    // The data lie on the mesh within their noise: its RMS distance is about the noise sigma.
    EXPECT_GT(r["rms_error"].get<double>(), 0.5 * k_noise);
    EXPECT_LT(r["rms_error"].get<double>(), 2.0 * k_noise);
    EXPECT_GE(r["max_error"].get<double>(), r["rms_error"].get<double>());
    return r;
  }

  // `compare TRUTH MESH --report`: how far the noise-free surface lies from the mesh.
  nlohmann::json truth_to_mesh(const fs::path& truth, const fs::path& mesh) const {
    const fs::path report = dir_ / (mesh.stem().string() + "-compare.json");
    const Outcome o = run("compare " + truth.string() + " " + mesh.string() + " --report " + report.string() + " -q");
    EXPECT_EQ(o.status, 0) << o.err;
    if (o.status != 0) return {};
    return nlohmann::json::parse(slurp(report));
  }

  // Exit 1, one line on stderr naming `name` (and `place`), nothing on stdout, `out` not written and
  // no temporary left in the folder.
  void expect_error(const std::string& args, const std::string& name, const fs::path& out,
                    const std::string& place = "") const {
    const Outcome o = run("reconstruct " + args);
    EXPECT_EQ(o.status, 1) << args << "\n" << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << args << "\n" << o.err;
    EXPECT_EQ(o.err.rfind("error: ", 0), 0u) << o.err;
    EXPECT_NE(o.err.find(name), std::string::npos) << args << "\n" << o.err;
    if (!place.empty()) {
      EXPECT_NE(o.err.find(place), std::string::npos) << args << "\n" << o.err;
    }
    EXPECT_TRUE(o.out.empty()) << o.out;
    EXPECT_FALSE(fs::exists(out)) << args;
    for (const auto& entry : fs::directory_iterator(dir_))
      EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
  }

  // An ascii PLY of the given points.
  fs::path cloud(const std::string& name, const std::vector<std::array<double, 3>>& points) const {
    std::string text = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(points.size()) +
                       "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    for (const auto& p : points)
      text += std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]) + "\n";
    return file(name, text);
  }
};

// The machined block (noise 0.05 mm): measured 561 cells, data rms 0.050 / max 0.21, truth to mesh
// rms 0.0069 / max 0.10 (40k points, spacing 0.94 mm).
TEST_F(Reconstruct, PrimitivesMeshHoldsTheDataAndLiesOnTheTruth) {
  const fs::path scan = dir_ / "block.ply", truth = dir_ / "truth.ply", mesh = dir_ / "mesh.ply";
  generate("primitives", 40000, scan, truth);
  const auto r = reconstruct(scan.string() + " " + mesh.string(), mesh);
  ASSERT_FALSE(r.is_null());
  EXPECT_GT(r["sharp_cells"].get<int>(), 0);  // a machined block has edges and corners
  const auto c = truth_to_mesh(truth, mesh);
  std::printf("primitives: %d cells, data rms %.4f max %.4f; truth to mesh rms %.4f max %.4f\n", r["cells"].get<int>(),
              r["rms_error"].get<double>(), r["max_error"].get<double>(), c["rms"].get<double>(), c["max"].get<double>());
  EXPECT_LT(c["rms"].get<double>(), 0.02);  // well below the noise: the mesh averages it away
  EXPECT_LT(c["max"].get<double>(), 0.3);
  // Same input and options, same mesh for any thread count.
  const fs::path one = dir_ / "one.ply";
  ASSERT_EQ(run("reconstruct " + scan.string() + " " + one.string() + " --threads 1 -q").status, 0);
  EXPECT_EQ(slurp(one), slurp(mesh));
}

// The styling panel, 100k points (spacing 2.6 mm; at 40k, 4 mm, the 30 mm fillet is off by 0.28 mm
// RMS with cells of 2 spacings). Measured: truth to mesh rms 0.010, max 0.13.
TEST_F(Reconstruct, PanelMeshLiesOnTheTruth) {
  const fs::path scan = dir_ / "panel.ply", truth = dir_ / "truth.ply", mesh = dir_ / "mesh.obj";
  generate("panel", 100000, scan, truth);
  const auto r = reconstruct(scan.string() + " " + mesh.string(), mesh);  // any mesh format: here OBJ
  ASSERT_FALSE(r.is_null());
  const auto c = truth_to_mesh(truth, mesh);
  std::printf("panel: %d cells, data rms %.4f max %.4f; truth to mesh rms %.4f max %.4f\n", r["cells"].get<int>(),
              r["rms_error"].get<double>(), r["max_error"].get<double>(), c["rms"].get<double>(), c["max"].get<double>());
  EXPECT_LT(c["rms"].get<double>(), 0.02);
}

// With the surfaces of `segment`: the same block, a mesh of about as many faces. Measured (40k
// points): 1017 cells, truth to mesh rms 0.054, max 1.13, the excess on one small surface (label 8,
// 417 points: rms 0.52 there; 0.03 without --surfaces).
TEST_F(Reconstruct, WithTheSurfacesOfSegment) {
  const fs::path scan = dir_ / "block.ply", truth = dir_ / "truth.ply", segmented = dir_ / "segmented.ply",
                 surfaces = dir_ / "surfaces.json", plain = dir_ / "plain.ply", mesh = dir_ / "mesh.ply";
  generate("primitives", 40000, scan, truth);
  const Outcome s = run("segment " + scan.string() + " " + segmented.string() + " --surfaces " + surfaces.string() + " -q");
  ASSERT_EQ(s.status, 0) << s.err;
  const auto without = reconstruct(scan.string() + " " + plain.string(), plain);
  const auto with = reconstruct(segmented.string() + " " + mesh.string() + " --surfaces " + surfaces.string(), mesh);
  ASSERT_FALSE(without.is_null() || with.is_null());
  EXPECT_NEAR(with["faces"].get<double>(), without["faces"].get<double>(), 0.2 * without["faces"].get<double>());
  const auto c = truth_to_mesh(truth, mesh);
  std::printf("primitives with surfaces: %d cells, data rms %.4f max %.4f; truth to mesh rms %.4f max %.4f\n",
              with["cells"].get<int>(), with["rms_error"].get<double>(), with["max_error"].get<double>(),
              c["rms"].get<double>(), c["max"].get<double>());
  scanfit::test::record_shortfall("truth_rms_with_surfaces", c["rms"].get<double>(), 0.02, false);
  EXPECT_LT(c["rms"].get<double>(), 0.08);  // regression floor, 1.5x today's
  EXPECT_LT(c["max"].get<double>(), 2.0);
}

TEST_F(Reconstruct, BadInputsAreOneLineErrorsAndWriteNothing) {
  const fs::path out = dir_ / "out.ply";
  const fs::path five = cloud("five.ply", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0.5, 0.5, 1}});
  expect_error(five.string() + " " + out.string(), five.string(), out, "5 points");
  std::vector<std::array<double, 3>> line;
  line.reserve(1000);
  for (int i = 0; i < 1000; ++i) line.push_back({0.1 * i, 0.2 * i, 0.3 * i});
  const fs::path collinear = cloud("line.ply", line);
  expect_error(collinear.string() + " " + out.string(), collinear.string(), out, "line");
  expect_error(file("empty.ply", "").string() + " " + out.string(), (dir_ / "empty.ply").string(), out);
  const fs::path truncated = file("truncated.ply",
                                  "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                  "property float y\nproperty float z\nend_header\n0 0 0\n1 1 1\n");
  expect_error(truncated.string() + " " + out.string(), truncated.string(), out);
  expect_error((dir_ / "missing.ply").string() + " " + out.string(), (dir_ / "missing.ply").string(), out);

  const fs::path scan = dir_ / "block.ply", truth = dir_ / "truth.ply", segmented = dir_ / "segmented.ply",
                 surfaces = dir_ / "surfaces.json";
  generate("primitives", 20000, scan, truth);
  for (const char* tolerance : {"0", "-1", "0x", "-0.5x"})
    expect_error(scan.string() + " " + out.string() + " --tolerance " + tolerance, "--tolerance", out);
  expect_error(scan.string() + " " + out.string() + " --tolerance abc", "--tolerance", out);
  // Every vertex trimmed: an empty mesh is a failed run, not a result with zero error.
  expect_error(scan.string() + " " + out.string() + " --max-gap 0.01", "--max-gap", out);
  // An output that cannot be written: named, nothing left.
  const fs::path nowhere = dir_ / "no-such-dir" / "out.ply";
  expect_error(scan.string() + " " + nowhere.string(), nowhere.string(), nowhere);

  // Surfaces files: empty ones (read_surfaces_json wants an object with a "surfaces" array, and
  // reconstruct at least one surface in it), broken ones, ones of another scan.
  ASSERT_EQ(run("segment " + scan.string() + " " + segmented.string() + " --surfaces " + surfaces.string() + " -q").status,
            0);
  for (const auto& [name, content] : std::vector<std::pair<std::string, std::string>>{
           {"list.json", "[]"},
           {"object.json", "{}"},
           {"none.json", R"({"units": "mm", "surfaces": []})"},
           {"blank.json", ""},
           {"cut.json", R"({"units": "mm", "surfaces": [{"id": 0, "region": 0, "type": "pla)"},
           {"elsewhere.json",
            R"({"surfaces": [{"id": 0, "region": 57, "type": "plane", "normal": [0, 0, 1], "offset": 0}]})"}}) {
    const fs::path json = file(name, content);
    expect_error(segmented.string() + " " + out.string() + " --surfaces " + json.string(), json.string(), out);
  }
  expect_error(segmented.string() + " " + out.string() + " --surfaces " + (dir_ / "missing.json").string(),
               (dir_ / "missing.json").string(), out);
  // Surfaces for a scan with no segmentation (neither `region` nor the generator's `label`).
  Shape bare = read_shape(scan).shape;
  bare.attributes = scanfit::AttributeSet{};
  const fs::path unsegmented = dir_ / "unsegmented.ply";
  scanfit::write_shape(bare, unsegmented);
  expect_error(unsegmented.string() + " " + out.string() + " --surfaces " + surfaces.string(), unsegmented.string(), out,
               "region");
}

TEST_F(Reconstruct, UsageAndHelp) {
  const Outcome help = run("reconstruct --help");
  EXPECT_EQ(help.status, 0);
  for (const char* text : {"Example: scanfit reconstruct", "--surfaces", "3x the noise estimate", "default 8",
                           "default 2.5", "default: cells of at most 1.5 spacings", "--report"})
    EXPECT_NE(help.out.find(text), std::string::npos) << text;
  const std::string scan = file("plane.xyz", "0 0 0\n1 0 0\n0 1 0\n").string(), out = (dir_ / "out.ply").string();
  EXPECT_EQ(run("reconstruct " + scan).status, 2);  // no OUT
  const std::string command = "reconstruct " + scan + " " + out + " ";
  for (const char* option : {"--depth 0", "--depth 21", "--crease-angle 90", "--max-gap 0", "--max-gap -1", "--no-such"})
    EXPECT_EQ(run(command + option).status, 2) << option;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
