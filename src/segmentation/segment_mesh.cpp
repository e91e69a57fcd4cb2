#include "scanfit/segmentation/segment_mesh.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <stdexcept>

#include "scanfit/analysis/analyze.h"
#include "scanfit/analysis/percentile.h"
#include "scanfit/core/parallel.h"
#include "scanfit/fitting/primitive_fit.h"
#include "scanfit/neighbors/graph.h"

namespace scanfit {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

Eigen::Vector3d at(std::span<const Eigen::Vector3f> positions, std::uint32_t i) { return positions[i].cast<double>(); }

// Seed clusters in CSR form, largest first.
struct Seeds {
  std::vector<std::uint32_t> offsets{0};
  std::vector<std::uint32_t> vertices;
  std::size_t size() const { return offsets.size() - 1; }
  std::span<const std::uint32_t> operator[](std::size_t s) const {
    return {vertices.data() + offsets[s], vertices.data() + offsets[s + 1]};
  }
};

// Equal-label clusters without their outer `erosion` rings (depth counted in edges from a vertex
// that is sharp or touches another label), split into connected cores, each in breadth-first
// order from its deepest vertex. A negative label is in no cluster.
Seeds find_seeds(const NeighborGraph& graph, std::span<const std::int32_t> label, std::span<const std::uint8_t> sharp,
                 int erosion, std::size_t min_seed) {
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
  const auto rings = static_cast<std::uint32_t>(erosion);
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const std::uint32_t i = queue[q];
    for (const std::uint32_t j : graph.neighbors(i))
      if (depth[j] == k_deep && label[j] == label[i]) {
        depth[j] = depth[i] + 1;
        queue.push_back(j);
      }
  }
  const auto core = [&](std::uint32_t i) { return !sharp[i] && label[i] >= 0 && (depth[i] == k_deep || depth[i] >= rings); };

  Seeds all;
  std::vector<std::uint8_t> seen(n, 0);  // 1 in a cluster, 2 ordered
  std::vector<std::uint32_t> disc;
  for (std::uint32_t i = 0; i < n; ++i) {
    if (seen[i] || !core(i)) continue;
    const std::size_t begin = all.vertices.size();
    seen[i] = 1;
    all.vertices.push_back(i);
    for (std::size_t q = begin; q < all.vertices.size(); ++q)
      for (const std::uint32_t j : graph.neighbors(all.vertices[q]))
        if (!seen[j] && label[j] == label[i] && core(j)) {
          seen[j] = 1;
          all.vertices.push_back(j);
        }
    if (all.vertices.size() - begin < min_seed) {
      all.vertices.resize(begin);
      continue;
    }
    // Reordered breadth first from its deepest vertex (ties by index), so that a prefix is a
    // disc in the middle of the cluster.
    const auto cluster = std::span(all.vertices).subspan(begin);
    const std::uint32_t deepest = *std::max_element(cluster.begin(), cluster.end(), [&](std::uint32_t a, std::uint32_t b) {
      return depth[a] < depth[b] || (depth[a] == depth[b] && a > b);
    });
    disc.assign(1, deepest);
    seen[deepest] = 2;
    for (std::size_t q = 0; q < disc.size(); ++q)
      for (const std::uint32_t j : graph.neighbors(disc[q]))
        if (seen[j] == 1 && label[j] == label[i]) {
          seen[j] = 2;
          disc.push_back(j);
        }
    std::copy(disc.begin(), disc.end(), cluster.begin());
    all.offsets.push_back(static_cast<std::uint32_t>(all.vertices.size()));
  }
  // Larger first; a cluster's first vertex is its smallest index, which breaks ties.
  std::vector<std::uint32_t> order(all.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return all[a].size() > all[b].size(); });
  Seeds sorted;
  for (const std::uint32_t s : order) {
    sorted.vertices.insert(sorted.vertices.end(), all[s].begin(), all[s].end());
    sorted.offsets.push_back(static_cast<std::uint32_t>(sorted.vertices.size()));
  }
  return sorted;
}

// A region under construction: members in breadth-first order, their foot parameters and distances.
struct Grown {
  std::vector<std::uint32_t> members;
  std::vector<Eigen::Vector2f> foot;
  std::vector<float> gap;
  std::size_t size() const { return members.size(); }
};

// Breadth-first growth over the graph's edges. One instance per segmentation: the stamp marks the
// vertices a growth has tested, so nothing of size n is cleared between growths, and a growth
// costs O(its region and frontier).
class MeshGrower {
 public:
  MeshGrower(std::span<const Eigen::Vector3f> positions, std::span<const Eigen::Vector3f> normals,
             const NeighborGraph& graph, std::span<const std::uint8_t> sharp, std::span<const std::int32_t> region,
             double distance, double angle)
      : positions_(positions), normals_(normals), graph_(graph), sharp_(sharp), region_(region),
        stamp_(positions.size(), 0), distance_(distance), cos_angle_(std::cos(angle)) {}

  // The seed vertices within eps0 of `surface`, and every unassigned, non-sharp vertex connected to
  // them through G0 and G1 compatible ones. A wave's candidates are tested in parallel and appended
  // in wave order; each starts its foot search from the foot of the member that reached it.
  void grow(const Surface& surface, std::span<const std::uint32_t> seed, Grown& out) {
    ++current_;
    out.members.clear();
    out.foot.clear();
    out.gap.clear();
    test_.resize(seed.size());
    parallel_for(seed.size(), [&](std::size_t s) {
      const Projection p = surface.project(at(positions_, seed[s]));
      test_[s] = {p.parameters.cast<float>(), static_cast<float>(std::abs(p.signed_distance)), false};
      test_[s].accepted = test_[s].gap < distance_;
    }, 64);
    for (std::size_t s = 0; s < seed.size(); ++s) {
      stamp_[seed[s]] = current_;
      if (test_[s].accepted) append(out, seed[s], test_[s]);
    }
    for (std::size_t begin = 0; begin < out.size();) {
      const std::size_t end = out.size();
      candidates_.clear();
      from_.clear();
      for (std::size_t m = begin; m < end; ++m)
        for (const std::uint32_t j : graph_.neighbors(out.members[m]))
          if (stamp_[j] != current_ && region_[j] < 0 && !sharp_[j]) {
            stamp_[j] = current_;
            candidates_.push_back(j);
            from_.push_back(static_cast<std::uint32_t>(m));
          }
      test_.resize(candidates_.size());
      parallel_for(candidates_.size(), [&](std::size_t c) {
        const std::uint32_t j = candidates_[c];
        const Projection p = surface.project(at(positions_, j), out.foot[from_[c]].cast<double>());
        const double d = std::abs(p.signed_distance);
        const bool g1 = std::abs(p.normal.dot(normals_[j].cast<double>())) >= cos_angle_;
        test_[c] = {p.parameters.cast<float>(), static_cast<float>(d), d < distance_ && g1};
      }, 128);
      for (std::size_t c = 0; c < candidates_.size(); ++c)
        if (test_[c].accepted) append(out, candidates_[c], test_[c]);
      begin = end;
    }
  }

 private:
  struct Test {
    Eigen::Vector2f foot;
    float gap;
    bool accepted;
  };
  static void append(Grown& out, std::uint32_t vertex, const Test& test) {
    out.members.push_back(vertex);
    out.foot.push_back(test.foot);
    out.gap.push_back(test.gap);
  }

  std::span<const Eigen::Vector3f> positions_, normals_;
  const NeighborGraph& graph_;
  std::span<const std::uint8_t> sharp_;
  std::span<const std::int32_t> region_;
  std::vector<std::uint32_t> stamp_;
  std::uint32_t current_ = 0;
  double distance_, cos_angle_;
  std::vector<std::uint32_t> candidates_, from_;
  std::vector<Test> test_;
};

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

// Leftover vertices join a surface whose normal is within this many eps1 of theirs: normals next to
// a crease are rough, but not as far off as the other side's (it stops absorption crossing it).
constexpr double k_absorb_angle_factor = 2.0;

// Leftovers next to regions, in waves: each joins the adjacent region whose surface is nearest,
// if within eps0 and 2 eps1. A wave decides its vertices from the labels before it; the next wave looks only
// at the unassigned neighbours of those that joined.
void absorb_leftovers(const Shape& shape, const NeighborGraph& graph, std::span<const Eigen::Vector3f> normals, int waves,
                      MeshSegmentResult& result) {
  const double cos_angle = std::cos(std::min(k_absorb_angle_factor * result.angle, std::numbers::pi / 2.0));
  std::vector<std::int32_t>& region = result.region;
  std::vector<std::uint8_t> queued(region.size(), 0);
  std::vector<std::uint32_t> open, next;
  const auto queue_neighbours = [&](std::uint32_t i, std::vector<std::uint32_t>& into) {
    for (const std::uint32_t j : graph.neighbors(i))
      if (region[j] < 0 && !queued[j]) {
        queued[j] = 1;
        into.push_back(j);
      }
  };
  for (std::uint32_t i = 0; i < region.size(); ++i)
    if (region[i] >= 0) queue_neighbours(i, open);
  struct Choice {
    std::int32_t region;
    Eigen::Vector2f foot;
    float gap;
  };
  std::vector<Choice> choice;
  for (int wave = 0; wave < waves && !open.empty(); ++wave) {
    choice.assign(open.size(), {-1, Eigen::Vector2f::Zero(), 0.0f});
    parallel_for(open.size(), [&](std::size_t o) {
      const std::uint32_t i = open[o];
      const auto neighbours = graph.neighbors(i);
      double best = result.distance;
      for (std::size_t a = 0; a < neighbours.size(); ++a) {
        const std::int32_t r = region[neighbours[a]];
        const bool tested = std::any_of(neighbours.begin(), neighbours.begin() + static_cast<std::ptrdiff_t>(a),
                                        [&](std::uint32_t k) { return region[k] == r; });
        if (r < 0 || tested) continue;
        const Projection p =
            result.regions[r].surface.project(at(shape.positions, i), result.foot[neighbours[a]].cast<double>());
        const double d = std::abs(p.signed_distance);
        if (std::abs(p.normal.dot(normals[i].cast<double>())) < cos_angle) continue;
        if (d < best || (d == best && r < choice[o].region)) {
          best = d;
          choice[o] = {r, p.parameters.cast<float>(), static_cast<float>(d)};
        }
      }
    }, 64);
    for (std::size_t o = 0; o < open.size(); ++o) {
      const std::uint32_t i = open[o];
      queued[i] = 0;  // one that stays open comes back when a neighbour joins a region
      if (choice[o].region < 0) continue;
      region[i] = choice[o].region;
      result.foot[i] = choice[o].foot;
      result.gap[i] = choice[o].gap;
      ++result.absorbed;
    }
    next.clear();
    for (const std::uint32_t i : open)
      if (region[i] >= 0) queue_neighbours(i, next);
    open.swap(next);
  }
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

// Passes over the leftover vertices at most; each costs O(n) besides its growth, and a pass gives
// each connected leftover part one seed, so a large part takes as many passes as it has surfaces.
constexpr int k_leftover_passes = 256;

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
    fit_sample(shape.positions, normals, vertices, params.fit_sample, sample, points, sample_normals);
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

// Points, RMS and maximum distance of every region, and the unassigned count.
void region_statistics(MeshSegmentResult& result) {
  std::vector<double> sum2(result.regions.size(), 0.0);
  result.unassigned = 0;
  for (std::size_t i = 0; i < result.region.size(); ++i) {
    const std::int32_t r = result.region[i];
    if (r < 0) {
      ++result.unassigned;
      continue;
    }
    SegmentRegion& record = result.regions[r];
    ++record.points;
    sum2[r] += double(result.gap[i]) * result.gap[i];
    record.max_error = std::max(record.max_error, double(result.gap[i]));
  }
  for (std::size_t r = 0; r < result.regions.size(); ++r)
    result.regions[r].rms = std::sqrt(sum2[r] / static_cast<double>(std::max<std::size_t>(result.regions[r].points, 1)));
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
  if (!(p.distance >= 0.0) || !(p.angle >= 0.0) || !(p.g0_factor > 0.0) || !(p.g1_factor > 0.0) || p.erosion < 0 ||
      !(p.percentile >= 0.0 && p.percentile <= 100.0) || p.min_seed < 16 || p.max_seed < p.min_seed || !(p.hold >= 1.0) || p.fit_sample < 64 || p.max_iterations < 1 || !(p.growth_stop >= 0.0) || p.absorb_waves < 0 ||
      p.kinds.empty())
    throw std::invalid_argument(
        "segment_mesh: need thresholds >= 0, factors > 0, percentile 0 to 100, hold >= 1, erosion >= 0, 16 <= min_seed <= max_seed, fit_sample >= 64, "
        "max_iterations >= 1, growth_stop >= 0, absorb_waves >= 0 and at least one kind");
  const std::size_t n = shape.size();
  if (graph.size() != n || analysis.hk_label.size() != n || analysis.sharp.sharp.size() != n)
    throw std::invalid_argument("segment_mesh: graph or analysis of another shape");
}

}  // namespace

MeshSegmentResult segment_mesh(const Shape& shape, const NeighborGraph& graph, const AnalyzeResult& analysis,
                               const MeshSegmentParams& params) {
  check(params, shape, graph, analysis);
  const std::size_t n = shape.size();
  const std::span<const Eigen::Vector3f> positions = shape.positions;
  const std::span<const std::uint8_t> sharp = analysis.sharp.sharp;
  MeshSegmentResult result;
  result.region.assign(n, -1);
  result.foot.assign(n, Eigen::Vector2f::Zero());
  result.gap.assign(n, 0.0f);
  // Floors for noise-free data: a thousandth of the spacing and one degree are rounding there.
  // A G0 noise beyond the spacing is model error of the analysis' quadrics (a coarse CAD mesh), not
  // noise a scanner that samples a surface could have; a thousandth of the spacing is rounding.
  const double spacing = analysis.mean_spacing;
  result.distance = params.distance > 0.0
                        ? params.distance
                        : std::clamp(params.g0_factor * analysis.noise_g0_threshold, 1e-3 * spacing, spacing);
  result.angle = params.angle > 0.0 ? params.angle
                                    : std::clamp(params.g1_factor * unoriented_g1_threshold(analysis, params.percentile),
                                                 std::numbers::pi / 180.0, std::numbers::pi / 6.0);
  result.min_region = params.min_region > 0 ? params.min_region : std::max(params.min_seed, n / 2000);
  result.max_hole = params.max_hole > 0 ? params.max_hole : n / 100;
  if (n == 0) return result;

  const auto start = Clock::now();
  const std::vector<Eigen::Vector3f> normals = analysis_normals(shape, graph);
  const Seeds seeds = find_seeds(graph, analysis.hk_label, sharp, params.erosion, params.min_seed);
  result.seeds = seeds.size();
  result.seconds_seeds = seconds_since(start);

  const auto growth_start = Clock::now();
  std::vector<std::int32_t>& region = result.region;
  MeshGrower grower(positions, normals, graph, sharp, region, result.distance, result.angle);
  // The analysis' noise estimate (robust to model error: from its best-fitting balls). Below eps0 / 10
  // it is rounding (clean CAD data), not a scale to compare fits with; above eps0 / 3 G0 would reject
  // noise, so it is the estimate that is wrong (model error on a coarse mesh).
  const double sigma = std::clamp(analysis.curvature.noise_sigma, result.distance / 10.0, result.distance / 3.0);
  Grown grown, next;
  std::vector<std::uint32_t> seed_points, sample;
  std::vector<Eigen::Vector3d> sample_points, sample_normals;
  std::vector<SurfaceKind> kinds;
  std::vector<float> gaps;
  // Fits the simplest kind (not simpler than `simplest`) to the first `count` members of `from`,
  // regrows with it into `to`, and says whether it holds them: the regrow keeps at least `count`
  // vertices and their median distance, as a sigma, is within `hold` of the noise. The median, so
  // that the thin bands a region takes beyond a tangent-continuous edge (within eps0 and eps1) do
  // not count; over every vertex, so a model error of a fraction of the noise shows above its spread.
  const auto refit = [&](std::span<const std::uint32_t> from, SurfaceKind simplest, Grown& to, Surface& fitted) {
    fit_sample(positions, normals, from, params.fit_sample, sample, sample_points, sample_normals);
    // The simplest kind that can hold them: its RMS on the sample within the hold, allowing for the
    // RMS's spread (a kind within the usual 25% of the best would fail the hold test below).
    const double tolerance = params.hold * sigma * (1.0 + 2.0 / std::sqrt(2.0 * static_cast<double>(sample.size())));
    const std::size_t count = from.size();
    // median |N(0, sigma)| = 0.6745 sigma; its relative spread over n vertices is about 1.1 / sqrt(n)
    const double limit = params.hold * (1.0 + 2.2 / std::sqrt(static_cast<double>(count))) * sigma * 0.6745;
    for (;;) {
      kinds.clear();
      for (const SurfaceKind kind : params.kinds)
        if (kind >= simplest) kinds.push_back(kind);
      const FitResult fit = fit_simplest(sample_points, sample_normals, kinds, tolerance);
      if (!fit.ok) return false;
      grower.grow(fit.surface, seed_points, to);
      if (to.size() >= count) {
        gaps.assign(to.gap.begin(), to.gap.begin() + static_cast<std::ptrdiff_t>(count));
        const auto middle = gaps.begin() + static_cast<std::ptrdiff_t>(count / 2);
        std::nth_element(gaps.begin(), middle, gaps.end());
        if (*middle <= limit) {
          fitted = fit.surface;
          return true;
        }
      }
      // A more complex kind may hold what this one, good enough on the sample, does not (a B-spline
      // surface where one Bezier patch stops).
      const auto more = std::find_if(params.kinds.begin(), params.kinds.end(),
                                     [&](SurfaceKind kind) { return kind > fit.surface.kind(); });
      if (more == params.kinds.end()) return false;
      simplest = *more;
    }
  };
  const auto grow_from = [&](std::span<const std::uint32_t> cluster) {
    std::vector<std::uint32_t> available;
    for (const std::uint32_t i : cluster)
      if (region[i] < 0) available.push_back(i);
    if (available.size() < params.min_seed) return;
    ++result.seeds_grown;
    // A large cluster may span two surfaces that meet tangentially (one label, no sharp edge
    // between): its seed is a disc about its deepest vertex, halved while no surface holds it.
    Surface surface;
    bool held_seed = false;
    for (std::size_t size = std::min(available.size(), params.max_seed); size >= params.min_seed && !held_seed; size /= 2) {
      seed_points.assign(available.begin(), available.begin() + static_cast<std::ptrdiff_t>(size));
      held_seed = refit(seed_points, params.kinds.front(), grown, surface);
    }
    if (!held_seed) return;
    std::size_t held = seed_points.size();  // the first `held` members are what `surface` holds
    int iterations = 1;
    Surface candidate;
    while (iterations < params.max_iterations) {
      // All of the region, else its held part and half, then a quarter, of what the last regrow added.
      std::size_t count = grown.size();
      bool holds = refit(std::span(grown.members).first(count), surface.kind(), next, candidate);
      for (int attempt = 0; attempt < 2 && !holds && count > held + 1; ++attempt) {
        count = held + (count - held) / 2;
        holds = refit(std::span(grown.members).first(count), surface.kind(), next, candidate);
      }
      ++iterations;
      if (!holds) break;
      surface = candidate;
      std::swap(grown, next);
      held = count;
      if (static_cast<double>(grown.size()) <= (1.0 + params.growth_stop) * static_cast<double>(held)) break;
    }
    // The region is what its surface was fitted to and holds (the regrow's extrapolated margin
    // beyond it is left to the neighbouring regions).
    const std::size_t size = std::min(grown.size(), static_cast<std::size_t>((1.0 + params.growth_stop) * double(held)) + 1);
    if (size < result.min_region) return;
    const auto id = static_cast<std::int32_t>(result.regions.size());
    for (std::size_t m = 0; m < size; ++m) {
      const std::uint32_t i = grown.members[m];
      region[i] = id;
      result.foot[i] = grown.foot[m];
      result.gap[i] = grown.gap[m];
    }
    SegmentRegion record;
    record.surface = surface;
    record.seed = seed_points.front();
    record.iterations = iterations;
    result.regions.push_back(record);
  };
  for (std::size_t s = 0; s < seeds.size(); ++s) grow_from(seeds[s]);
  // Parts whose labels are too speckled to leave seeds (coarse or CAD meshes): the unassigned
  // vertices eroded the same way, labels ignored.
  // Repeated while it makes regions: a leftover cluster may span several surfaces, and its seed
  // disc gives only one of them a region.
  std::vector<std::int32_t> rest(n);
  for (int pass = 0; pass < k_leftover_passes; ++pass) {
    for (std::size_t i = 0; i < n; ++i) rest[i] = region[i] < 0 ? 0 : -1;
    const Seeds leftover = find_seeds(graph, rest, sharp, params.erosion, params.min_seed);
    result.seeds += leftover.size();
    const std::size_t before = result.regions.size();
    for (std::size_t s = 0; s < leftover.size(); ++s) grow_from(leftover[s]);
    if (result.regions.size() == before) break;
  }
  result.seconds_growth = seconds_since(growth_start);

  const auto holes_start = Clock::now();
  absorb_leftovers(shape, graph, normals, params.absorb_waves, result);
  remove_holes(shape, graph, result);
  refit_regions(shape, normals, params, result);
  region_statistics(result);
  result.seconds_holes = seconds_since(holes_start);
  return result;
}

void project_to_regions(const MeshSegmentResult& result, std::span<Eigen::Vector3f> positions,
                        std::span<Eigen::Vector3f> normals) {
  if (positions.size() != result.region.size() || (!normals.empty() && normals.size() != positions.size()))
    throw std::invalid_argument("project_to_regions: sizes differ from the segmentation's");
  parallel_for(positions.size(), [&](std::size_t i) {
    const std::int32_t r = result.region[i];
    if (r < 0) return;
    const Projection p = result.regions[r].surface.project(positions[i].cast<double>(), result.foot[i].cast<double>());
    positions[i] = p.foot.cast<float>();
    if (!normals.empty()) normals[i] = (normals[i].cast<double>().dot(p.normal) < 0.0 ? -p.normal : p.normal).cast<float>();
  });
}

}  // namespace scanfit
