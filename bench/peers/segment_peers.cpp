// Peer comparison: scanfit segment_points() against PCL's NormalEstimationOMP + RegionGrowing on the
// same cloud, scored against its true labels (adjusted Rand index, purity, unassigned, regions). One
// method per process, so that each peak RSS is its own: segment_peers.sh runs the table.
//
// Usage: segment_peers --method scanfit|pcl [--input panel|primitives|FILE] [--points N] [--noise S]
//                      [--label NAME] [--k K] [--neighbours K] [--smoothness DEG] [--curvature C]
//                      [--smoothness-factor F] [--curvature-factor F] [--min-cluster M] [--tutorial] [--header]
//   --input: a `generate` kind (default panel) or a file read by read_shape (its labels: --label,
//   default `label`, else `segment_index`). --points / --noise: the generator's (default its own
//   size, noise 0.05). PCL settings: 0 (the default) = chosen from the data, see choose_thresholds()
//   (the factors, default 3, multiply the medians there);
//   --tutorial = the PCL region growing tutorial's values verbatim. --header prints the table's head.
// Prints one markdown table row on stdout and the details on stderr.

#include <malloc.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include <pcl/features/normal_3d_omp.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/region_growing.h>

#include "scanfit/core/parallel.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/geometry/shape.h"
#include "scanfit/io/read.h"
#include "scanfit/neighbors/scan_context.h"
#include "scanfit/neighbors/spacing.h"
#include "scanfit/segmentation/segment_points.h"
#include "scanfit/synthetic/generate.h"
#include "scanfit/synthetic/score.h"

namespace {

using Clock = std::chrono::steady_clock;
constexpr int pcl_threads = 2;  // NormalEstimationOMP; RegionGrowing itself runs on one thread

// The PCL region growing tutorial (segmentation/region_growing_segmentation): normals from 50
// neighbours, 30 neighbours per point in growth, smoothness 3 degrees, curvature 1.0 (no point is
// stopped by it: PCL's curvature is at most 1/3), clusters of 50 to 1,000,000 points.
constexpr unsigned tutorial_k = 50;
constexpr unsigned tutorial_neighbours = 30;
constexpr double tutorial_smoothness_deg = 3.0;
constexpr double tutorial_curvature = 1.0;
constexpr std::size_t tutorial_min_cluster = 50;
constexpr std::size_t tutorial_max_cluster = 1000000;
constexpr unsigned adapted_k = 24;

double cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

// A field of /proc/self/status in bytes (VmRSS, VmHWM), 0 if absent.
std::size_t status_bytes(std::string_view field) {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.starts_with(field) && line.size() > field.size() && line[field.size()] == ':')
      return std::size_t(std::strtoull(line.c_str() + field.size() + 1, nullptr, 10)) * 1024;
  return 0;
}

// Peak RSS of the timed section alone: the heap that input preparation freed goes back to the
// system (malloc_trim), and the kernel's high-water mark restarts from the current RSS ("5" in
// clear_refs, Linux >= 4.0). ru_maxrss, the whole process's peak, is reported beside it.
struct MemoryWatch {
  std::size_t before = 0;
  bool reset = false;

  MemoryWatch() {
    malloc_trim(0);
    reset = bool(std::ofstream("/proc/self/clear_refs") << "5");
    before = status_bytes("VmRSS");
  }
  std::size_t peak() const { return status_bytes("VmHWM"); }
};

std::size_t process_peak() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return std::size_t(usage.ru_maxrss) * 1024;
}

struct Options {
  std::string method;
  std::string input = "panel";
  std::size_t points = 0;
  double noise = 0.05;
  std::string label;
  unsigned k = 0, neighbours = 0;
  double smoothness_deg = 0.0, curvature = 0.0;
  double smoothness_factor = 3.0, curvature_factor = 3.0;  // of the medians, when the threshold is 0
  std::size_t min_cluster = 0;
  bool tutorial = false, header = false;
};

[[noreturn]] void usage(const char* program) {
  fmt::print(stderr,
             "usage: {} --method scanfit|pcl [--input panel|primitives|FILE] [--points N] [--noise S] [--label NAME]\n"
             "       [--k K] [--neighbours K] [--smoothness DEG] [--curvature C] [--smoothness-factor F]\n"
             "       [--curvature-factor F] [--min-cluster M] [--tutorial] [--header]\n",
             program);
  std::exit(2);
}

Options parse_options(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string_view flag = argv[i];
    if (flag == "--tutorial") { o.tutorial = true; continue; }
    if (flag == "--header") { o.header = true; continue; }
    if (i + 1 >= argc) usage(argv[0]);
    const char* value = argv[++i];
    char* end = nullptr;
    const double number = std::strtod(value, &end);
    const bool numeric = *end == '\0' && number >= 0.0;
    if (flag == "--method") o.method = value;
    else if (flag == "--input") o.input = value;
    else if (flag == "--label") o.label = value;
    else if (!numeric) usage(argv[0]);
    else if (flag == "--points") o.points = std::size_t(number);
    else if (flag == "--noise") o.noise = number;
    else if (flag == "--k") o.k = unsigned(number);
    else if (flag == "--neighbours") o.neighbours = unsigned(number);
    else if (flag == "--smoothness") o.smoothness_deg = number;
    else if (flag == "--curvature") o.curvature = number;
    else if (flag == "--smoothness-factor") o.smoothness_factor = number;
    else if (flag == "--curvature-factor") o.curvature_factor = number;
    else if (flag == "--min-cluster") o.min_cluster = std::size_t(number);
    else usage(argv[0]);
  }
  if (o.method != "scanfit" && o.method != "pcl" && !o.header) usage(argv[0]);
  return o;
}

// The input as both methods get it: float positions (no normals: each method estimates its own)
// and the true label of each point.
struct Input {
  std::string name;
  scanfit::PositionVector positions;
  std::vector<std::int32_t> labels;
  std::size_t truth_regions = 0;
  double spacing = 0.0;
};

std::vector<std::int32_t> int_column(const scanfit::Shape& shape, std::string_view name) {
  const scanfit::Attribute* column = shape.attributes.find(name);
  if (!column) throw std::runtime_error(fmt::format("the input has no vertex property '{}'", name));
  std::vector<std::int32_t> out(shape.size());
  for (std::size_t i = 0; i < shape.size(); ++i) out[i] = std::int32_t(column->get(i));
  return out;
}

Input load_input(const Options& o) {
  Input in;
  scanfit::Shape shape;
  std::string label = o.label;
  if (o.input == "panel" || o.input == "primitives") {
    shape = std::move(scanfit::generate(o.input, {.points = o.points, .noise = o.noise}).scan);
    in.name = fmt::format("{} (noise {})", o.input, o.noise);
    if (label.empty()) label = std::string(scanfit::prop::k_label);
  } else {
    shape = std::move(scanfit::read_shape(o.input).shape);
    in.name = std::filesystem::path(o.input).filename().string();
    if (label.empty())
      label = shape.attributes.contains(scanfit::prop::k_label) ? std::string(scanfit::prop::k_label) : "segment_index";
  }
  in.labels = int_column(shape, label);
  in.spacing = scanfit::mean_spacing(shape);
  in.positions = std::move(shape.positions);
  std::vector<std::int32_t> distinct = in.labels;
  std::sort(distinct.begin(), distinct.end());
  in.truth_regions = std::size_t(std::unique(distinct.begin(), distinct.end()) - distinct.begin());
  return in;
}

struct Outcome {
  std::string method, settings, threads;
  std::vector<std::int32_t> regions;  // per point, -1 unassigned
  std::size_t region_count = 0;
  double wall = 0.0, cpu = 0.0;
  std::size_t peak = 0, before = 0;
  bool peak_reset = false;
};

Outcome run_scanfit(const Input& in) {
  Outcome out{.method = "scanfit segment_points", .settings = "defaults",
              .threads = fmt::format("{} (TBB)", scanfit::ThreadLimit::current())};
  const MemoryWatch memory;
  const double cpu0 = cpu_seconds();
  const Clock::time_point t0 = Clock::now();
  scanfit::Shape shape;
  shape.positions = in.positions;
  scanfit::ScanContext context(std::move(shape), {.keep_kd_tree = false});
  scanfit::SegmentResult result = scanfit::segment_points(context);
  out.wall = std::chrono::duration<double>(Clock::now() - t0).count();
  out.cpu = cpu_seconds() - cpu0;
  out.peak = memory.peak();
  out.before = memory.before;
  out.peak_reset = memory.reset;
  out.region_count = result.regions.size();
  out.regions = std::move(result.region);
  fmt::print(stderr, "scanfit: k {}, growth_k {}, sigma {:.4g}, eps0 {:.4g}, eps1 {:.2f} deg, min_region {}, {:.2f} s features + {:.2f} s growth\n",
             scanfit::SegmentParams{}.k, scanfit::SegmentParams{}.growth_k, result.noise_sigma, result.distance,
             result.angle * 180.0 / std::numbers::pi, result.min_region, result.seconds_features, result.seconds_growth);
  return out;
}

// What RegionGrowing is given. Counts of neighbours are relative to the density already; the
// tutorial's 50 for the normals is lowered to 24 because the band of mixed normals on either side of
// an edge is about the neighbourhood's radius, sqrt(k / pi) spacings (4.0 at k = 50, 2.8 at 24),
// and RegionGrowing leaves that band unassigned (it has no absorption step). The thresholds come
// from the cloud's own normals (choose_thresholds()).
struct PclSettings {
  unsigned k = 0;              // neighbours of each normal's covariance
  unsigned neighbours = 0;     // neighbours per point in growth
  double smoothness = 0.0;     // radians
  double curvature = 0.0;      // PCL curvature, lambda0 / (lambda0 + lambda1 + lambda2)
  std::size_t min_cluster = 0, max_cluster = 0;
  double median_angle = 0.0;      // radians: median angle between a point's normal and its growth neighbours'
  double median_curvature = 0.0;  // of the sample
};

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto middle = values.begin() + std::ptrdiff_t(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

// Thresholds from the normals just estimated (inside the timing: a user has to do it too), on every
// m-th point (at most 10,000), with the tree the normals were estimated on: the median angle
// between a point's normal and those of its `neighbours` nearest points (exactly the pairs that
// RegionGrowing tests) and the median curvature. Edges hold a small share of the points, so both
// medians are those of the surfaces' interiors: the noise. As scanfit's own G1 rule (3 x the median
// normal noise): smoothness = 3 x the median angle, at least the tutorial's 3 degrees; curvature =
// 3 x the median curvature. Points past the curvature threshold join a region but do not pass
// growth on; that is what stops regions at edges whose PCA normals turn gradually (the panel's
// 20 degree crease: seen by 24 neighbours, its PCA normals turn over about 5 spacings, a few
// degrees from one point to the next, and pass a smoothness test of 3 degrees or more).
void choose_thresholds(const pcl::PointCloud<pcl::PointXYZ>& cloud, const pcl::PointCloud<pcl::Normal>& normals,
                       pcl::search::KdTree<pcl::PointXYZ>& tree, PclSettings& s, const Options& o) {
  const std::size_t step = std::max<std::size_t>(1, cloud.size() / 10000);
  std::vector<double> angles, curvatures;
  pcl::Indices indices;
  std::vector<float> distances;
  for (std::size_t i = 0; i < cloud.size(); i += step) {
    const Eigen::Vector3f n = normals[i].getNormalVector3fMap();
    if (!n.allFinite()) continue;
    curvatures.push_back(normals[i].curvature);
    tree.nearestKSearch(cloud[i], int(s.neighbours), indices, distances);
    for (const pcl::index_t j : indices) {
      if (std::size_t(j) == i) continue;
      const double c = std::min(1.0, double(std::abs(n.dot(normals[std::size_t(j)].getNormalVector3fMap()))));
      angles.push_back(std::acos(c));
    }
  }
  s.median_angle = median(std::move(angles));
  s.median_curvature = median(std::move(curvatures));
  s.smoothness = o.smoothness_deg > 0.0 ? o.smoothness_deg * std::numbers::pi / 180.0
                                        : std::max(tutorial_smoothness_deg * std::numbers::pi / 180.0, o.smoothness_factor * s.median_angle);
  s.curvature = o.curvature > 0.0 ? o.curvature : o.curvature_factor * s.median_curvature;
}

Outcome run_pcl(Input& in, const Options& o) {
  const std::size_t n = in.positions.size();
  PclSettings s;
  s.k = o.tutorial ? tutorial_k : o.k > 0 ? o.k : adapted_k;
  s.neighbours = o.tutorial ? tutorial_neighbours : o.neighbours > 0 ? o.neighbours : tutorial_neighbours;
  // scanfit's rule for its smallest region, max(100, n / 2000), so both drop fragments of one size.
  s.min_cluster = o.tutorial ? tutorial_min_cluster : o.min_cluster > 0 ? o.min_cluster : std::max<std::size_t>(100, n / 2000);
  s.max_cluster = o.tutorial ? tutorial_max_cluster : n;

  const auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(n);
  for (const Eigen::Vector3f& p : in.positions) cloud->emplace_back(p.x(), p.y(), p.z());
  scanfit::PositionVector().swap(in.positions);  // PCL works on its own copy: the peak is PCL's alone

  Outcome out{.method = "PCL NormalEstimationOMP + RegionGrowing", .threads = fmt::format("{} (OpenMP) + 1", pcl_threads)};
  const MemoryWatch memory;
  const double cpu0 = cpu_seconds();
  const Clock::time_point t0 = Clock::now();

  const auto tree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  const auto normals = pcl::make_shared<pcl::PointCloud<pcl::Normal>>();
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> estimator(pcl_threads);
  estimator.setSearchMethod(tree);
  estimator.setInputCloud(cloud);
  estimator.setKSearch(int(s.k));
  estimator.compute(*normals);

  if (o.tutorial) {
    s.smoothness = tutorial_smoothness_deg * std::numbers::pi / 180.0;
    s.curvature = tutorial_curvature;
  } else {
    choose_thresholds(*cloud, *normals, *tree, s, o);
  }

  pcl::RegionGrowing<pcl::PointXYZ, pcl::Normal> growing;
  growing.setMinClusterSize(pcl::uindex_t(s.min_cluster));
  growing.setMaxClusterSize(pcl::uindex_t(s.max_cluster));
  growing.setSearchMethod(tree);
  growing.setNumberOfNeighbours(s.neighbours);
  growing.setInputCloud(cloud);
  growing.setInputNormals(normals);
  growing.setSmoothnessThreshold(float(s.smoothness));
  growing.setCurvatureThreshold(float(s.curvature));
  std::vector<pcl::PointIndices> clusters;
  growing.extract(clusters);

  out.wall = std::chrono::duration<double>(Clock::now() - t0).count();
  out.cpu = cpu_seconds() - cpu0;
  out.peak = memory.peak();
  out.before = memory.before;
  out.peak_reset = memory.reset;

  out.regions.assign(n, -1);
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (const pcl::index_t i : clusters[c].indices) out.regions[std::size_t(i)] = std::int32_t(c);
  out.region_count = clusters.size();
  out.settings = fmt::format("{}k {}, neighbours {}, smoothness {:.2f} deg, curvature {:.3g}, clusters >= {}",
                             o.tutorial ? "tutorial: " : "", s.k, s.neighbours, s.smoothness * 180.0 / std::numbers::pi,
                             s.curvature, s.min_cluster);
  if (!o.tutorial)
    fmt::print(stderr, "pcl: median neighbour normal angle {:.3f} deg, median curvature {:.3g}\n",
               s.median_angle * 180.0 / std::numbers::pi, s.median_curvature);
  return out;
}

}  // namespace

int main(int argc, char** argv) try {
  const Options o = parse_options(argc, argv);
  if (o.header) {
    fmt::print("| input | points | method | settings | threads | wall s | CPU s | peak B/pt (process) | B/pt (method) "
               "| ARI | purity | unassigned | regions (truth) |\n");
    fmt::print("|---|---:|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    if (o.method.empty()) return 0;
  }
  Input in = load_input(o);
  const std::size_t n = in.positions.size();
  const double spacing = in.spacing;
  const Outcome out = o.method == "scanfit" ? run_scanfit(in) : run_pcl(in, o);

  const std::size_t unassigned = std::size_t(std::count(out.regions.begin(), out.regions.end(), -1));
  const double ari = scanfit::adjusted_rand_index(out.regions, in.labels);
  const double purity = scanfit::purity(out.regions, in.labels);
  const double per_point = 1.0 / double(n);
  // Per region: its size and its majority label's share; per true label: how much of it no region has.
  {
    std::map<std::pair<std::int32_t, std::int32_t>, std::size_t> pairs;  // (region, label) -> points
    std::map<std::int32_t, std::size_t> label_points, label_unassigned;
    for (std::size_t i = 0; i < n; ++i) {
      ++pairs[{out.regions[i], in.labels[i]}];
      ++label_points[in.labels[i]];
      if (out.regions[i] < 0) ++label_unassigned[in.labels[i]];
    }
    std::map<std::int32_t, std::pair<std::int32_t, std::size_t>> majority;  // region -> (label, points)
    std::map<std::int32_t, std::size_t> region_points;
    for (const auto& [key, count] : pairs) {
      region_points[key.first] += count;
      if (count > majority[key.first].second) majority[key.first] = {key.second, count};
    }
    for (const auto& [region, points] : region_points)
      if (region >= 0)
        fmt::print(stderr, "  region {}: {} points, {:.1f}% label {}\n", region, points,
                   100.0 * double(majority[region].second) / double(points), majority[region].first);
    for (const auto& [label, points] : label_points)
      fmt::print(stderr, "  label {}: {} points, {:.1f}% unassigned\n", label, points,
                 100.0 * double(label_unassigned[label]) / double(points));
  }
  fmt::print(stderr, "{}: {} points, mean spacing {:.4g}; RSS before the method {:.1f} MB, its peak {:.1f} MB{}, process peak {:.1f} MB\n",
             in.name, n, spacing, double(out.before) * 1e-6, double(out.peak) * 1e-6,
             out.peak_reset ? "" : " (high-water mark not reset: the process's)", double(process_peak()) * 1e-6);
  fmt::print("| {} | {} | {} | {} | {} | {:.2f} | {:.2f} | {:.0f} | {:.0f} | {:.3f} | {:.3f} | {:.2f}% | {} ({}) |\n", in.name, n,
             out.method, out.settings, out.threads, out.wall, out.cpu, double(process_peak()) * per_point,
             double(out.peak - std::min(out.peak, out.before)) * per_point, ari, purity,
             100.0 * double(unassigned) * per_point, out.region_count, in.truth_regions);
  return 0;
} catch (const std::exception& e) {
  fmt::print(stderr, "segment_peers: {}\n", e.what());
  return 1;
}
