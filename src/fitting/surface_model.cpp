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

void SurfaceModel::find_boundaries(std::span<const Eigen::Vector3f> positions, const NeighborGraph& graph) {
  if (graph.size() != region.size() || positions.size() != region.size())
    throw InputError("surface model: a graph of " + std::to_string(graph.size()) + " points for " +
                     std::to_string(region.size()) + " regions");
  // (a, b) -> (point, longest edge into the other region), in point order (a point meets the other
  // region over several edges); the map gives the pairs sorted by (a, b).
  std::map<std::pair<std::int32_t, std::int32_t>, std::vector<std::pair<std::uint32_t, double>>> found;
  for (std::uint32_t i = 0; i < region.size(); ++i) {
    if (region[i] < 0) continue;
    for (const std::uint32_t j : graph.neighbors(i)) {
      if (region[j] < 0 || region[j] == region[i]) continue;
      auto& points = found[{std::min(region[i], region[j]), std::max(region[i], region[j])}];
      const double edge = (positions[i] - positions[j]).cast<double>().norm();
      if (!points.empty() && points.back().first == i)
        points.back().second = std::max(points.back().second, edge);
      else
        points.emplace_back(i, edge);
    }
  }
  boundaries.clear();
  for (auto& [key, points] : found) {
    RegionBoundary boundary{key.first, key.second, {}, {}};
    for (const auto& [i, edge] : points) {
      boundary.points.push_back(i);
      boundary.edge.push_back(edge);
    }
    boundaries.push_back(std::move(boundary));
  }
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
