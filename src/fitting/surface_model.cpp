#include "scanfit/fitting/surface_model.h"

#include <algorithm>
#include <map>
#include <string>

#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/fitting/primitive_fit.h"
#include "scanfit/neighbors/graph.h"

namespace scanfit {

std::size_t SurfaceModel::unassigned() const {
  return static_cast<std::size_t>(std::count(region.begin(), region.end(), -1));
}

SurfaceModel fit_regions(std::span<const Eigen::Vector3f> positions, std::span<const Eigen::Vector3f> normals,
                         std::vector<std::int32_t> region, std::span<const SurfaceKind> kinds, double tolerance,
                         const std::function<void(double)>& progress) {
  if (region.size() != positions.size() || (!normals.empty() && normals.size() != positions.size()))
    throw InputError("fit_regions: " + std::to_string(region.size()) + " region ids and " + std::to_string(normals.size()) +
                     " normals for " + std::to_string(positions.size()) + " points");
  if (kinds.empty()) throw InputError("fit_regions: no surface kind allowed");
  std::map<std::int32_t, std::vector<std::uint32_t>> members;
  for (std::uint32_t i = 0; i < region.size(); ++i)
    if (region[i] >= 0) members[region[i]].push_back(i);
  SurfaceModel model;
  std::size_t done = 0;
  for (const auto& [id, indices] : members) {
    std::vector<Eigen::Vector3d> points, point_normals;
    for (const std::uint32_t i : indices) {
      points.emplace_back(positions[i].cast<double>());
      if (!normals.empty()) point_normals.emplace_back(normals[i].cast<double>());
    }
    const FitResult fit = fit_simplest(points, point_normals, kinds, tolerance);
    if (progress) progress(static_cast<double>(++done) / static_cast<double>(members.size()));
    if (fit.ok)
      model.surfaces.push_back(
          {static_cast<std::int64_t>(model.surfaces.size()), id, fit.surface, fit.points, fit.rms, fit.max_error});
  }
  model.region = std::move(region);
  return model;
}

namespace {

using Touching = std::map<std::pair<std::int32_t, std::int32_t>, std::vector<std::pair<std::uint32_t, double>>>;

// Records the edge (i, j) when it joins two regions, for both ends.
void touch(const std::vector<std::int32_t>& region, std::span<const Eigen::Vector3f> positions, std::uint32_t i,
           std::uint32_t j, Touching& found) {
  if (region[i] < 0 || region[j] < 0 || region[j] == region[i]) return;
  auto& points = found[{std::min(region[i], region[j]), std::max(region[i], region[j])}];
  const double edge = (positions[i] - positions[j]).cast<double>().norm();
  points.emplace_back(i, edge);
  points.emplace_back(j, edge);
}

// (a, b) -> (point, edge) in any order, with repeats, into boundaries: each point once, ascending,
// with its longest edge into the other region; the map gives the pairs sorted by (a, b).
std::vector<RegionBoundary> boundaries_of(Touching& found) {
  std::vector<RegionBoundary> out;
  for (auto& [key, points] : found) {
    std::sort(points.begin(), points.end());
    RegionBoundary boundary{key.first, key.second, {}, {}};
    for (const auto& [i, edge] : points) {
      if (!boundary.points.empty() && boundary.points.back() == i) {
        boundary.edge.back() = std::max(boundary.edge.back(), edge);
      } else {
        boundary.points.push_back(i);
        boundary.edge.push_back(edge);
      }
    }
    out.push_back(std::move(boundary));
  }
  return out;
}

}  // namespace

void SurfaceModel::find_boundaries(std::span<const Eigen::Vector3f> positions, const NeighborGraph& graph) {
  if (graph.size() != region.size() || positions.size() != region.size())
    throw InputError("surface model: a graph of " + std::to_string(graph.size()) + " points for " +
                     std::to_string(region.size()) + " regions");
  Touching found;
  for (std::uint32_t i = 0; i < region.size(); ++i)
    for (const std::uint32_t j : graph.neighbors(i))
      if (i < j) touch(region, positions, i, j, found);
  boundaries = boundaries_of(found);
}

void SurfaceModel::find_boundaries(std::span<const Eigen::Vector3f> positions, std::span<const std::uint32_t> rows,
                                   std::size_t width) {
  if (positions.size() != region.size() || rows.size() != width * region.size())
    throw InputError("surface model: " + std::to_string(rows.size()) + " neighbour entries for " +
                     std::to_string(region.size()) + " points of " + std::to_string(width));
  Touching found;
  // An edge may be in both rows: the repeat merges away.
  for (std::uint32_t i = 0; i < region.size(); ++i)
    for (std::size_t c = 0; c < width; ++c)
      if (const std::uint32_t j = rows[i * width + c]; j != i && j < region.size()) touch(region, positions, i, j, found);
  boundaries = boundaries_of(found);
}

void project_to_model(const SurfaceModel& model, std::span<const Eigen::Vector2f> foot,
                      std::span<Eigen::Vector3f> positions, std::span<Eigen::Vector3f> normals) {
  const std::size_t n = model.region.size();
  if (positions.size() != n || (!normals.empty() && normals.size() != n) || (!foot.empty() && foot.size() != n))
    throw InputError("project: positions, normals or feet of another size than the model's " + std::to_string(n) +
                     " points");
  std::int32_t largest = -1;
  for (const std::int32_t r : model.region) largest = std::max(largest, r);
  std::vector<std::int64_t> surface(static_cast<std::size_t>(largest + 1), -1);  // region -> surface index
  for (std::size_t s = 0; s < model.surfaces.size(); ++s)
    if (model.surfaces[s].region >= 0 && static_cast<std::size_t>(model.surfaces[s].region) < surface.size())
      surface[static_cast<std::size_t>(model.surfaces[s].region)] = static_cast<std::int64_t>(s);
  parallel_for(n, [&](std::size_t i) {
    const std::int32_t r = model.region[i];
    if (r < 0 || surface[static_cast<std::size_t>(r)] < 0) return;
    const Surface& on = model.surfaces[static_cast<std::size_t>(surface[static_cast<std::size_t>(r)])].surface;
    const Eigen::Vector3d p = positions[i].cast<double>();
    const Projection projected = foot.empty() ? on.project(p) : on.project(p, foot[i].cast<double>());
    positions[i] = projected.foot.cast<float>();
    if (!normals.empty())
      normals[i] =
          (normals[i].cast<double>().dot(projected.normal) < 0.0 ? -projected.normal : projected.normal).cast<float>();
  });
}

}  // namespace scanfit
