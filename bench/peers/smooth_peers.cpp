// Peer comparison: scanfit smooth() against CGAL jet_smooth_point_set and PCL MovingLeastSquares on
// the same synthetic panel cloud, scored by RMS distance to the noise-free truth. Prints a markdown
// table. Usage: smooth_peers [--points N] [--runs R]
//   N: cloud size (default: the panel's default, ~200k points); R: runs per method, the fastest
//   reported (default 3; the machine is shared, and the minimum is the least disturbed run).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <numbers>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/jet_smooth_point_set.h>
#include <CGAL/tags.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/mls.h>

#include "scanfit/core/parallel.h"
#include "scanfit/neighbors/graph.h"
#include "scanfit/neighbors/scan_context.h"
#include "scanfit/neighbors/spacing.h"
#include "scanfit/smoothing/smooth.h"
#include "scanfit/synthetic/generate.h"
#include "scanfit/synthetic/score.h"

namespace {

// Both peers are asked for about the same neighbourhood size: CGAL by count, PCL through a radius.
constexpr unsigned peer_k = 24;
constexpr unsigned pcl_threads = 2;

using Clock = std::chrono::steady_clock;
using Points = std::vector<Eigen::Vector3f>;

// Wall time and process CPU time (all threads) of one timed section. CPU / wall shows how many of
// the threads a method asked for it actually got on this shared machine.
class Stopwatch {
 public:
  Stopwatch() : wall_(Clock::now()), cpu_(std::clock()) {}
  double wall() const { return std::chrono::duration<double>(Clock::now() - wall_).count(); }
  double cpu() const { return double(std::clock() - cpu_) / CLOCKS_PER_SEC; }

 private:
  Clock::time_point wall_;
  std::clock_t cpu_;
};

struct Row {
  std::string method;
  std::string threads;
  double time = 0.0;  // wall seconds; 0 for the unsmoothed input
  double cpu = 0.0;   // CPU seconds over all threads
  double rms = 0.0;
  std::size_t points_out = 0;
};

Row run_scanfit(const scanfit::Shape& scan, const scanfit::Shape& truth) {
  const Stopwatch watch;
  // The graph is part of the time: a user smoothing a cloud has to build it.
  scanfit::ScanContext context(scan);
  const scanfit::SmoothResult result = scanfit::smooth(context);
  const double time = watch.wall(), cpu = watch.cpu();
  return {"scanfit smooth (defaults)", fmt::format("{} (TBB)", scanfit::ThreadLimit::current()), time, cpu,
          scanfit::distance_to_truth(result.positions, truth).rms, result.positions.size()};
}

Row run_cgal(const scanfit::Shape& scan, const scanfit::Shape& truth) {
  using Point = CGAL::Epick::Point_3;
  std::vector<Point> points;
  points.reserve(scan.size());
  for (const Eigen::Vector3f& p : scan.positions) points.emplace_back(p.x(), p.y(), p.z());

  constexpr bool parallel = std::is_same_v<CGAL::Parallel_if_available_tag, CGAL::Parallel_tag>;
  const Stopwatch watch;
  // Degrees 2 (fitting and Monge) are CGAL's defaults, spelled out to match scanfit's order 2.
  CGAL::jet_smooth_point_set<CGAL::Parallel_if_available_tag>(
      points, peer_k, CGAL::parameters::degree_fitting(2).degree_monge(2));
  const double time = watch.wall(), cpu = watch.cpu();

  Points smoothed;
  smoothed.reserve(points.size());
  for (const Point& p : points) smoothed.emplace_back(float(p.x()), float(p.y()), float(p.z()));
  return {fmt::format("CGAL jet_smooth_point_set k={}", peer_k),
          parallel ? fmt::format("{} (TBB)", scanfit::ThreadLimit::current()) : std::string("1 (no TBB)"), time, cpu,
          scanfit::distance_to_truth(smoothed, truth).rms, smoothed.size()};
}

struct PclRow {
  Row row;
  double mean_neighbors = 0.0;  // within the radius, over a sample: checks the radius chosen from the density
};

double time_of(const Row& row) { return row.time; }
double time_of(const PclRow& pcl) { return pcl.row.time; }

PclRow run_pcl(const scanfit::Shape& scan, const scanfit::Shape& truth, double radius) {
  const auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(scan.size());
  for (const Eigen::Vector3f& p : scan.positions) cloud->emplace_back(p.x(), p.y(), p.z());

  pcl::MovingLeastSquares<pcl::PointXYZ, pcl::PointNormal> mls;
  mls.setInputCloud(cloud);
  const auto tree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  mls.setSearchMethod(tree);
  mls.setPolynomialOrder(2);
  mls.setSearchRadius(radius);
  // NONE projects each input point onto its own fit: one output point per input point.
  mls.setUpsamplingMethod(pcl::MovingLeastSquares<pcl::PointXYZ, pcl::PointNormal>::NONE);
  // Only positions are scored, and CGAL computes no normals either.
  mls.setComputeNormals(false);
  mls.setNumberOfThreads(pcl_threads);

  pcl::PointCloud<pcl::PointNormal> output;
  const Stopwatch watch;
  mls.process(output);  // builds the k-d tree too, so the time includes it as scanfit's includes its graph
  const double time = watch.wall(), cpu = watch.cpu();

  // The output order follows OpenMP's per-thread chunks, not the input; the score does not depend on order.
  Points smoothed;
  smoothed.reserve(output.size());
  for (const pcl::PointNormal& p : output) smoothed.emplace_back(p.x, p.y, p.z);
  // After the timing: the tree MLS built holds the input cloud.
  const std::size_t step = std::max<std::size_t>(1, cloud->size() / 1000);
  std::size_t sampled = 0, found = 0;
  pcl::Indices indices;
  std::vector<float> distances;
  for (std::size_t i = 0; i < cloud->size(); i += step, ++sampled)
    found += tree->radiusSearch((*cloud)[i], radius, indices, distances);

  return {{fmt::format("PCL MLS order 2, r={:.4f}", radius), fmt::format("{} (OpenMP)", pcl_threads), time, cpu,
           smoothed.empty() ? 0.0 : scanfit::distance_to_truth(smoothed, truth).rms, smoothed.size()},
          double(found) / double(sampled)};
}

struct Options {
  std::size_t points = 0;  // 0 = the panel's default size
  int runs = 3;
};

Options parse_options(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; i += 2) {
    const std::string_view flag = argv[i];
    char* end = nullptr;
    const unsigned long long value = i + 1 < argc ? std::strtoull(argv[i + 1], &end, 10) : 0;
    if (value == 0 || *end != '\0' || (flag != "--points" && flag != "--runs")) {
      fmt::print(stderr, "usage: {} [--points N] [--runs R]\n", argv[0]);
      std::exit(2);
    }
    if (flag == "--points") options.points = value;
    else options.runs = int(value);
  }
  return options;
}

// The fastest of `runs` calls; every call smooths the same input, so the scores agree.
template <class Run>
auto fastest(int runs, Run run) {
  auto best = run();
  for (int i = 1; i < runs; ++i) {
    auto next = run();
    if (time_of(next) < time_of(best)) best = std::move(next);
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) try {
  const Options options = parse_options(argc, argv);
  scanfit::GenerateResult panel = scanfit::generate("panel", {.points = options.points});
  scanfit::Shape& scan = panel.scan;
  scan.normals.clear();  // a real scan comes without normals; every method estimates its own
  const scanfit::Shape& truth = panel.truth;

  const double spacing = scanfit::mean_spacing(scan);
  // A disc of this radius holds about peer_k points at the cloud's density (area per point = spacing^2).
  const double radius = std::sqrt(peer_k * spacing * spacing / std::numbers::pi);

  std::vector<Row> rows;
  rows.push_back(
      {"input (unsmoothed)", "-", 0.0, 0.0, scanfit::distance_to_truth(scan.positions, truth).rms, scan.size()});
  rows.push_back(fastest(options.runs, [&] { return run_scanfit(scan, truth); }));
  rows.push_back(fastest(options.runs, [&] { return run_cgal(scan, truth); }));
  const PclRow pcl = fastest(options.runs, [&] { return run_pcl(scan, truth, radius); });
  rows.push_back(pcl.row);
  const Row& base = rows[1];

  fmt::print("panel cloud: {} points, mean spacing {:.4f} mm; PCL radius {:.4f} mm for ~{} neighbours "
             "(measured mean {:.1f}, the point included); fastest of {} run(s)\n\n",
             scan.size(), spacing, radius, peer_k, pcl.mean_neighbors, options.runs);
  fmt::print("| method | threads | time (s) | CPU / wall | RMS to truth (mm) | time / scanfit | RMS / scanfit "
             "| points out |\n");
  fmt::print("|---|---|---:|---:|---:|---:|---:|---:|\n");
  for (const Row& row : rows) {
    const bool timed = row.time > 0.0;
    fmt::print("| {} | {} | {} | {} | {:.5f} | {} | {:.2f} | {}{} |\n", row.method, row.threads,
               timed ? fmt::format("{:.3f}", row.time) : "-", timed ? fmt::format("{:.2f}", row.cpu / row.time) : "-",
               row.rms, timed ? fmt::format("{:.2f}", row.time / base.time) : "-", row.rms / base.rms, row.points_out,
               row.points_out == scan.size() ? "" : " (dropped points)");
  }
  return 0;
} catch (const std::exception& e) {
  fmt::print(stderr, "smooth_peers: {}\n", e.what());
  return 1;
}
