// Far coordinates end to end (a georeferenced or plant-coordinate scan written as double): the same
// regions, curvature and smoothing as the scan at 0, outputs in the input's frame, and unchanged
// points written back to the last bit.

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <random>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/cli_fixture.h"
#include "scanfit/fitting/surface_json.h"
#include "scanfit/io/read.h"
#include "scanfit/io/write.h"
#include "scanfit/synthetic/score.h"

namespace {

using namespace scanfit;
using scanfit::test::Cli;
using scanfit::test::Outcome;
using scanfit::test::slurp;
namespace fs = std::filesystem;

// The shift (a panel in plant coordinates, mm).
const Eigen::Vector3d k_shift(3e6, 4e6, 0.0);

// The panel as a double file at `shift`, each coordinate given sub-float detail (under 1e-6 mm, far
// below the 0.05 mm noise) so that the file holds more than float offsets do, as a double scan does.
Shape shifted(const Shape& panel, const Eigen::Vector3d& shift) {
  Shape out = panel;
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> detail(-1e-6, 1e-6);
  out.origin = shift;
  out.double_coordinates = true;
  out.input_coordinates.resize(panel.size());
  for (std::size_t v = 0; v < panel.size(); ++v) {
    const Eigen::Vector3d p =
        panel.positions[v].cast<double>() + Eigen::Vector3d(detail(random), detail(random), detail(random));
    out.input_coordinates[v] = p + shift;
    out.positions[v] = out.local_position(out.input_coordinates[v]);
  }
  return out;
}

// Bit for bit (a double's value comparison would take -0 for 0).
bool same_bits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  for (int k = 0; k < 3; ++k)
    if (std::bit_cast<std::uint64_t>(a[k]) != std::bit_cast<std::uint64_t>(b[k])) return false;
  return true;
}

std::span<const std::int32_t> ints(const Shape& shape, const char* name) {
  return shape.attributes.find(name)->values<std::int32_t>();
}

class Coordinates : public Cli {
 protected:
  // segment, smooth and analyze of `input` into `tag`-seg.ply (and -s.json), -smooth.ply, -analyzed.ply.
  void run_stages(const fs::path& input, const std::string& tag) const {
    const std::string base = (dir_ / tag).string();
    for (const std::string& args :
         {fmt::format("segment {} {}-seg.ply --surfaces {}-s.json -q", input.string(), base, base),
          fmt::format("smooth {} {}-smooth.ply -q", input.string(), base),
          fmt::format("analyze {} {}-analyzed.ply -q", input.string(), base)}) {
      const Outcome o = run(args);
      ASSERT_EQ(o.status, 0) << args << ": " << o.err;
    }
  }
};

// The double panel at 0 and the same translated by (3e6, 4e6, 0) and by 1e7 on every axis: the
// local frames are one, so regions, curvature and smoothing come out the same to the last bit, and
// every output is in the input's frame.
TEST_F(Coordinates, ShiftedPanelSegmentsAndSmoothsLikeThePanelAtZero) {
  const fs::path panel = dir_ / "panel.ply", truth = dir_ / "truth.ply", near = dir_ / "near.ply";
  ASSERT_EQ(run("generate panel " + panel.string() + " --truth " + truth.string() + " -q").status, 0);
  const Shape float_panel = read_shape(panel).shape;
  write_shape(shifted(float_panel, Eigen::Vector3d::Zero()), near);
  run_stages(near, "near");
  const Shape near_seg = read_shape(dir_ / "near-seg.ply").shape;
  const Shape near_smooth = read_shape(dir_ / "near-smooth.ply").shape;
  const Shape near_analyzed = read_shape(dir_ / "near-analyzed.ply").shape;
  const auto near_h = near_analyzed.attributes.find("mean_curvature")->values<float>();
  const Shape truth_shape = read_shape(truth).shape;
  const double ari_near = adjusted_rand_index(ints(near_seg, "region"), ints(near_seg, "label"));
  const double rms_near = distance_to_truth(near_smooth.positions, truth_shape).rms;

  for (const Eigen::Vector3d& shift : {k_shift, Eigen::Vector3d(1e7, -1e7, 1e7)}) {
    SCOPED_TRACE(fmt::format("shift {} {} {}", shift.x(), shift.y(), shift.z()));
    const fs::path far = dir_ / "far.ply";
    const Shape far_input = shifted(float_panel, shift);
    write_shape(far_input, far);
    // Before: floats from 0 hold coordinates of 3e6 and 4e6 to 0.25 mm, of 1e7 to 1 mm.
    double before_max = 0, before_sum = 0;
    for (const Eigen::Vector3d& p : far_input.input_coordinates)
      for (int a = 0; a < 3; ++a) {
        const double error = std::abs(static_cast<double>(static_cast<float>(p[a])) - p[a]);
        before_max = std::max(before_max, error);
        before_sum += error;
      }
    std::printf("shift (%g, %g, %g): floats from 0 move coordinates by %.4g mm at most, %.4g mm on average\n", shift.x(),
                shift.y(), shift.z(), before_max, before_sum / (3.0 * far_input.size()));

    const Outcome info = run("info " + far.string());
    ASSERT_EQ(info.status, 0) << info.err;
    const auto described = nlohmann::json::parse(info.out);
    EXPECT_NEAR(described["bbox"]["min"][0].get<double>(), shift.x() - 514.6, 1.0);  // the file's frame
    EXPECT_EQ(described["origin"][1].get<double>(), shift.y());
    EXPECT_EQ(described["properties"][0]["type"], "double");

    run_stages(far, "far");
    const Shape far_seg = read_shape(dir_ / "far-seg.ply").shape;
    ASSERT_EQ(far_seg.size(), near_seg.size());

    // Output coordinates: segment moves no point, so every one is the input's to the last bit.
    EXPECT_TRUE(far_seg.double_coordinates);
    std::size_t changed = 0;
    double after_max = 0;
    for (std::size_t v = 0; v < far_seg.size(); ++v) {
      const Eigen::Vector3d written = far_seg.coordinate(v);
      if (!same_bits(written, far_input.input_coordinates[v])) ++changed;
      after_max = std::max(after_max, (written - far_input.input_coordinates[v]).cwiseAbs().maxCoeff());
    }
    std::printf("  segment's output: %zu coordinates changed, by %.3g mm at most\n", changed, after_max);
    EXPECT_EQ(changed, 0u);

    // Regions: the same partition.
    const double ari_far = adjusted_rand_index(ints(far_seg, "region"), ints(far_seg, "label"));
    const double ari_between = adjusted_rand_index(ints(near_seg, "region"), ints(far_seg, "region"));
    std::printf("  ARI against the labels: at 0 %.5f, shifted %.5f; between the two %.5f\n", ari_near, ari_far,
                ari_between);
    EXPECT_EQ(ari_between, 1.0);

    // Surfaces are in the input's frame: read back into the shifted scan's frame, they fit its points.
    const std::vector<SurfaceEntry> far_surfaces = read_surfaces_json(dir_ / "far-s.json", far_seg.origin);
    ASSERT_FALSE(far_surfaces.empty());
    const auto region = ints(far_seg, "region");
    for (const SurfaceEntry& entry : far_surfaces) {
      double sum = 0;
      std::size_t count = 0;
      for (std::size_t v = 0; v < far_seg.size(); ++v)
        if (region[v] == entry.region)
          sum += std::pow(entry.surface.distance(far_seg.positions[v].cast<double>()), 2), ++count;
      EXPECT_NEAR(std::sqrt(sum / static_cast<double>(count)), entry.rms, 0.01 * entry.rms + 1e-6) << entry.id;
    }

    // Curvature: the same field.
    const Shape far_analyzed = read_shape(dir_ / "far-analyzed.ply").shape;
    const auto far_h = far_analyzed.attributes.find("mean_curvature")->values<float>();
    // The local positions differ from those at 0 by the double rounding of the shifted values (2e-9 mm
    // at 1e7), which moves a float offset by one ulp here and there: float noise, no more.
    double h_sum = 0, h_diff = 0;
    std::size_t h_changed = 0;
    for (std::size_t v = 0; v < near_h.size(); ++v) {
      h_sum += std::pow(near_h[v], 2);
      h_diff += std::pow(near_h[v] - far_h[v], 2);
      h_changed += near_h[v] != far_h[v];
    }
    std::printf("  mean curvature: %zu points differ; RMS difference %.3g of the field's RMS %.3g 1/mm\n", h_changed,
                std::sqrt(h_diff / near_h.size()), std::sqrt(h_sum / near_h.size()));
    EXPECT_LT(std::sqrt(h_diff / h_sum), 1e-6);

    // Smoothing: the same points, the far result taken back to the panel's frame.
    const Shape far_smooth = read_shape(dir_ / "far-smooth.ply").shape;
    PositionVector far_back(far_smooth.size());
    double max_between = 0;
    for (std::size_t v = 0; v < far_smooth.size(); ++v) {
      far_back[v] = (far_smooth.coordinate(v) - shift).cast<float>();
      max_between = std::max(max_between, (far_back[v] - near_smooth.positions[v]).cast<double>().norm());
    }
    const double rms_far = distance_to_truth(far_back, truth_shape).rms;
    std::printf("  smoothing RMS to the truth: at 0 %.6f mm, shifted %.6f mm; largest difference %.3g mm\n", rms_near,
                rms_far, max_between);
    EXPECT_LT(max_between, 1e-4);  // two float ulps at 1000 mm
    EXPECT_NEAR(rms_far, rms_near, 1e-3 * rms_near);
  }
}

TEST_F(Coordinates, DoublePlyRoundTripThroughTheCliIsBitForBit) {
  const fs::path panel = dir_ / "panel.ply", far = dir_ / "far.ply", copy = dir_ / "copy.ply";
  ASSERT_EQ(run("generate planes-gap " + panel.string() + " -q").status, 0);
  write_shape(shifted(read_shape(panel).shape, k_shift), far);
  // compare writes A back with a `deviation` column: coordinates untouched.
  const Outcome o = run("compare " + far.string() + " " + far.string() + " " + copy.string() + " -q");
  ASSERT_EQ(o.status, 0) << o.err;
  const Shape a = read_shape(far).shape, b = read_shape(copy).shape;
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t v = 0; v < a.size(); ++v) ASSERT_TRUE(same_bits(a.coordinate(v), b.coordinate(v))) << v;
}

TEST_F(Coordinates, CompareBringsTwoOriginsIntoOneFrame) {
  const fs::path panel = dir_ / "planes.ply", far = dir_ / "far.ply", farther = dir_ / "farther.ply";
  ASSERT_EQ(run("generate planes-gap " + panel.string() + " -q").status, 0);
  const Shape base = read_shape(panel).shape;
  write_shape(shifted(base, k_shift), far);
  // The same points with one more point far out: the reader picks another origin.
  Shape other = shifted(base, k_shift);
  other.input_coordinates.emplace_back(k_shift + Eigen::Vector3d(5000, 0, 0));
  other.positions.push_back(other.local_position(other.input_coordinates.back()));
  other.normals.emplace_back(Eigen::Vector3f::UnitZ());
  other.attributes = {};
  write_shape(other, farther);
  ASSERT_NE(read_shape(far).shape.origin, read_shape(farther).shape.origin);
  const Outcome o = run("compare " + far.string() + " " + farther.string() + " -q");
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_LT(nlohmann::json::parse(o.out)["max"].get<double>(), 1e-3);
}

TEST_F(Coordinates, ExportWritesTheModelInTheInputFrame) {
  const fs::path planes = dir_ / "planes.ply", far = dir_ / "far.ply", seg = dir_ / "seg.ply";
  const fs::path surfaces = dir_ / "s.json", step = dir_ / "model.step";
  ASSERT_EQ(run("generate planes-gap " + planes.string() + " -q").status, 0);
  write_shape(shifted(read_shape(planes).shape, k_shift), far);
  ASSERT_EQ(run("segment " + far.string() + " " + seg.string() + " --surfaces " + surfaces.string() + " -q").status, 0);
  const Outcome o = run("export " + surfaces.string() + " " + step.string() + " --scan " + seg.string() + " -q");
  ASSERT_EQ(o.status, 0) << o.err;
  // Every CARTESIAN_POINT of the shell lies near the scan, at (3e6, 4e6).
  const std::string text = slurp(step);
  std::size_t points = 0, far_points = 0;
  for (std::size_t at = text.find("CARTESIAN_POINT"); at != std::string::npos; at = text.find("CARTESIAN_POINT", at + 1)) {
    const std::size_t open = text.find('(', text.find(',', at));
    double x = 0, y = 0;
    if (std::sscanf(text.c_str() + open, "(%lf,%lf", &x, &y) != 2) continue;
    ++points;
    if (std::abs(x - 3e6) < 1e4 && std::abs(y - 4e6) < 1e4) ++far_points;
  }
  EXPECT_GT(points, 0u);
  EXPECT_GT(far_points, points / 2);  // the rest are axis placements' origins of the analytic surfaces
}

}  // namespace
