#include "scanfit/reconstruction/reconstruct.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <tuple>

#include <fmt/format.h>
#include <Eigen/Eigenvalues>

#include "reconstruction/dual_contour.h"
#include "reconstruction/octree.h"
#include "scanfit/analysis/noise.h"
#include "scanfit/compare/aabb_tree.h"
#include "scanfit/compare/mesh_checks.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/fitting/surface_model.h"
#include "scanfit/neighbors/kdtree.h"
#include "scanfit/neighbors/scan_context.h"

namespace scanfit {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// The tolerance lies between these shares of the spacing: noise-free CAD data has no noise to
// bound the fit by, and there the noise estimate measures the tessellation's flats instead, which
// a tolerance above a quarter of the spacing would let round the creases.
constexpr double k_min_tolerance_per_spacing = 0.02;
constexpr double k_max_tolerance_per_spacing = 0.25;
void check_params(const ReconstructParams& params) {
  if (!(params.tolerance >= 0.0) || !std::isfinite(params.tolerance))
    throw InputError::parameter("reconstruct", "tolerance", "> 0 (or 0 for the default)", params.tolerance);
  if (params.depth < 0 || params.depth > 20)
    throw InputError::parameter("reconstruct", "depth", "1 to 20 (or 0 for the default)", params.depth);
  if (!(params.cell_spacings > 0.0) || !std::isfinite(params.cell_spacings))
    throw InputError::parameter("reconstruct", "cell_spacings", "> 0", params.cell_spacings);
  if (!(params.crease_angle > 0.0 && params.crease_angle < std::numbers::pi / 2))
    throw InputError::parameter("reconstruct", "crease_angle", "in (0, pi/2) radians", params.crease_angle);
  if (params.min_support < 8)
    throw InputError::parameter("reconstruct", "min_support", ">= 8", static_cast<double>(params.min_support));
  if (!(params.max_gap > 0.0) || !std::isfinite(params.max_gap))
    throw InputError::parameter("reconstruct", "max_gap", "> 0 spacings", params.max_gap);
}

// Reconstruction needs a surface: points spread in two directions at least.
void check_points(std::span<const Eigen::Vector3f> positions, std::size_t min_support) {
  if (positions.size() < min_support)
    throw InputError(fmt::format("reconstruct: {} points; at least {} are needed", positions.size(), min_support));
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : positions) mean += p.cast<double>();
  mean /= static_cast<double>(positions.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const auto& p : positions) covariance += (p.cast<double>() - mean) * (p.cast<double>() - mean).transpose();
  // The iterative solver: the closed form loses the small eigenvalues of a near-singular matrix.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(covariance, Eigen::EigenvaluesOnly);
  // float coordinates: a spread below 1e-6 of the largest in the second direction is rounding.
  if (!(eigen.eigenvalues()[1] > 1e-12 * eigen.eigenvalues()[2]))
    throw InputError("reconstruct: the points all lie on a line (or at one place); there is no surface to reconstruct");
}

// A leaf residual below this share of the noise estimate means the estimate measured something else.
constexpr double k_overstated_noise = 0.25;

double median_leaf_rms(std::span<const reconstruction::Leaf> leaves) {
  std::vector<double> rms;
  rms.reserve(leaves.size());
  for (const reconstruction::Leaf& leaf : leaves) rms.push_back(leaf.rms);
  if (rms.empty()) return std::numeric_limits<double>::infinity();
  const auto middle = rms.begin() + static_cast<std::ptrdiff_t>(rms.size() / 2);
  std::nth_element(rms.begin(), middle, rms.end());
  return *middle;
}

int default_depth(double side, double cell) {
  return std::clamp(static_cast<int>(std::ceil(std::log2(side / cell))), 1, 20);
}

// The points' feet on their regions' surfaces, for pieces that are the extracted surfaces' local forms.
std::vector<Eigen::Vector3f> model_feet(ScanContext& context, const SurfaceModel& model) {
  if (model.region.size() != context.size())
    throw InputError(
        fmt::format("reconstruct: the surface model has {} points, the scan {}", model.region.size(), context.size()));
  if (model.surfaces.empty()) throw InputError("reconstruct: the surface model has no surfaces");
  std::vector<Eigen::Vector3f> feet(context.positions().begin(), context.positions().end());
  project_to_model(model, {}, feet, {});
  return feet;
}

// Keeps the faces whose flag is 0; returns how many went.
std::size_t drop_flagged_faces(Shape& mesh, std::span<const std::uint8_t> flagged) {
  std::vector<Triangle> kept;
  kept.reserve(mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    if (!flagged[t]) kept.push_back(mesh.triangles[t]);
  const std::size_t dropped = mesh.triangles.size() - kept.size();
  mesh.triangles = std::move(kept);
  return dropped;
}

// Dual contouring may fold where two sheets pass within a cell of each other (the two sides of a
// thin part) or a cell holds several: the vertices of crossing triangles go back to their
// crossings' centroids (on Marching Cubes' polygon, which does not fold), up to three times; what
// still crosses is dropped. Returns the vertices moved and the faces dropped.
std::pair<std::size_t, std::size_t> untangle(Shape& mesh, std::span<const Eigen::Vector3f> centroids) {
  std::size_t moved = 0;
  for (int round = 0; !mesh.triangles.empty(); ++round) {
    const std::vector<std::uint8_t> crossing = self_intersecting_triangles(mesh);
    if (std::find(crossing.begin(), crossing.end(), 1) == crossing.end()) break;
    if (round == 3) return {moved, drop_flagged_faces(mesh, crossing)};
    for (std::size_t t = 0; t < crossing.size(); ++t)
      if (crossing[t])
        for (std::uint32_t v : mesh.triangles[t])
          if (mesh.positions[v] != centroids[v]) mesh.positions[v] = centroids[v], ++moved;
  }
  return {moved, 0};
}

// Vertices no face uses go.
void drop_unused_vertices(Shape& mesh) {
  std::vector<std::uint8_t> used(mesh.size(), 0);
  for (const Triangle& t : mesh.triangles)
    for (std::uint32_t v : t) used[v] = 1;
  std::vector<std::uint32_t> kept;
  for (std::uint32_t v = 0; v < mesh.size(); ++v)
    if (used[v]) kept.push_back(v);
  if (kept.size() != mesh.size()) mesh.keep_vertices(kept);
}

void measure_errors(std::span<const Eigen::Vector3f> scan, ReconstructResult& result) {
  if (result.mesh.triangles.empty()) return;
  const AabbTree tree(result.mesh.positions, result.mesh.triangles);
  // Sums over fixed chunks, added in order: the same on any thread count, without a value a point.
  constexpr std::size_t k_chunk = 4096;
  const std::size_t chunks = (scan.size() + k_chunk - 1) / k_chunk;
  std::vector<std::array<double, 2>> partial(chunks);  // sum, largest
  parallel_for(
      chunks,
      [&](std::size_t c) {
        double sum = 0.0, largest = 0.0;
        for (std::size_t i = c * k_chunk; i < std::min(scan.size(), (c + 1) * k_chunk); ++i) {
          const double d = tree.closest(scan[i].cast<double>()).distance2;
          sum += d, largest = std::max(largest, d);
        }
        partial[c] = {sum, largest};
      },
      1);
  double sum = 0.0, largest = 0.0;
  for (const auto& [chunk_sum, chunk_largest] : partial) sum += chunk_sum, largest = std::max(largest, chunk_largest);
  result.rms_error = std::sqrt(sum / static_cast<double>(scan.size()));
  result.max_error = std::sqrt(largest);
}

// The octree at result.tolerance; with the default tolerance, built once more at the leaves' own
// residual where that lies far below the noise estimate (result.tolerance is then the one used).
reconstruction::PartitionOfUnity build_implicit(ScanContext& context, const reconstruction::OctreeInput& input,
                                                const ReconstructParams& params, ReconstructResult& result,
                                                const std::function<void(double)>& report) {
  reconstruction::OctreeParams octree;
  octree.fit.tolerance = result.tolerance;
  octree.fit.crease_angle = params.crease_angle;
  octree.min_support = params.min_support;
  const BoundingBox box = bounding_box(context.positions());
  octree.depth = params.depth > 0 ? params.depth
                                  : default_depth(box.extent().maxCoeff() * 1.02, params.cell_spacings * result.spacing);
  octree.progress = [&](double f) { report(0.3 * f); };
  reconstruction::PartitionOfUnity implicit(input, octree);
  if (params.tolerance > 0.0) return implicit;
  // The leaves' fits follow creases with pieces, so their residual is the noise even where the
  // estimate's quadrics measured creases and facets (noise-free CAD data): a residual that far
  // below the estimate says the tolerance was too loose to keep a narrow fillet from a corner.
  const double residual = median_leaf_rms(implicit.leaves());
  const double tighter = std::max(3.0 * residual, k_min_tolerance_per_spacing * result.spacing);
  if (!(residual < k_overstated_noise * context.noise().sigma && tighter < 0.9 * result.tolerance)) return implicit;
  result.tolerance = tighter;
  octree.fit.tolerance = tighter;
  octree.progress = [&](double f) { report(0.3 + 0.3 * f); };
  return reconstruction::PartitionOfUnity(input, octree);
}

}  // namespace

ReconstructResult reconstruct(ScanContext& context, const SurfaceModel* model, const ReconstructParams& params) {
  check_params(params);
  check_points(context.positions(), params.min_support);
  const auto report = [&](double fraction) {
    if (params.progress) params.progress(fraction);
  };
  ReconstructResult result;
  result.spacing = context.spacing();
  result.tolerance = params.tolerance > 0.0
                         ? params.tolerance
                         : std::clamp(3.0 * context.noise().sigma, k_min_tolerance_per_spacing * result.spacing,
                                      k_max_tolerance_per_spacing * result.spacing);
  std::vector<Eigen::Vector3f> feet = model ? model_feet(context, *model) : std::vector<Eigen::Vector3f>{};
  const auto normals = context.normals();
  context.done_with_graph();  // the normals (and the noise, above) were all it was for: memory for the lattice
  const reconstruction::OctreeInput input{
      context.positions(), normals, model ? std::span<const std::int32_t>(model->region) : std::span<const std::int32_t>{},
      feet, &context.kd_tree()};

  auto start = Clock::now();
  const reconstruction::PartitionOfUnity implicit = build_implicit(context, input, params, result, report);
  std::vector<Eigen::Vector3f>().swap(feet);  // memory for the lattice
  result.seconds.octree = since(start);
  result.depth = implicit.depth();
  result.cells = implicit.leaves().size();
  result.sharp_cells = implicit.sharp_leaves();
  result.cell_size = implicit.side() / std::ldexp(1.0, implicit.depth());

  start = Clock::now();
  const KdTree& scan_tree = context.kd_tree();
  const double reach = params.max_gap * result.spacing;
  const reconstruction::VertexFilter near_scan = [&](const Eigen::Vector3d& x) {
    thread_local std::vector<Neighbor> nearest;
    scan_tree.knn(x.cast<float>(), 1, nearest);
    return !nearest.empty() && std::sqrt(static_cast<double>(nearest.front().distance2)) <= reach;
  };
  const reconstruction::Field field = [&](const Eigen::Vector3d& x) { return implicit.evaluate(x); };
  // Cells within a spacing of a point, so that a lattice finer than the spacing has no holes between them.
  const int reach_cells = std::clamp(static_cast<int>(std::ceil(result.spacing / result.cell_size)), 1, 4);
  auto contour =
      reconstruction::dual_contour(field, input.positions, {implicit.origin(), result.cell_size, reach_cells}, near_scan);
  result.mesh = std::move(contour.mesh);
  result.mesh.origin = context.shape().origin;  // built in the scan's local frame, written in its input's
  std::tie(result.untangled_vertices, result.dropped_faces) = untangle(result.mesh, contour.centroids);
  std::vector<Eigen::Vector3f>().swap(contour.centroids);
  // An edge of more than two faces (an ambiguous face both of whose segments join the same two
  // cell components) loses them all, so the mesh stays edge-manifold.
  if (!result.mesh.triangles.empty())
    result.dropped_faces += drop_flagged_faces(result.mesh, nonmanifold_edge_triangles(result.mesh));
  drop_unused_vertices(result.mesh);
  result.lattice_cells = contour.cells;
  result.trimmed_vertices = contour.dropped;
  result.seconds.contour = since(start);
  report(0.9);

  start = Clock::now();
  measure_errors(context.positions(), result);
  result.seconds.error = since(start);
  report(1.0);
  return result;
}

}  // namespace scanfit
