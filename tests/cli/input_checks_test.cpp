// What the processing commands refuse and what they do with duplicates and degenerate neighbourhoods:
// one test per case, each checking the exit status and the one line that says what is missing.

#include <chrono>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_fixture.h"
#include "scanfit/io/read.h"

namespace {

using scanfit::test::Cli;
using scanfit::test::Outcome;
using scanfit::test::slurp;
namespace fs = std::filesystem;

class InputChecks : public Cli {
 protected:
  // `command IN OUT` must exit 1 with one line "error: IN: `message`" and write nothing.
  void expect_refused(const std::string& command, const fs::path& input, const std::string& message) const {
    const fs::path output = dir_ / "out.ply";
    const Outcome o = run(command + " " + input.string() + " " + output.string() + " -q");
    EXPECT_EQ(o.status, 1) << command << ": " << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << command << ": " << o.err;
    EXPECT_NE(o.err.find("error: " + input.string() + ": " + message), std::string::npos) << command << ": " << o.err;
    EXPECT_FALSE(fs::exists(output)) << command;
  }

  // 21 points on a line in space, not along an axis.
  fs::path line_file() const {
    std::string text;
    for (int i = 0; i < 21; ++i)
      text += std::to_string(0.1 * i) + " " + std::to_string(5 + 0.2 * i) + " " + std::to_string(0.3 * i) + "\n";
    return file("line.xyz", text);
  }

  // The text of a 5,000-point panel (xyz with normals) followed by `copies` copies of its first line.
  fs::path panel_with_copies(int copies) const {
    const fs::path panel = dir_ / "panel.xyz";
    EXPECT_EQ(run("generate panel " + panel.string() + " --n 5000 -q").status, 0);
    std::string text = slurp(panel);
    const std::string first = text.substr(0, text.find('\n') + 1);
    for (int c = 0; c < copies; ++c) text += first;
    return file("copies.xyz", text);
  }
};

TEST_F(InputChecks, ObjOfOnlyCommentsIsRefusedAsNoPoints) {
  expect_refused("smooth", file("scan.obj", "# exported\n# nothing else\n"), "no points (the file holds only comments)");
}

TEST_F(InputChecks, InfoReportsZeroPointsForAnObjOfOnlyComments) {
  const Outcome o = run("info " + file("scan.obj", "# exported\n").string());
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_EQ(nlohmann::json::parse(o.out)["points"], 0);
}

TEST_F(InputChecks, RandomBytesNamedObjAreNotAnObj) {
  std::mt19937 rng(4);
  std::string bytes(4096, '\0');
  for (char& c : bytes) c = static_cast<char>(rng() & 0xFF);
  const fs::path noise = file("noise.obj", bytes);
  expect_refused("smooth", noise, "line 1: nothing of OBJ recognised");
  expect_input_error(noise, "nothing of OBJ recognised");
}

TEST_F(InputChecks, PlyDeclaringXTwiceIsRejectedAtItsLine) {
  expect_input_error(file("x2.ply",
                          "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float x\n"
                          "property float y\nproperty float z\nend_header\n1 2 3 4\n"),
                     "line 5: duplicate property 'x' in element 'vertex'");
}

TEST_F(InputChecks, PlyDeclaringTheVertexElementTwiceIsRejectedAtItsLine) {
  expect_input_error(file("v2.ply",
                          "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                          "property float z\nelement vertex 1\nproperty float x\nend_header\n1 2 3\n4\n"),
                     "line 7: duplicate element 'vertex'");
}

TEST_F(InputChecks, BinaryStlOfZeroTrianglesIsRefusedAsNoPoints) {
  std::string bytes(84, '\0');  // an 80-byte header and a count of 0
  expect_refused("smooth", file("empty.stl", bytes), "no points (the binary STL declares 0 triangles)");
}

TEST_F(InputChecks, AsciiStlOfSolidAloneIsRefusedAsNoPoints) {
  expect_refused("smooth", file("solid.stl", "solid part\nendsolid part\n"), "no points (the solid holds no facets)");
}

TEST_F(InputChecks, PcdOfOnlyNanPointsIsRefusedAsNoPoints) {
  const fs::path nan = file("nan.pcd",
                            "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
                            "POINTS 3\nDATA ascii\nnan nan nan\nnan nan nan\nnan 0 0\n");
  expect_refused("smooth", nan, "no points (all 3 points are NaN or infinite)");
}

TEST_F(InputChecks, SinglePointIsRefusedBySmoothAnalyzeAndSegment) {
  const fs::path one = file("one.xyz", "1 2 3\n");
  for (const char* command : {"smooth", "analyze", "segment"})
    expect_refused(command, one, std::string("1 point; ") + command + " needs a surface");
}

TEST_F(InputChecks, CollinearPointsAreRefusedBySmoothAnalyzeAndSegment) {
  const fs::path line = line_file();
  for (const char* command : {"smooth", "analyze", "segment"})
    expect_refused(command, line, std::string("all 21 points lie on a line; ") + command + " needs a surface");
}

TEST_F(InputChecks, CopiesOfOnePointAreRefusedAsOnePosition) {
  std::string text;
  for (int c = 0; c < 50; ++c) text += "1 2 3\n";
  expect_refused("analyze", file("stalled.xyz", text), "all 50 points are at one position; analyze needs a surface");
}

TEST_F(InputChecks, ThousandsOfCopiesOfAPointAreMergedAndWrittenBackToEachCopy) {
  // 5,000 copies of one point of a 5,000-point scan: quadratic in the copies, this took over 60 s.
  const fs::path copies = panel_with_copies(5000);
  for (const char* command : {"smooth", "analyze", "segment"}) {
    const fs::path output = dir_ / (std::string(command) + ".ply");
    const fs::path report = dir_ / (std::string(command) + ".json");
    const auto start = std::chrono::steady_clock::now();
    const Outcome o =
        run(std::string(command) + " " + copies.string() + " " + output.string() + " --report " + report.string() + " -q");
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_EQ(o.status, 0) << command << ": " << o.err;
    EXPECT_LT(seconds, 10.0) << command;
    const auto r = nlohmann::json::parse(slurp(report));
    const std::size_t points = r["input"]["points"];
    EXPECT_EQ(r["duplicate_points"], 5000) << command;
    const scanfit::Shape out = scanfit::read_shape(output).shape;
    ASSERT_EQ(out.size(), points) << command;
    const std::size_t first_copy = points - 5000;
    for (std::size_t i = first_copy; i < points; ++i) ASSERT_EQ(out.positions[i], out.positions[0]) << command << " " << i;
    for (const scanfit::Attribute& column : out.attributes)
      for (std::size_t i = first_copy; i < points; ++i)
        ASSERT_EQ(column.get(i), column.get(0)) << command << " " << column.name() << " " << i;
  }
}

TEST_F(InputChecks, SegmentProjectsEveryCopyAsItsPoint) {
  const fs::path copies = panel_with_copies(2000);
  const fs::path projected = dir_ / "projected.ply";
  const Outcome o = run("segment " + copies.string() + " " + (dir_ / "segmented.ply").string() + " --project " +
                        projected.string() + " -q");
  ASSERT_EQ(o.status, 0) << o.err;
  const scanfit::Shape out = scanfit::read_shape(projected).shape;
  ASSERT_EQ(out.size(), scanfit::read_shape(copies).shape.size());
  for (std::size_t i = out.size() - 2000; i < out.size(); ++i) ASSERT_EQ(out.positions[i], out.positions[0]) << i;
}

TEST_F(InputChecks, DegenerateNeighbourhoodsAreLeftInPlaceAndCounted) {
  // A flat patch of 3,000 points, a straight strand of 30 far from it and 3 points nearly at one spot.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::string text;
  for (int i = 0; i < 3000; ++i)
    text += std::to_string(u(rng)) + " " + std::to_string(u(rng)) + " " + std::to_string(0.01 * u(rng)) + "\n";
  for (int i = 0; i < 30; ++i) text += std::to_string(5 + 0.02 * i) + " 5 5\n";
  for (int i = 0; i < 3; ++i) text += "9 9 " + std::to_string(9 + 1e-5 * i) + "\n";
  const fs::path scan = file("strand.xyz", text);
  const scanfit::Shape input = scanfit::read_shape(scan).shape;
  for (const char* command : {"smooth", "analyze"}) {
    const fs::path output = dir_ / "out.ply";
    const fs::path report = dir_ / "report.json";
    const Outcome o =
        run(std::string(command) + " " + scan.string() + " " + output.string() + " --report " + report.string() + " -q");
    ASSERT_EQ(o.status, 0) << command << ": " << o.err;
    EXPECT_EQ(nlohmann::json::parse(slurp(report))["unfitted"], 33) << command;
    const scanfit::Shape out = scanfit::read_shape(output).shape;
    for (std::size_t i = 3000; i < input.size(); ++i)
      EXPECT_EQ(out.positions[i], input.positions[i]) << command << " " << i;
  }
}

}  // namespace
