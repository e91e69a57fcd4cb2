#include "scanfit/analysis/noise.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <tbb/enumerable_thread_specific.h>
#include "scanfit/analysis/percentile.h"
#include "scanfit/core/parallel.h"
#include "scanfit/fitting/height_field.h"

#include "scanfit/neighbors/growth.h"
#include "scanfit/neighbors/kdtree.h"
#include "scanfit/neighbors/normals.h"

namespace scanfit {

namespace {

// `nearest(i, k, found)` gives point i's k nearest (or about), nearest first.
template <class Nearest>
NoiseEstimate sample_noise(std::span<const Eigen::Vector3f> positions, std::size_t pca_k, const Nearest& nearest) {
  constexpr std::size_t k_samples = 10000;
  // Quadrics over 60 neighbours: enough points that the residual's own scatter is small, few
  // enough that the quadric still describes a styling surface's patch.
  constexpr std::size_t k_fit_neighbors = 60;
  const std::size_t n = positions.size();
  const std::size_t samples = std::min(n, k_samples);
  const std::size_t stride = std::max<std::size_t>(1, n / std::max<std::size_t>(samples, 1));
  const std::size_t neighbours = std::max(pca_k, k_fit_neighbors);
  std::vector<double> residual(samples, -1.0), angle(samples, -1.0);
  parallel_for_chunks(samples, [&](std::size_t begin, std::size_t end) {
    std::vector<Neighbor> found;
    std::vector<Eigen::Vector3d> local;
    for (std::size_t s = begin; s < end; ++s) {
      const auto i = static_cast<std::uint32_t>(s * stride);
      if (!positions[i].allFinite()) continue;
      nearest(i, neighbours, found);
      if (found.size() < 10) continue;
      const NeighborhoodPca pca =
          neighborhood_pca(positions, i, std::span<const Neighbor>(found).first(std::min(pca_k, found.size())));
      if (!pca.valid) continue;
      // The frame at the precision the point method's growth keeps normals in (pack_normal()), so
      // that the noise it measures is the one its growth sees.
      const LocalFrame frame =
          LocalFrame::from_normal(positions[i].cast<double>(), unpack_normal(pack_normal(pca.normal.cast<float>())));
      local.clear();
      for (const Neighbor& f : found) local.push_back(frame.to_local(positions[f.index].cast<double>()));
      HeightField quadric;
      HeightFitStats stats;
      const double radius = std::sqrt(static_cast<double>(found.back().distance2));
      if (!(radius > 0.0) || !fit_height_field(local, {}, 2, radius, quadric, &stats)) continue;
      residual[s] = std::sqrt(std::max(0.0, stats.residual) / static_cast<double>(found.size() - 6));
      angle[s] = std::acos(std::min(1.0, std::abs(quadric.normal(0.0, 0.0).z())));
    }
  });
  const auto median_of_valid = [](const std::vector<double>& values) {
    std::vector<double> valid;
    for (const double v : values)
      if (v >= 0.0) valid.push_back(v);
    return valid.empty() ? 0.0 : percentile(std::move(valid), 50.0);
  };
  NoiseEstimate out;
  out.sigma = median_of_valid(residual);
  out.normal_noise = median_of_valid(angle);
  out.samples =
      static_cast<std::size_t>(std::count_if(residual.begin(), residual.end(), [](double r) { return r >= 0.0; }));
  return out;
}

}  // namespace

NoiseEstimate estimate_noise(std::span<const Eigen::Vector3f> positions, const KdTree& tree, std::size_t pca_k) {
  return sample_noise(positions, pca_k, [&](std::uint32_t i, std::size_t k, std::vector<Neighbor>& found) {
    tree.knn(positions[i], k, found);
  });
}

NoiseEstimate estimate_noise(std::span<const Eigen::Vector3f> positions, const NeighborGraph& graph, std::size_t pca_k) {
  // Twice as many vertices as wanted, breadth first, holds the nearest of them on a mesh of
  // ordinary triangles; the nearest k of those by distance are the neighbourhood.
  tbb::enumerable_thread_specific<GrowthWorkspace> workspaces([&] { return GrowthWorkspace(positions.size()); });
  return sample_noise(positions, pca_k, [&](std::uint32_t i, std::size_t k, std::vector<Neighbor>& found) {
    thread_local std::vector<std::uint32_t> ring;
    grow_neighborhood(graph, positions, {}, i, {.max_count = 2 * k}, workspaces.local(), ring);
    found.clear();
    for (const std::uint32_t j : ring) found.push_back({j, (positions[j] - positions[i]).squaredNorm()});
    std::sort(found.begin(), found.end(), [](const Neighbor& a, const Neighbor& b) {
      return a.distance2 < b.distance2 || (a.distance2 == b.distance2 && a.index < b.index);
    });
    if (found.size() > k) found.resize(k);
  });
}

}  // namespace scanfit
