// End-to-end tests of the command-line contract (../shared/design/CLI.md): exit codes, one-line
// errors naming the file, reports, determinism across thread counts.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_fixture.h"

namespace {

using scanfit::test::Cli;
using scanfit::test::Outcome;
using scanfit::test::slurp;
namespace fs = std::filesystem;

TEST_F(Cli, VersionAndHelp) {
  EXPECT_EQ(run("--version").status, 0);
  const Outcome help = run("--help");
  EXPECT_EQ(help.status, 0);
  for (const char* command : {"info", "generate", "smooth", "analyze", "segment", "fit", "stitch", "reconstruct",
                              "render", "compare", "pipeline"}) {
    EXPECT_NE(help.out.find(command), std::string::npos) << command;
    const Outcome o = run(std::string(command) + " --help");
    EXPECT_EQ(o.status, 0) << command;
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

TEST_F(Cli, LaterCommandsSaySoAndExitTwo) {
  const Outcome o = run("reconstruct in.ply out.ply --tolerance 3x");
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.err.find("not implemented yet"), std::string::npos) << o.err;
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
