// Scores a reconstructed mesh against the truth of a synthetic scan (`scanfit generate ... --truth`),
// for the reconstruction peer comparison (bench/peers/reconstruct_peers.sh). Prints one JSON object.
//
// Usage: reconstruct_score --truth TRUTH.ply --scan SCAN.ply --mesh MESH.ply [--near MM] [--radius MM]
//                          [--min-angle DEG] [--gap SPACINGS]
//   TRUTH: the noise-free points with true normals and `label`; SCAN: the points the mesh was made
//   from; MESH: the reconstruction. --near (default 3, model units): the band around a crease whose
//   truth points are scored apart; --radius (default 3): the ball the dihedral is measured in;
//   --min-angle (default 5): a label boundary whose normals turn by less is no crease (tangent
//   joins); --gap (default 3): the widest gap across a crease, in mean spacings of the truth.
//
// Figures: RMS and 95th percentile of the truth points' exact distances to the mesh, far from and
// near the creases (the distance to the nearest crease sample against --near); the share of crease
// samples whose measured dihedral is within 1 degree of the true one (unmeasurable ones count as
// not), and the mean signed error (negative: rounded); the largest and mean distance of the mesh's vertices to the nearest scan point (surface
// invented away from the data); topology and self-intersections.

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "scanfit/compare/mesh_checks.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/io/read.h"
#include "scanfit/neighbors/kdtree.h"
#include "scanfit/neighbors/spacing.h"

namespace {

struct Options {
  std::string truth, scan, mesh;
  double near = 3.0;
  double radius = 3.0;
  double min_angle_degrees = 5.0;
  double gap_spacings = 3.0;
};

[[noreturn]] void usage(const char* program) {
  fmt::print(stderr,
             "usage: {} --truth TRUTH.ply --scan SCAN.ply --mesh MESH.ply [--near MM] [--radius MM] [--min-angle DEG] "
             "[--gap SPACINGS]\n",
             program);
  std::exit(2);
}

Options parse_options(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string_view flag = argv[i];
    if (i + 1 >= argc) usage(argv[0]);
    const char* value = argv[++i];
    if (flag == "--truth")
      o.truth = value;
    else if (flag == "--scan")
      o.scan = value;
    else if (flag == "--mesh")
      o.mesh = value;
    else if (flag == "--near")
      o.near = std::stod(value);
    else if (flag == "--radius")
      o.radius = std::stod(value);
    else if (flag == "--min-angle")
      o.min_angle_degrees = std::stod(value);
    else if (flag == "--gap")
      o.gap_spacings = std::stod(value);
    else
      usage(argv[0]);
  }
  if (o.truth.empty() || o.scan.empty() || o.mesh.empty()) usage(argv[0]);
  return o;
}

// RMS and 95th percentile (nearest rank) of the selected values.
nlohmann::json spread(std::vector<double> values) {
  if (values.empty()) return {{"points", 0}};
  double sum2 = 0.0;
  for (const double v : values) sum2 += v * v;
  const std::size_t rank =
      std::min(values.size() - 1, static_cast<std::size_t>(std::ceil(0.95 * double(values.size()))) - 1);
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(rank), values.end());
  return {{"points", values.size()}, {"rms", std::sqrt(sum2 / double(values.size()))}, {"p95", values[rank]}};
}

}  // namespace

int main(int argc, char** argv) try {
  using namespace scanfit;
  const Options o = parse_options(argc, argv);
  const Shape truth = read_shape(o.truth).shape;
  const Shape scan = read_shape(o.scan).shape;
  const Shape mesh = read_shape(o.mesh).shape;
  const Attribute* label = truth.attributes.find(prop::k_label);
  if (!truth.has_normals() || label == nullptr) throw InputError(o.truth + ": needs true normals and `label`");
  std::vector<std::int32_t> labels(truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) labels[i] = static_cast<std::int32_t>(label->get(i));

  const double spacing = mean_spacing(truth);
  const std::vector<CreaseSample> creases = truth_creases(truth.positions, truth.normals, labels, o.gap_spacings * spacing,
                                                          o.min_angle_degrees * std::numbers::pi / 180.0);
  const std::vector<double> distances = distances_to_mesh(truth.positions, mesh);
  std::vector<double> far, near;
  if (creases.empty()) {
    far = distances;
  } else {
    std::vector<Eigen::Vector3f> crease_points(creases.size());
    for (std::size_t k = 0; k < creases.size(); ++k) crease_points[k] = creases[k].point.cast<float>();
    const KdTree crease_tree(crease_points);
    std::vector<std::uint8_t> is_near(truth.size());
    parallel_for(truth.size(), [&](std::size_t i) {
      thread_local std::vector<Neighbor> nearest;
      crease_tree.knn(truth.positions[i], 1, nearest);
      is_near[i] = std::sqrt(double(nearest.front().distance2)) <= o.near;
    });
    for (std::size_t i = 0; i < truth.size(); ++i) (is_near[i] ? near : far).push_back(distances[i]);
  }

  const std::vector<double> dihedral = crease_angle_errors(mesh, creases, o.radius);
  std::size_t within_degree = 0, measured = 0;
  std::vector<double> dihedral_errors;
  double signed_sum = 0.0;
  for (const double e : dihedral) {
    if (std::isnan(e)) continue;
    ++measured;
    signed_sum += e * 180.0 / std::numbers::pi;
    within_degree += std::abs(e) <= std::numbers::pi / 180.0;
    dihedral_errors.push_back(std::abs(e) * 180.0 / std::numbers::pi);
  }

  const KdTree scan_tree(scan.positions);
  std::vector<double> invented(mesh.size());
  parallel_for(mesh.size(), [&](std::size_t v) {
    thread_local std::vector<Neighbor> nearest;
    scan_tree.knn(mesh.positions[v], 1, nearest);
    invented[v] = std::sqrt(double(nearest.front().distance2));
  });
  double invented_sum = 0.0;
  for (const double d : invented) invented_sum += d;

  const MeshTopology topology = mesh_topology(mesh);
  nlohmann::json report;
  report["mesh"] = o.mesh;
  report["vertices"] = mesh.size();
  report["triangles"] = mesh.triangles.size();
  report["truth_points"] = truth.size();
  report["truth_spacing"] = spacing;
  report["near_band"] = o.near;
  report["truth_to_mesh_far"] = spread(far);
  report["truth_to_mesh_near"] = spread(near);
  report["crease_samples"] = creases.size();
  report["crease_measured"] = measured;
  report["crease_within_1deg"] = creases.empty() ? 0.0 : double(within_degree) / double(creases.size());
  report["crease_abs_error_deg"] = spread(dihedral_errors);
  report["crease_mean_error_deg"] = measured == 0 ? 0.0 : signed_sum / double(measured);  // < 0: rounded
  report["crease_radius"] = o.radius;
  report["mesh_to_scan_max"] = *std::max_element(invented.begin(), invented.end());
  report["mesh_to_scan_mean"] = invented_sum / double(mesh.size());
  report["edge_manifold"] = topology.edge_manifold();
  report["oriented"] = topology.oriented();
  report["boundary_edges"] = topology.boundary_edges;
  report["nonmanifold_edges"] = topology.nonmanifold_edges;
  report["degenerate_triangles"] = topology.degenerate_triangles;
  report["components"] = topology.components;
  report["self_intersections"] = count_self_intersections(mesh);
  std::cout << report.dump() << "\n";
  return 0;
} catch (const std::exception& e) {
  fmt::print(stderr, "reconstruct_score: {}\n", e.what());
  return 1;
}
