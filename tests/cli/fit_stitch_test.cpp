// End-to-end tests of `fit` and `stitch` (CLI.md): outputs, report keys, exit codes, one-line errors.

#include <nlohmann/json.hpp>

#include "cli/cli_fixture.h"

namespace {

using scanfit::test::Cli;
using scanfit::test::Outcome;
using scanfit::test::slurp;
namespace fs = std::filesystem;

class FitStitch : public Cli {
 protected:
  // One-line error naming `name`, exit 1, nothing on stdout.
  void expect_error(const std::string& args, const std::string& name) const {
    const Outcome o = run(args);
    EXPECT_EQ(o.status, 1) << args << "\n" << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
    EXPECT_NE(o.err.find("error: " + name), std::string::npos) << o.err;
    EXPECT_TRUE(o.out.empty()) << o.out;
  }
};

TEST_F(FitStitch, FitThenStitchThePlanes) {
  const std::string scan = (dir_ / "planes.ply").string();
  const std::string surfaces = (dir_ / "surfaces.json").string();
  const std::string out = (dir_ / "stitched.ply").string();
  const std::string stitched = (dir_ / "stitched.json").string();
  const std::string report = (dir_ / "report.json").string();
  ASSERT_EQ(run("generate planes-gap " + scan + " -q").status, 0);
  const Outcome fit = run("fit " + scan + " " + surfaces + " --report " + report + " -q");
  ASSERT_EQ(fit.status, 0) << fit.err;
  const auto s = nlohmann::json::parse(slurp(surfaces));
  ASSERT_EQ(s["surfaces"].size(), 2u);
  for (const auto& surface : s["surfaces"]) {
    EXPECT_EQ(surface["type"], "plane");
    for (const char* key : {"id", "region", "normal", "offset", "points", "rms", "max_error"}) EXPECT_TRUE(surface.contains(key)) << key;
  }
  EXPECT_EQ(nlohmann::json::parse(slurp(report))["surfaces"], 2);

  const Outcome st = run("stitch " + scan + " " + surfaces + " " + out + " " + stitched + " --report " + report + " -q");
  ASSERT_EQ(st.status, 0) << st.err;
  const auto r = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(r["command"], "stitch");
  ASSERT_EQ(r["pairs"].size(), 1u);
  for (const char* key : {"a", "b", "gap_before", "gap_after", "points_added"}) EXPECT_TRUE(r["pairs"][0].contains(key)) << key;
  EXPECT_LT(r["pairs"][0]["gap_after"].get<double>(), r["pairs"][0]["gap_before"].get<double>());
  const auto s2 = nlohmann::json::parse(slurp(stitched));
  EXPECT_EQ(s2["surfaces"].size(), 2u);
  ASSERT_EQ(s2["continuity"].size(), 1u);
  EXPECT_TRUE(s2["continuity"][0]["before"].contains("gap_max"));
  EXPECT_TRUE(s2["continuity"][0]["after"].contains("angle_mean"));
  const auto info = nlohmann::json::parse(run("info " + out).out);
  bool has_stitched = false;
  for (const auto& p : info["properties"]) has_stitched |= p["name"] == "stitched" && p["type"] == "int";
  EXPECT_TRUE(has_stitched) << info["properties"].dump();
  // Same result on one thread as on two.
  const std::string one = (dir_ / "one.json").string();
  ASSERT_EQ(run("stitch " + scan + " " + surfaces + " " + out + " " + one + " --threads 1 -q").status, 0);
  ASSERT_EQ(run("stitch " + scan + " " + surfaces + " " + out + " " + stitched + " --threads 2 -q").status, 0);
  EXPECT_EQ(slurp(one), slurp(stitched));
}

TEST_F(FitStitch, TypesAndUsage) {
  const std::string scan = (dir_ / "cs.ply").string();
  const std::string surfaces = (dir_ / "s.json").string();
  ASSERT_EQ(run("generate cylinder-sphere " + scan + " -q").status, 0);
  ASSERT_EQ(run("fit " + scan + " " + surfaces + " -q").status, 0);
  const auto s = nlohmann::json::parse(slurp(surfaces));
  ASSERT_EQ(s["surfaces"].size(), 2u);
  EXPECT_EQ(s["surfaces"][0]["type"], "cylinder");
  EXPECT_EQ(s["surfaces"][1]["type"], "sphere");
  // Planes only: still one surface per region.
  ASSERT_EQ(run("fit " + scan + " " + surfaces + " --types plane -q").status, 0);
  EXPECT_EQ(nlohmann::json::parse(slurp(surfaces))["surfaces"][1]["type"], "plane");
  EXPECT_EQ(run("fit " + scan + " " + surfaces + " --types torus -q").status, 2);
  EXPECT_EQ(run("fit " + scan + " " + surfaces + " --types plane,bezier -q").status, 0);
  EXPECT_EQ(run("fit " + scan).status, 2);
  EXPECT_EQ(run("stitch " + scan + " " + surfaces + " a.ply").status, 2);
  EXPECT_EQ(run("stitch " + scan + " " + surfaces + " a.ply b.json --xi -1").status, 2);
}

// The panel's upper piece (label 0, 1000 x 320 mm): beyond one bicubic patch at the scanner's noise,
// held by a spline of a few spans within --tolerance.
TEST_F(FitStitch, PanelUpperPieceIsASplineWithinTheTolerance) {
  const std::string scan = (dir_ / "panel.ply").string();
  const std::string surfaces = (dir_ / "s.json").string();
  ASSERT_EQ(run("generate panel " + scan + " --n 30000 --noise 0.05 -q").status, 0);
  const Outcome fit = run("fit " + scan + " " + surfaces + " --types plane,cylinder,bezier,spline --tolerance 0.06 -q");
  ASSERT_EQ(fit.status, 0) << fit.err;
  const auto s = nlohmann::json::parse(slurp(surfaces));
  ASSERT_EQ(s["surfaces"].size(), 4u);
  const auto& upper = s["surfaces"][0];
  ASSERT_EQ(upper["region"], 0);
  ASSERT_EQ(upper["type"], "spline") << upper.dump();
  // `rms` is over all the region's points; the type was accepted on its inliers (3 robust sigmas).
  EXPECT_LT(upper["rms"].get<double>(), 1.05 * 0.06);
  const int spans_u = upper["spans_u"], spans_v = upper["spans_v"];
  EXPECT_EQ(upper["control_points"].size(), static_cast<std::size_t>((spans_u + 3) * (spans_v + 3)));
  EXPECT_EQ(upper["knots_u"].size(), static_cast<std::size_t>(spans_u + 7));
}

TEST_F(FitStitch, BadInputsAreOneLineErrorsAndWriteNothing) {
  const fs::path scan = file("plain.xyz", "0 0 0\n1 0 0\n0 1 0\n1 1 0\n");
  const std::string out = (dir_ / "s.json").string();
  expect_error("fit " + scan.string() + " " + out, scan.string());  // no region
  expect_error("fit " + (dir_ / "missing.ply").string() + " " + out, (dir_ / "missing.ply").string());
  EXPECT_FALSE(fs::exists(out));

  const std::string labelled = (dir_ / "planes.ply").string();
  ASSERT_EQ(run("generate planes-gap " + labelled + " -q").status, 0);
  const std::string a = (dir_ / "a.ply").string(), b = (dir_ / "b.json").string();
  const fs::path broken = file("broken.json", "{\"surfaces\": [ {\"id\": 0, \"region\": 0, \"type\": \"plane\"");
  expect_error("stitch " + labelled + " " + broken.string() + " " + a + " " + b, broken.string());
  const fs::path radius = file("radius.json", R"({"surfaces": [{"id": 3, "region": 0, "type": "sphere", "center": [0, 0, 0], "radius": 0}]})");
  expect_error("stitch " + labelled + " " + radius.string() + " " + a + " " + b, radius.string() + ": surface 3");
  const fs::path twice = file("twice.json", R"({"surfaces": [{"id": 0, "region": 0, "type": "plane", "normal": [0, 0, 1], "offset": 0},
    {"id": 1, "region": 0, "type": "plane", "normal": [0, 0, 1], "offset": 0}]})");
  expect_error("stitch " + labelled + " " + twice.string() + " " + a + " " + b, twice.string());
  EXPECT_FALSE(fs::exists(a));
  EXPECT_FALSE(fs::exists(b));
  // An unwritable output: exit 1 naming it, no temporary left behind.
  ASSERT_EQ(run("fit " + labelled + " " + out + " -q").status, 0);
  const std::string nowhere = (dir_ / "no-such-dir" / "b.json").string();
  expect_error("stitch " + labelled + " " + out + " " + a + " " + nowhere + " -q", nowhere);
  std::size_t temporaries = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) temporaries += entry.path().string().find(".tmp") != std::string::npos;
  EXPECT_EQ(temporaries, 0u);
}

}  // namespace
