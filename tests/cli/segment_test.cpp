// scanfit segment end to end: outputs, report keys, surfaces.json, exit codes.

#include <algorithm>

#include <nlohmann/json.hpp>

#include "cli/cli_fixture.h"
#include "scanfit/io/read.h"
#include "scanfit/synthetic/score.h"

namespace {

using scanfit::Shape;
using scanfit::read_shape;
using scanfit::test::Cli;
using scanfit::test::Outcome;
using scanfit::test::slurp;
namespace fs = std::filesystem;

class Segment : public Cli {};

TEST_F(Segment, PlanesGapGivesTwoPlanesAndTheReportKeys) {
  const std::string scan = (dir_ / "planes.ply").string();
  const std::string out = (dir_ / "segmented.ply").string();
  const std::string surfaces = (dir_ / "surfaces.json").string();
  const std::string report = (dir_ / "report.json").string();
  ASSERT_EQ(run("generate planes-gap " + scan + " -q").status, 0);
  const Outcome o = run("segment " + scan + " " + out + " --surfaces " + surfaces + " --report " + report + " -q");
  ASSERT_EQ(o.status, 0) << o.err;
  const auto r = nlohmann::json::parse(slurp(report));
  for (const char* key : {"regions", "unassigned", "noise_g0_threshold", "noise_g1_threshold", "spacing", "peak_rss_bytes"})
    EXPECT_TRUE(r.contains(key)) << key;
  // Ground truth: planes-gap is one plane z = 0 scanned as two segments, the second 2 sigma off (a
  // calibration error). Within 3 sigma one plane holds both, so one region or the two are right;
  // either way planes, and every point in one.
  EXPECT_GE(r["regions"], 1);
  EXPECT_LE(r["regions"], 2);
  EXPECT_LE(r["unassigned"].get<double>(), 0.02 * (2439 + 1800));
  const auto s = nlohmann::json::parse(slurp(surfaces));
  EXPECT_EQ(s["surfaces"].size(), r["regions"].get<std::size_t>());
  for (const auto& surface : s["surfaces"]) {
    for (const char* key : {"id", "region", "type", "points", "rms", "max_error"}) EXPECT_TRUE(surface.contains(key)) << key;
    EXPECT_EQ(surface["type"], "plane");
  }
  const Shape segmented = read_shape(out).shape;
  for (const char* name : {"region", "red", "green", "blue", "label"}) EXPECT_TRUE(segmented.attributes.contains(name)) << name;
}

TEST_F(Segment, Usage) {
  EXPECT_EQ(run("segment --help").status, 0);
  EXPECT_EQ(run("segment only-one-argument.ply").status, 2);
  EXPECT_EQ(run("segment a.ply b.ply --method nonsense").status, 2);
}

// A mesh takes the mesh method by default: regions against the generator's labels, the report
// keys, surfaces.json, and --project moving the vertices onto the surfaces (closer to the truth).
TEST_F(Segment, MeshRegionsSurfacesAndProjection) {
  const std::string mesh = (dir_ / "primitives.ply").string();
  const std::string truth = (dir_ / "truth.ply").string();
  const std::string out = (dir_ / "segmented.ply").string();
  const std::string projected = (dir_ / "projected.ply").string();
  const std::string surfaces = (dir_ / "surfaces.json").string();
  const std::string report = (dir_ / "report.json").string();
  ASSERT_EQ(run("generate primitives " + mesh + " --n 20000 --mesh --truth " + truth + " -q").status, 0);
  const Outcome o = run("segment " + mesh + " " + out + " --surfaces " + surfaces + " --project " + projected +
                        " --report " + report + " -q");
  ASSERT_EQ(o.status, 0) << o.err;
  const auto r = nlohmann::json::parse(slurp(report));
  for (const char* key : {"regions", "unassigned", "noise_g0_threshold", "noise_g1_threshold", "spacing", "peak_rss_bytes"})
    EXPECT_TRUE(r.contains(key)) << key;
  EXPECT_EQ(r["method"], "mesh");
  const auto s = nlohmann::json::parse(slurp(surfaces));
  ASSERT_EQ(s["surfaces"].size(), r["regions"].get<std::size_t>());
  for (const auto& surface : s["surfaces"])
    EXPECT_LE(surface["max_error"].get<double>(), s["noise_g0_threshold"].get<double>() + 1e-9);
  const Shape segmented = read_shape(out).shape;
  ASSERT_TRUE(segmented.attributes.contains("region"));
  const auto region = segmented.attributes.find("region")->values<std::int32_t>();
  const auto label = segmented.attributes.find("label")->values<std::int32_t>();
  EXPECT_GE(scanfit::adjusted_rand_index(region, label), 0.9);
  const Shape moved = read_shape(projected).shape;
  const Shape exact = read_shape(truth).shape;
  ASSERT_EQ(moved.triangles.size(), segmented.triangles.size());
  EXPECT_LT(scanfit::distance_to_truth(moved.positions, exact).rms, 0.5 * scanfit::distance_to_truth(segmented.positions, exact).rms);
  // --method mesh on a cloud is bad input.
  const std::string cloud = (dir_ / "cloud.ply").string();
  ASSERT_EQ(run("generate primitives " + cloud + " --n 5000 -q").status, 0);
  const Outcome bad = run("segment " + cloud + " " + (dir_ / "x.ply").string() + " --method mesh");
  EXPECT_EQ(bad.status, 1);
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
}

TEST_F(Segment, BadInputIsOneLineErrorNamingTheFile) {
  const fs::path bad = file("bad.xyz", "1 2 3\n4 5\n");
  const Outcome o = run("segment " + bad.string() + " " + (dir_ / "out.ply").string());
  EXPECT_EQ(o.status, 1);
  EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
  EXPECT_NE(o.err.find("bad.xyz"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(dir_ / "out.ply"));
}

}  // namespace
