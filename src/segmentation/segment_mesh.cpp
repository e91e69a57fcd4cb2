#include "scanfit/segmentation/segment_mesh.h"

#include "scanfit/neighbors/scan_context.h"

#include "growth.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>

#include <tbb/parallel_sort.h>
#include <Eigen/Geometry>

#include "scanfit/analysis/analyze.h"
#include "scanfit/analysis/percentile.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/fitting/primitive_fit.h"
#include "scanfit/neighbors/graph.h"

namespace scanfit {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

Eigen::Vector3d at(std::span<const Eigen::Vector3f> positions, std::uint32_t i) { return positions[i].cast<double>(); }

// The analysis' sharp vertices, and every vertex with a face turned from its normal by more than
// half `fold` and three times the median such turn: on a crease of angle theta a vertex's faces lie
// on both sides, each about theta / 2 from their mean. The analysis locates creases from fits over
// balls of points, which on a coarse CAD mesh find about half of a crease's vertices (fandisk);
// where they missed, growth crossed the crease or not as its path met it, so on another
// tessellation or orientation of the same part the regions differed. The faces themselves say
// where a clean mesh folds. A noisy mesh's faces turn from their vertices' normals by its noise
// (the generated 1M panel: median 10 degrees, 99.9th percentile 28), which the median measures;
// where most vertices turn a lot (couplingdown, pinion: median 24 and 46 degrees), nothing stands out.
std::vector<std::uint8_t> blocked_vertices(const Shape& shape, std::span<const Eigen::Vector3f> normals,
                                           std::span<const std::uint8_t> sharp, double fold) {
  // The cosine of the largest angle of a vertex's faces to its normal (no acos in the loop).
  std::vector<float> closest(shape.size(), 1.0f);
  parallel_for(
      shape.triangles.size(),
      [&](std::size_t t) {
        const Triangle& f = shape.triangles[t];
        const Eigen::Vector3f& p = shape.positions[f[0]];
        const Eigen::Vector3f area = (shape.positions[f[1]] - p).cross(shape.positions[f[2]] - p);
        if (!(area.squaredNorm() > 0.0f)) return;  // a degenerate face has no normal
        const Eigen::Vector3f n = area.normalized();
        for (const std::uint32_t v : f) {
          const float c = std::abs(n.dot(normals[v]));
          std::atomic_ref<float> smallest(closest[v]);
          for (float was = smallest.load(std::memory_order_relaxed);
               c < was && !smallest.compare_exchange_weak(was, c, std::memory_order_relaxed);) {
          }
        }
      },
      4096);
  const double median_turn = std::acos(std::min(1.0, percentile({closest.begin(), closest.end()}, 50.0)));
  const auto limit =
      static_cast<float>(std::cos(std::min(std::numbers::pi / 2.0, std::max(0.5 * fold, 3.0 * median_turn))));
  std::vector<std::uint8_t> blocked(sharp.begin(), sharp.end());
  for (std::size_t v = 0; v < blocked.size(); ++v) blocked[v] |= closest[v] < limit;
  return blocked;
}

// Equal-label clusters without their outer `erosion` rings (depth counted in edges from a vertex
// that is sharp or touches another label), split into connected cores; of each core of at least
// `min_seed` vertices its deepest vertex (ties to the lower index), larger cores first (ties by
// their lowest index). A negative label is in no cluster.
std::vector<std::uint32_t> cluster_seeds(const NeighborGraph& graph, std::span<const std::int32_t> label,
                                         std::span<const std::uint8_t> sharp, int erosion, std::size_t min_seed) {
  const std::size_t n = graph.size();
  constexpr std::uint32_t k_deep = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> depth(n, k_deep);
  std::vector<std::uint32_t> queue;
  for (std::uint32_t i = 0; i < n; ++i) {
    const auto neighbours = graph.neighbors(i);
    const bool border = sharp[i] || neighbours.empty() || std::any_of(neighbours.begin(), neighbours.end(), [&](std::uint32_t j) {
                          return sharp[j] || label[j] != label[i];
                        });
    if (border) {
      depth[i] = 0;
      queue.push_back(i);
    }
  }
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const std::uint32_t i = queue[q];
    for (const std::uint32_t j : graph.neighbors(i))
      if (depth[j] == k_deep && label[j] == label[i]) {
        depth[j] = depth[i] + 1;
        queue.push_back(j);
      }
  }
  const auto rings = static_cast<std::uint32_t>(erosion);
  const auto core = [&](std::uint32_t i) { return !sharp[i] && label[i] >= 0 && (depth[i] == k_deep || depth[i] >= rings); };

  struct Cluster {
    std::size_t size;
    std::uint32_t deepest;
  };
  std::vector<Cluster> clusters;
  std::vector<std::uint8_t> seen(n, 0);
  std::vector<std::uint32_t> members;
  for (std::uint32_t i = 0; i < n; ++i) {
    if (seen[i] || !core(i)) continue;
    seen[i] = 1;
    members.assign(1, i);
    std::uint32_t deepest = i;
    for (std::size_t q = 0; q < members.size(); ++q) {
      const std::uint32_t v = members[q];
      if (depth[v] > depth[deepest] || (depth[v] == depth[deepest] && v < deepest)) deepest = v;
      for (const std::uint32_t j : graph.neighbors(v))
        if (!seen[j] && label[j] == label[i] && core(j)) {
          seen[j] = 1;
          members.push_back(j);
        }
    }
    if (members.size() >= min_seed) clusters.push_back({members.size(), deepest});
  }
  std::stable_sort(clusters.begin(), clusters.end(), [](const Cluster& a, const Cluster& b) { return a.size > b.size; });
  std::vector<std::uint32_t> seeds;
  for (const Cluster& c : clusters) seeds.push_back(c.deepest);
  return seeds;
}

// Seeds: the eroded clusters' deepest vertices, larger clusters first (`clusters` of them); then,
// for what they leave (parts too speckled in labels to keep a cluster: coarse or CAD meshes), every
// vertex in increasing distance to its analysis fit (the smoothest places first; ties by index).
std::vector<std::uint32_t> seed_order(const NeighborGraph& graph, const AnalyzeResult& analysis,
                                      std::span<const std::uint8_t> blocked, const MeshSegmentParams& params,
                                      std::size_t& clusters) {
  std::vector<std::uint32_t> seeds = cluster_seeds(graph, analysis.hk_label, blocked, params.erosion, params.min_seed);
  clusters = seeds.size();
  const std::span<const float> g0 = analysis.curvature.noise_g0;
  std::vector<std::uint32_t> rest(graph.size());
  std::iota(rest.begin(), rest.end(), 0u);
  tbb::parallel_sort(rest.begin(), rest.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return g0[a] < g0[b] || (g0[a] == g0[b] && a < b); });
  seeds.insert(seeds.end(), rest.begin(), rest.end());
  return seeds;
}

// Every m-th of `members` (m the smallest leaving at most `limit`): indices, positions, normals.
void fit_sample(std::span<const Eigen::Vector3f> positions, std::span<const Eigen::Vector3f> normals,
                std::span<const std::uint32_t> members, std::size_t limit, std::vector<std::uint32_t>& sample,
                std::vector<Eigen::Vector3d>& points, std::vector<Eigen::Vector3d>& sample_normals) {
  const std::size_t stride = (members.size() + limit - 1) / limit;
  sample.clear();
  points.clear();
  sample_normals.clear();
  for (std::size_t m = 0; m < members.size(); m += stride) {
    sample.push_back(members[m]);
    points.push_back(at(positions, members[m]));
    sample_normals.push_back(normals[members[m]].cast<double>());
  }
}

// Moves vertex i into region r at the foot of a global search (holes, merged regions: no
// neighbour's foot to start from).
void assign(const Shape& shape, std::span<const std::uint32_t> vertices, std::int32_t r, MeshSegmentResult& result) {
  const Surface& surface = result.regions[r].surface;
  parallel_for(vertices.size(), [&](std::size_t k) {
    const std::uint32_t i = vertices[k];
    const Projection p = surface.project(at(shape.positions, i));
    result.region[i] = r;
    result.foot[i] = p.parameters.cast<float>();
    result.gap[i] = static_cast<float>(std::abs(p.signed_distance));
  }, 64);
}

// The region every graph neighbour of `vertices` outside `inside` belongs to: -1 when there are
// several, none, or an unassigned one (when `unassigned_breaks`).
template <class Inside>
std::int32_t enclosing_region(const NeighborGraph& graph, std::span<const std::int32_t> region,
                              std::span<const std::uint32_t> vertices, Inside inside, bool unassigned_breaks) {
  std::int32_t around = -1;
  for (const std::uint32_t v : vertices)
    for (const std::uint32_t j : graph.neighbors(v)) {
      if (inside(j)) continue;
      const std::int32_t q = region[j];
      if (q < 0) {
        if (unassigned_breaks) return -1;
        continue;
      }
      if (around >= 0 && q != around) return -1;
      around = q;
    }
  return around;
}

// The vertices of every region in CSR form, in increasing index.
class Members {
 public:
  Members(std::span<const std::int32_t> region, std::size_t count) : offsets_(count + 1, 0), vertices_(region.size()) {
    for (const std::int32_t r : region)
      if (r >= 0) ++offsets_[r + 1];
    std::partial_sum(offsets_.begin(), offsets_.end(), offsets_.begin());
    std::vector<std::uint32_t> fill(offsets_.begin(), offsets_.end() - 1);
    for (std::uint32_t i = 0; i < region.size(); ++i)
      if (region[i] >= 0) vertices_[fill[region[i]]++] = i;
  }
  std::span<const std::uint32_t> operator[](std::size_t r) const {
    return {vertices_.data() + offsets_[r], offsets_[r + 1] - offsets_[r]};
  }

 private:
  std::vector<std::uint32_t> offsets_, vertices_;
};

// Whether `surface` is within `distance` of most (the median) of `vertices`.
bool holds_most(const Shape& shape, const Surface& surface, std::span<const std::uint32_t> vertices, double distance) {
  std::vector<double> gaps(vertices.size());
  parallel_for(vertices.size(), [&](std::size_t k) { gaps[k] = surface.distance(at(shape.positions, vertices[k])); }, 64);
  const auto middle = gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2);
  std::nth_element(gaps.begin(), middle, gaps.end());
  return *middle < distance;
}

// Islands this small are taken for outliers: they join the region around them at any distance.
constexpr std::size_t k_outlier_hole = 4;

// Hole removal (see segment_mesh()), then ids renumbered over the regions kept.
void remove_holes(const Shape& shape, const NeighborGraph& graph, MeshSegmentResult& result) {
  const std::size_t n = shape.size();
  std::vector<std::int32_t>& region = result.region;
  // Unassigned islands, decided all from the labels after growth and absorption.
  std::vector<std::uint8_t> seen(n, 0);
  std::vector<std::uint32_t> island;
  std::vector<std::pair<std::int32_t, std::vector<std::uint32_t>>> holes;
  for (std::uint32_t i = 0; i < n; ++i) {
    if (region[i] >= 0 || seen[i]) continue;
    island.assign(1, i);
    seen[i] = 1;
    for (std::size_t q = 0; q < island.size(); ++q)
      for (const std::uint32_t j : graph.neighbors(island[q]))
        if (region[j] < 0 && !seen[j]) {
          seen[j] = 1;
          island.push_back(j);
        }
    if (island.size() > result.max_hole) continue;
    const std::int32_t around = enclosing_region(graph, region, island, [&](std::uint32_t j) { return region[j] < 0; }, false);
    if (around >= 0 && (island.size() <= k_outlier_hole || holds_most(shape, result.regions[around].surface, island, result.distance)))
      holes.emplace_back(around, island);
  }
  for (const auto& [r, vertices] : holes) {
    assign(shape, vertices, r, result);
    result.hole_vertices += vertices.size();
  }

  // Small regions enclosed by one other whose surface holds them.
  const std::size_t count = result.regions.size();
  const Members members(region, count);
  std::vector<std::int32_t> target(count, -1);
  for (std::size_t r = 0; r < count; ++r) {
    const auto inside = members[r];
    if (inside.size() > result.max_hole) continue;
    const auto own = static_cast<std::int32_t>(r);
    const std::int32_t around = enclosing_region(graph, region, inside, [&](std::uint32_t j) { return region[j] == own; }, true);
    if (around < 0) continue;
    if (holds_most(shape, result.regions[around].surface, inside, result.distance)) target[r] = around;
  }
  for (std::size_t r = 0; r < count; ++r)
    if (target[r] >= 0 && target[target[r]] < 0) {  // no chains: the region it joins stays
      assign(shape, members[r], target[r], result);
      ++result.merged_regions;
    } else {
      target[r] = -1;
    }

  std::vector<std::int32_t> renumber(count, -1);
  std::vector<SegmentRegion> kept;
  for (std::size_t r = 0; r < count; ++r)
    if (target[r] < 0) {
      renumber[r] = static_cast<std::int32_t>(kept.size());
      kept.push_back(std::move(result.regions[r]));
    }
  result.regions = std::move(kept);
  for (std::int32_t& r : region)
    if (r >= 0) r = renumber[r];
}

// Each region refitted once more on all its members, the absorbed and merged ones included (their
// distances can show a kind the grown part could not tell apart, such as a cone from a sphere on
// a narrow band); kept when the RMS falls and no member ends beyond max(eps0, the old maximum).
// The last refit gives the surface a designer gets: on four times the growth's sample, a spline's
// spans follow model errors four times smaller (the refinement's test scales with the points).
constexpr std::size_t k_final_sample_factor = 4;

void refit_regions(const Shape& shape, std::span<const Eigen::Vector3f> normals, const MeshSegmentParams& params,
                   MeshSegmentResult& result) {
  const Members members(result.region, result.regions.size());
  std::vector<std::uint32_t> sample;
  std::vector<Eigen::Vector3d> points, sample_normals;
  std::vector<SurfaceKind> kinds;
  std::vector<Eigen::Vector2f> foot;
  std::vector<float> gap;
  for (std::size_t r = 0; r < result.regions.size(); ++r) {
    const std::span<const std::uint32_t> vertices = members[r];
    if (vertices.empty()) continue;
    SegmentRegion& record = result.regions[r];
    fit_sample(shape.positions, normals, vertices, k_final_sample_factor * params.fit_sample, sample, points, sample_normals);
    kinds.clear();
    for (const SurfaceKind kind : params.kinds)
      if (kind >= record.surface.kind()) kinds.push_back(kind);
    const FitResult fit = fit_simplest(points, sample_normals, kinds);
    if (!fit.ok) continue;
    foot.resize(vertices.size());
    gap.resize(vertices.size());
    parallel_for(vertices.size(), [&](std::size_t k) {
      const Projection p = fit.surface.project(at(shape.positions, vertices[k]));
      foot[k] = p.parameters.cast<float>();
      gap[k] = static_cast<float>(std::abs(p.signed_distance));
    }, 64);
    double old_sum2 = 0.0, new_sum2 = 0.0, old_max = 0.0, new_max = 0.0;
    for (std::size_t k = 0; k < vertices.size(); ++k) {
      const float before = result.gap[vertices[k]];
      old_sum2 += double(before) * before;
      new_sum2 += double(gap[k]) * gap[k];
      old_max = std::max(old_max, double(before));
      new_max = std::max(new_max, double(gap[k]));
    }
    if (!(new_sum2 < old_sum2) || new_max > std::max(result.distance, old_max)) continue;
    record.surface = fit.surface;
    for (std::size_t k = 0; k < vertices.size(); ++k) {
      result.foot[vertices[k]] = foot[k];
      result.gap[vertices[k]] = gap[k];
    }
  }
}

// The G1 noise percentile with angles folded to [0, pi/2]: the G1 test compares normals up to
// sign, and a normal turned over by the analysis' orientation would count as 180 degrees of noise.
double unoriented_g1_threshold(const AnalyzeResult& analysis, double percent) {
  const std::span<const float> g1 = analysis.curvature.noise_g1;
  std::vector<double> folded;
  folded.reserve(g1.size());
  for (std::size_t i = 0; i < g1.size(); ++i)
    if (analysis.curvature.fitted.empty() || analysis.curvature.fitted[i])
      folded.push_back(std::min(double(g1[i]), std::numbers::pi - g1[i]));
  return folded.empty() ? 0.0 : percentile(std::move(folded), percent);
}

void check(const MeshSegmentParams& p, const Shape& shape, const NeighborGraph& graph, const AnalyzeResult& analysis) {
  if (!(p.distance >= 0.0) || !(p.angle >= 0.0) || !(p.seed_radius >= 0.0) || !(p.g0_factor > 0.0) ||
      !(p.g1_factor > 0.0) || !(p.absorb_factor >= 0.0) || p.erosion < 0 || !(p.percentile >= 0.0 && p.percentile <= 100.0) ||
      p.min_seed < 16 || p.fit_sample < 64 || p.max_iterations < 1 || !(p.growth_stop >= 0.0) || p.absorb_waves < 0 ||
      p.kinds.empty())
    throw InputError(
        "segment_mesh: need thresholds, seed_radius and absorb_factor >= 0, factors > 0, percentile 0 to 100, "
        "erosion >= 0, min_seed >= 16, fit_sample >= 64, max_iterations >= 1, growth_stop >= 0, absorb_waves >= 0 "
        "and at least one kind");
  const std::size_t n = shape.size();
  if (graph.size() != n || analysis.hk_label.size() != n || analysis.sharp.sharp.size() != n)
    throw InputError("segment_mesh: graph or analysis of another shape");
}

}  // namespace

MeshSegmentResult segment_mesh(ScanContext& context, const AnalyzeResult& analysis, const MeshSegmentParams& params) {
  const Shape& shape = context.shape();
  const NeighborGraph& graph = context.graph();
  check(params, shape, graph, analysis);
  const std::size_t n = shape.size();
  const std::span<const Eigen::Vector3f> positions = shape.positions;
  MeshSegmentResult result;
  result.region.assign(n, -1);
  result.foot.assign(n, Eigen::Vector2f::Zero());
  result.gap.assign(n, 0.0f);
  // Floors for noise-free data or exact normals: a thousandth of the spacing is rounding; below 2
  // degrees G1 rejects points of the right surface by its fit's own tilt (a spline within 1.2 sigma
  // over a large region; the 1M-vertex panel mesh with the generator's normals: 11 regions at 1
  // degree, 4 at 2). A G0 noise beyond the spacing is model error of the analysis' quadrics (a
  // coarse CAD mesh), not noise a scanner that samples a surface could have.
  const double spacing = analysis.mean_spacing;
  result.distance = params.distance > 0.0
                        ? params.distance
                        : std::clamp(params.g0_factor * analysis.noise_g0_threshold, 1e-3 * spacing, spacing);
  // The normals' noise as measured, before the clamp: a coarse mesh's facets scatter by more than
  // 30 degrees (couplingdown's eps1 is clamped there), and a fold of twice that is still no crease.
  const double g1_noise =
      params.angle > 0.0 ? params.angle : params.g1_factor * unoriented_g1_threshold(analysis, params.percentile);
  constexpr double k_least_angle = std::numbers::pi / 90.0;
  result.angle = params.angle > 0.0 ? params.angle : std::clamp(g1_noise, k_least_angle, std::numbers::pi / 6.0);
  result.min_region = params.min_region > 0 ? params.min_region : std::max(params.min_seed, n / 2000);
  result.max_hole = params.max_hole > 0 ? params.max_hole : n / 100;
  if (n == 0) return result;

  const auto start = Clock::now();
  const std::span<const Eigen::Vector3f> normals = context.normals();
  // A fold beyond twice the normals' noise (and 30 degrees) is no noise: the mesh turns there.
  const std::vector<std::uint8_t> blocked =
      blocked_vertices(shape, normals, analysis.sharp.sharp, std::max(std::numbers::pi / 6.0, 2.0 * g1_noise));
  std::size_t cluster_count = 0;
  const std::vector<std::uint32_t> seeds = seed_order(graph, analysis, blocked, params, cluster_count);
  result.seeds = cluster_count;
  result.seconds_seeds = seconds_since(start);

  const auto growth_start = Clock::now();
  // The analysis' noise estimate (robust to model error: from its best-fitting balls). Below eps0 / 10
  // it is rounding (clean CAD data), not a scale to compare fits with; above eps0 / 3 G0 would reject
  // noise, so it is the estimate that is wrong (model error on a coarse mesh).
  const double sigma = std::clamp(analysis.curvature.noise_sigma, result.distance / 10.0, result.distance / 3.0);
  growth::Output out{.region = result.region, .gap = result.gap, .foot = result.foot};
  const growth::Params growth_params{.distance = result.distance,
                                     .angle = result.angle,
                                     .sigma = sigma,
                                     .spacing = spacing,
                                     .seed_radius = params.seed_radius > 0.0 ? params.seed_radius : 3.0 * spacing,
                                     .min_region = result.min_region,
                                     .fit_sample = params.fit_sample,
                                     .max_iterations = params.max_iterations,
                                     .growth_stop = params.growth_stop,
                                     .absorb_factor = params.absorb_factor,
                                     .absorb_waves = params.absorb_waves,
                                     .absorb_angle = 2.0 * std::max(g1_noise, k_least_angle),
                                     .progress = params.progress,
                                     .kinds = params.kinds};
  growth::grow_regions(positions, growth::Normals(normals), growth::Adjacency(graph), blocked, seeds, growth_params, out);
  result.regions = std::move(out.regions);
  result.seeds_grown = out.seeds_tried;
  result.merged_regions = out.merged;
  result.absorbed = out.absorbed;
  result.moved = out.moved;
  result.seconds_growth = seconds_since(growth_start);

  const auto holes_start = Clock::now();
  remove_holes(shape, graph, result);
  refit_regions(shape, normals, params, result);
  result.unassigned = growth::region_statistics(result.region, result.gap, result.regions);
  result.seconds_holes = seconds_since(holes_start);
  return result;
}

}  // namespace scanfit
