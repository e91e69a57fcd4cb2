#include "scanfit/segmentation/segment_points.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <tbb/parallel_sort.h>

#include "scanfit/analysis/percentile.h"
#include "scanfit/core/parallel.h"
#include "scanfit/fitting/height_field.h"
#include "scanfit/fitting/primitive_fit.h"
#include "scanfit/neighbors/kdtree.h"

namespace scanfit {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

Eigen::Vector3d at(std::span<const Eigen::Vector3f> positions, std::uint32_t i) { return positions[i].cast<double>(); }

// The growth row of a point: the nearest neighbour in each of `width` equal sectors around the
// normal first, then the nearest of the rest. Plain k nearest neighbours of a striped or
// lattice-like scan can all lie along one line or lattice direction; growth over them then never
// crosses to the next line, and regions stop at a fixed size whatever the surface.
void balanced_row(std::span<const Eigen::Vector3f> positions, std::uint32_t i, const Eigen::Vector3d& normal,
                  std::span<const Neighbor> found, std::span<std::uint32_t> row) {
  const Eigen::Vector3d u = normal.unitOrthogonal(), v = normal.cross(u);
  const std::size_t width = row.size();
  constexpr std::size_t k_none = ~std::size_t{0};
  std::array<std::size_t, 16> nearest_in_sector;
  nearest_in_sector.fill(k_none);
  std::array<bool, 64> taken{};
  for (std::size_t f = 0; f < found.size() && f < taken.size(); ++f) {
    if (found[f].index == i) continue;
    const Eigen::Vector3d d = at(positions, found[f].index) - at(positions, i);
    const double turn = std::atan2(d.dot(v), d.dot(u)) / (2.0 * std::numbers::pi) + 0.5;  // 0 to 1
    const std::size_t sector = std::min(width - 1, static_cast<std::size_t>(turn * static_cast<double>(width)));
    if (nearest_in_sector[sector] == k_none) nearest_in_sector[sector] = f;  // found is nearest first
  }
  std::size_t t = 0;
  for (std::size_t sector = 0; sector < width; ++sector)
    if (nearest_in_sector[sector] != k_none) taken[nearest_in_sector[sector]] = true;
  for (std::size_t f = 0; f < found.size() && f < taken.size() && t < width; ++f)
    if (taken[f]) row[t++] = found[f].index;
  for (std::size_t f = 0; f < found.size() && f < taken.size() && t < width; ++f)
    if (!taken[f] && found[f].index != i) row[t++] = found[f].index;
}

// Per point: PCA normal, surface variation and the growth row, from one k-NN query. Queries run
// in the tree's Morton order, so consecutive queries touch the same nodes.
void point_features(std::span<const Eigen::Vector3f> positions, const KdTree& tree, std::size_t k, std::size_t width,
                    std::vector<std::uint32_t>& rows, std::vector<Eigen::Vector3f>& normals, std::vector<float>& variation) {
  const std::span<const std::uint32_t> order = tree.order();
  parallel_for_chunks(
      positions.size(),
      [&](std::size_t begin, std::size_t end) {
        std::vector<Neighbor> found;
        for (std::size_t r = begin; r < end; ++r) {
          const std::uint32_t i = order[r];
          const std::span<std::uint32_t> row(rows.data() + static_cast<std::size_t>(i) * width, width);
          std::fill(row.begin(), row.end(), i);  // a short row repeats the point itself: a no-op neighbour
          normals[i] = Eigen::Vector3f::Zero();
          variation[i] = 1.0f;  // never an early seed
          if (!positions[i].allFinite()) continue;
          tree.knn(positions[i], k, found);
          const Eigen::Vector3d origin = at(positions, i);
          Eigen::Vector3d mean = Eigen::Vector3d::Zero();
          Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
          for (const Neighbor& f : found) {
            const Eigen::Vector3d d = at(positions, f.index) - origin;
            mean += d;
            scatter += d * d.transpose();
          }
          const double m = static_cast<double>(found.size());
          mean /= m;
          const Eigen::Matrix3d covariance = scatter / m - mean * mean.transpose();
          Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen;
          eigen.computeDirect(covariance);
          const Eigen::Vector3d lambda = eigen.eigenvalues().cwiseMax(0.0);
          const double total = lambda.sum();
          if (!(total > 0.0)) continue;
          variation[i] = static_cast<float>(lambda[0] / total);
          const Eigen::Vector3d normal = eigen.eigenvectors().col(0).normalized();
          normals[i] = normal.cast<float>();
          balanced_row(positions, i, normal, found, row);
        }
      },
      64);
}

struct NoiseEstimate {
  double sigma = 0.0;         // model units
  double normal_noise = 0.0;  // radians
  double spacing = 0.0;       // model units
};

// On a fixed stride of points: quadric residual standard error (sigma), the angle between the PCA
// normal and the quadric normal (normal noise), and the 8th-distinct-neighbour spacing of mean_spacing().
NoiseEstimate estimate_noise(std::span<const Eigen::Vector3f> positions, std::span<const Eigen::Vector3f> normals,
                             const KdTree& tree, std::size_t k) {
  constexpr std::size_t k_samples = 10000;
  const std::size_t n = positions.size();
  const std::size_t samples = std::min(n, k_samples);
  const std::size_t stride = std::max<std::size_t>(1, n / std::max<std::size_t>(samples, 1));
  const std::size_t neighbours = std::max<std::size_t>(k, 60);
  std::vector<double> residual(samples, -1.0), angle(samples, -1.0), spacing(samples, -1.0);
  parallel_for_chunks(samples, [&](std::size_t begin, std::size_t end) {
    std::vector<Neighbor> found;
    std::vector<Eigen::Vector3d> local;
    for (std::size_t s = begin; s < end; ++s) {
      const std::uint32_t i = static_cast<std::uint32_t>(s * stride);
      if (!positions[i].allFinite() || normals[i].isZero()) continue;
      spacing[s] = tree.kth_distinct_distance(positions[i], 8) * std::sqrt(std::numbers::pi / 7.0);
      tree.knn(positions[i], neighbours, found);
      if (found.size() < 10) continue;
      const LocalFrame frame = LocalFrame::from_normal(at(positions, i), normals[i].cast<double>());
      local.clear();
      for (const Neighbor& f : found) local.push_back(frame.to_local(at(positions, f.index)));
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
    return percentile(std::move(valid), 50.0);
  };
  NoiseEstimate out;
  out.sigma = median_of_valid(residual);
  out.normal_noise = median_of_valid(angle);
  double sum = 0.0;
  std::size_t count = 0;
  for (const double d : spacing)
    if (d > 0.0) sum += d, ++count;
  out.spacing = count > 0 ? sum / static_cast<double>(count) : 0.0;
  return out;
}

// Breadth-first region growth over the fixed-width rows. One instance per segmentation; the
// stamp marks the points a growth has looked at, so nothing is cleared between growths.
class Grower {
 public:
  Grower(std::span<const Eigen::Vector3f> positions, std::span<const Eigen::Vector3f> normals,
         std::span<const std::uint32_t> rows, std::size_t width, std::span<const std::int32_t> region,
         double distance, double angle)
      : positions_(positions), normals_(normals), rows_(rows), width_(width), region_(region),
        stamp_(positions.size(), 0), distance_(distance), cos_angle_(std::cos(angle)) {}

  // The unlabeled points within `radius` of `seed` reachable through points that are (rows).
  std::vector<std::uint32_t> seed_region(std::uint32_t seed, double radius) {
    ++current_;
    std::vector<std::uint32_t> out{seed};
    stamp_[seed] = current_;
    const Eigen::Vector3f centre = positions_[seed];
    const float radius2 = static_cast<float>(radius * radius);
    for (std::size_t q = 0; q < out.size(); ++q)
      for (const std::uint32_t j : row(out[q]))
        if (stamp_[j] != current_ && region_[j] < 0 && (positions_[j] - centre).squaredNorm() < radius2) {
          stamp_[j] = current_;
          out.push_back(j);
        }
    return out;
  }

  struct Grown {
    std::vector<std::uint32_t> members;  // breadth-first order, the seed region's first
    std::vector<Eigen::Vector2f> uv;     // foot parameters (start of the neighbours' projections)
    std::vector<float> distance;         // |distance| to the surface, model units
  };

  // The seed region (`whole_seed`) or its G0 and G1 compatible points, and every unlabeled point
  // connected to them through compatible points. The first plane of a curved seed region is
  // steeper than G1 allows at its rim, so it keeps the whole seed region; a refitted surface keeps
  // only what it holds (a seed region that reached over an edge). Candidates of one breadth-first wave are tested in parallel and appended in wave order.
  void grow(const Surface& surface, std::span<const std::uint32_t> seed, bool whole_seed, Grown& out) {
    ++current_;
    accepted_.assign(seed.size(), 0);
    foot_.resize(seed.size());
    gap_.resize(seed.size());
    parallel_for(seed.size(), [&](std::size_t s) {
      stamp_[seed[s]] = current_;
      accepted_[s] = compatible(surface, seed[s], nullptr, foot_[s], gap_[s]) || whole_seed;
    }, 64);
    out.members.clear();
    out.uv.clear();
    out.distance.clear();
    append_accepted(seed, out);
    for (std::size_t begin = 0; begin < out.members.size();) {
      const std::size_t end = out.members.size();
      candidates_.clear();
      from_.clear();
      for (std::size_t m = begin; m < end; ++m)
        for (const std::uint32_t j : row(out.members[m]))
          if (stamp_[j] != current_ && region_[j] < 0) {
            stamp_[j] = current_;
            candidates_.push_back(j);
            from_.push_back(static_cast<std::uint32_t>(m));
          }
      accepted_.assign(candidates_.size(), 0);
      foot_.resize(candidates_.size());
      gap_.resize(candidates_.size());
      parallel_for(candidates_.size(), [&](std::size_t c) {
        accepted_[c] = compatible(surface, candidates_[c], &out.uv[from_[c]], foot_[c], gap_[c]);
      }, 128);
      append_accepted(candidates_, out);
      begin = end;
    }
  }

  // G0 (|distance| < eps0) and G1 (normal angle, unoriented, < eps1) compatibility of point j with
  // the surface; its foot parameters and distance. `start`: a neighbour's foot, where projection starts.
  bool compatible(const Surface& surface, std::uint32_t j, const Eigen::Vector2f* start, Eigen::Vector2f& foot,
                  float& gap) const {
    if (!positions_[j].allFinite()) return false;
    const Eigen::Vector3d x = at(positions_, j);
    const Projection p = start ? surface.project(x, start->cast<double>()) : surface.project(x);
    const double d = std::abs(p.signed_distance);
    foot = p.parameters.cast<float>();
    gap = static_cast<float>(d);
    return d < distance_ && std::abs(p.normal.dot(normals_[j].cast<double>())) >= cos_angle_;
  }

  // Appends the points of `tested` whose test passed, in their order (deterministic).
  void append_accepted(std::span<const std::uint32_t> tested, Grown& out) const {
    for (std::size_t c = 0; c < tested.size(); ++c)
      if (accepted_[c]) {
        out.members.push_back(tested[c]);
        out.uv.push_back(foot_[c]);
        out.distance.push_back(gap_[c]);
      }
  }

  std::span<const std::uint32_t> row(std::uint32_t i) const { return rows_.subspan(static_cast<std::size_t>(i) * width_, width_); }

 private:
  std::span<const Eigen::Vector3f> positions_, normals_;
  std::span<const std::uint32_t> rows_;
  std::size_t width_;
  std::span<const std::int32_t> region_;
  std::vector<std::uint32_t> stamp_;
  std::uint32_t current_ = 0;
  double distance_, cos_angle_;
  std::vector<std::uint32_t> candidates_, from_;
  std::vector<std::uint8_t> accepted_;
  std::vector<Eigen::Vector2f> foot_;
  std::vector<float> gap_;
};

// Region fits: a region's points passed G0 by construction, so no trimmed refits; a kind that has not
// converged in 30 iterations is not the region's kind; a spline gets the spans that hold the region
// within `target` (1.2 sigma).
FitParams region_fit(double target) { return {.trim = 0.0, .max_iterations = 30, .spline_target_rms = target}; }

constexpr std::array k_seed_kinds{SurfaceKind::Plane, SurfaceKind::Sphere, SurfaceKind::Cylinder, SurfaceKind::Cone};

bool is_freeform(SurfaceKind kind) { return kind == SurfaceKind::Bezier || kind == SurfaceKind::Spline; }

// Every m-th member (m the smallest leaving at most `limit`), with its normal turned to the side of
// the surface's normal: the cone's start uses the normals' mean, which needs one orientation.
void fit_sample(std::span<const Eigen::Vector3f> positions, std::span<const Eigen::Vector3f> normals,
                const Grower::Grown& grown, const Surface& surface, std::size_t limit,
                std::vector<Eigen::Vector3d>& points, std::vector<Eigen::Vector3d>& sample_normals) {
  const std::size_t n = grown.members.size();
  const std::size_t stride = (n + limit - 1) / limit;
  points.clear();
  sample_normals.clear();
  for (std::size_t m = 0; m < n; m += stride) {
    const std::uint32_t i = grown.members[m];
    points.push_back(at(positions, i));
    Eigen::Vector3d normal = normals[i].cast<double>();
    if (normal.dot(surface.project(points.back(), grown.uv[m].cast<double>()).normal) < 0.0) normal = -normal;
    sample_normals.push_back(normal);
  }
}

// Fragments: growth from one seed can stop short of the end of its surface (G1 on a stretch of
// noisier normals, a narrow band whose first fits were poor), and a later seed then grows the rest
// as a region of its own. In increasing size, a region joins a larger touching region when that
// one's surface, refitted (from where it is) to both, holds at least 95% of each, G0 and G1 (on
// every m-th point, at most 256 of the smaller and 512 of the larger); the first such touching
// region in id order. Returns the number of regions merged away; ids are compacted in their order
// and the points of the regions that grew get their distances (`gap`) to the refitted surface.
std::size_t merge_fragments(std::span<const Eigen::Vector3f> positions, const Grower& grower, SegmentResult& result,
                            std::span<float> gap) {
  constexpr double k_held = 0.95;
  constexpr std::size_t k_probe_small = 256, k_probe_large = 512;
  const std::size_t count = result.regions.size();
  const std::size_t n = positions.size();
  std::vector<std::vector<std::uint32_t>> members(count);
  std::vector<std::vector<std::int32_t>> touching(count);
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::int32_t a = result.region[i];
    if (a < 0) continue;
    members[a].push_back(i);
    for (const std::uint32_t j : grower.row(i))
      if (const std::int32_t b = result.region[j]; b >= 0 && b != a) touching[a].push_back(b);
  }
  std::vector<std::int32_t> root(count);
  std::iota(root.begin(), root.end(), 0);
  const auto find = [&](std::int32_t r) {
    while (root[r] != r) r = root[r] = root[root[r]];
    return r;
  };
  const auto probe = [&](std::int32_t r, std::size_t limit) {
    const std::vector<std::uint32_t>& points = members[r];
    const std::size_t stride = std::max<std::size_t>(1, points.size() / limit);
    std::vector<std::uint32_t> out;
    for (std::size_t m = 0; m < points.size(); m += stride) out.push_back(points[m]);
    return out;
  };
  // The fraction of `points` G0 and G1 compatible with `surface` (G1 too: a patch bent around an
  // edge can hold two faces within eps0, but not their normals).
  const auto held = [&](const Surface& surface, std::span<const std::uint32_t> points) {
    std::vector<std::uint8_t> in(points.size());
    parallel_for(points.size(), [&](std::size_t q) {
      Eigen::Vector2f foot;
      float gap = 0.0f;
      in[q] = grower.compatible(surface, points[q], nullptr, foot, gap);
    }, 16);
    return static_cast<double>(std::count(in.begin(), in.end(), 1)) / static_cast<double>(std::max<std::size_t>(points.size(), 1));
  };
  std::vector<std::int32_t> order(count);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::int32_t a, std::int32_t b) { return members[a].size() < members[b].size(); });
  std::vector<std::uint8_t> grew(count, 0);
  std::size_t merged = 0;
  for (const std::int32_t a : order) {
    std::vector<std::int32_t> candidates;
    for (const std::int32_t t : touching[a]) candidates.push_back(find(t));
    std::sort(candidates.begin(), candidates.end());
    candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
    const std::vector<std::uint32_t> small = probe(a, k_probe_small);
    for (const std::int32_t b : candidates) {
      if (b == a || members[b].size() <= members[a].size()) continue;
      const std::vector<std::uint32_t> large = probe(b, k_probe_large);
      std::vector<Eigen::Vector3d> both;
      for (const std::uint32_t i : large) both.push_back(at(positions, i));
      for (const std::uint32_t i : small) both.push_back(at(positions, i));
      const FitResult fit = refine_surface(result.regions[b].surface, both);
      if (!fit.ok || held(fit.surface, small) < k_held || held(fit.surface, large) < k_held) continue;
      result.regions[b].surface = fit.surface;
      root[a] = b;
      grew[b] = 1;
      members[b].insert(members[b].end(), members[a].begin(), members[a].end());
      members[a].clear();
      touching[b].insert(touching[b].end(), touching[a].begin(), touching[a].end());
      ++merged;
      break;
    }
  }
  if (merged == 0) return 0;
  std::vector<std::int32_t> new_id(count, -1);
  std::vector<SegmentRegion> kept;
  for (std::size_t r = 0; r < count; ++r)
    if (find(static_cast<std::int32_t>(r)) == static_cast<std::int32_t>(r)) {
      new_id[r] = static_cast<std::int32_t>(kept.size());
      kept.push_back(result.regions[r]);
      if (!grew[r]) continue;
      const std::vector<std::uint32_t>& points = members[r];
      parallel_for(points.size(), [&](std::size_t m) {
        gap[points[m]] = static_cast<float>(kept.back().surface.distance(at(positions, points[m])));
      }, 64);
    }
  for (std::int32_t& r : result.region)
    if (r >= 0) r = new_id[find(r)];
  result.regions = std::move(kept);
  return merged;
}

// Waves of reassignment of `open` points to the touching region (own included) whose surface is
// nearest: an unlabeled point only within `limit`, a labeled one to any nearer touching region
// (ties to the lower id, its own region first). A point that changed is settled; the rest are
// decided again in the next wave, from the new labels. Returns the points that changed.
std::size_t settle(std::span<const Eigen::Vector3f> positions, const Grower& grower, std::span<const SegmentRegion> regions,
                   double limit, int waves, std::vector<std::uint32_t>& open, std::span<std::int32_t> region,
                   std::span<float> gap) {
  std::vector<std::int32_t> choice;
  std::vector<float> choice_gap;
  std::size_t changed = 0;
  for (int wave = 0; wave < waves && !open.empty(); ++wave) {
    choice.assign(open.size(), -1);
    choice_gap.assign(open.size(), 0.0f);
    parallel_for(open.size(), [&](std::size_t o) {
      const std::uint32_t i = open[o];
      const Eigen::Vector3d x = at(positions, i);
      const std::int32_t own = region[i];
      double best = own >= 0 ? gap[i] : limit;
      std::int32_t chosen = own;
      for (const std::uint32_t j : grower.row(i)) {
        const std::int32_t r = region[j];
        if (r < 0 || r == own || r == chosen) continue;
        const double d = regions[r].surface.distance(x);
        if (d < best || (d == best && chosen != own && r < chosen)) best = d, chosen = r;
      }
      if (chosen != own) choice[o] = chosen, choice_gap[o] = static_cast<float>(best);
    }, 64);
    std::size_t kept = 0, joined = 0;
    for (std::size_t o = 0; o < open.size(); ++o) {
      if (choice[o] < 0) {
        open[kept++] = open[o];
        continue;
      }
      region[open[o]] = choice[o];
      gap[open[o]] = choice_gap[o];
      ++joined;
    }
    open.resize(kept);
    changed += joined;
    if (joined == 0) break;
  }
  return changed;
}

}  // namespace

SegmentResult segment_points(std::span<const Eigen::Vector3f> positions, const SegmentParams& params) {
  if (params.k < 4 || params.k > 64 || params.growth_k < 1 || params.growth_k >= params.k || params.growth_k > 16)
    throw std::invalid_argument("segment_points: need 4 <= k <= 64 and 1 <= growth_k < k, growth_k <= 16");
  if (params.kinds.empty() || params.fit_sample < 64 || params.max_iterations < 1 || params.distance < 0.0 ||
      params.angle < 0.0 || params.seed_radius < 0.0)
    throw std::invalid_argument("segment_points: kinds, fit_sample >= 64, max_iterations >= 1, non-negative thresholds");
  const auto start = Clock::now();
  const std::size_t n = positions.size();
  SegmentResult result;
  result.region.assign(n, -1);
  if (n < params.k) {
    result.unassigned = n;
    return result;
  }
  const std::size_t width = params.growth_k;
  std::vector<std::uint32_t> rows(n * width);
  result.normals.resize(n);
  result.surface_variation.resize(n);
  NoiseEstimate noise;
  {
    const KdTree tree(positions);  // built once, gone before growth
    point_features(positions, tree, params.k, width, rows, result.normals, result.surface_variation);
    noise = estimate_noise(positions, result.normals, tree, params.k);
  }
  result.spacing = noise.spacing;
  result.noise_sigma = noise.sigma;
  // Floors for noise-free data: a 1e-3 spacing distance and a 1 degree angle are rounding-level there.
  result.distance = params.distance > 0.0 ? params.distance : std::max(3.0 * noise.sigma, 1e-3 * noise.spacing);
  result.angle = params.angle > 0.0 ? params.angle : std::max(3.0 * noise.normal_noise, std::numbers::pi / 180.0);
  result.seed_radius = params.seed_radius > 0.0 ? params.seed_radius : 3.0 * noise.spacing;
  result.min_region = params.min_region > 0 ? params.min_region : std::max<std::size_t>(100, n / 2000);
  result.seconds_features = seconds_since(start);

  const auto growth_start = Clock::now();
  std::vector<std::uint32_t> seeds(n);
  std::iota(seeds.begin(), seeds.end(), 0u);
  const std::span<const float> variation = result.surface_variation;
  tbb::parallel_sort(seeds.begin(), seeds.end(), [&](std::uint32_t a, std::uint32_t b) {
    return variation[a] < variation[b] || (variation[a] == variation[b] && a < b);
  });

  std::vector<float> gap(n, 0.0f);            // per point, |distance| to its region's surface
  const double target = 1.2 * result.noise_sigma;
  FitParams fit_params = region_fit(target);
  const bool spline_allowed = std::find(params.kinds.begin(), params.kinds.end(), SurfaceKind::Spline) != params.kinds.end();
  std::vector<std::uint8_t> dropped(n, 0);  // points of dropped attempts: available, but never seeds
  Grower grower(positions, result.normals, rows, width, result.region, result.distance, result.angle);
  Grower::Grown grown, trial;
  std::vector<Eigen::Vector3d> sample_points, sample_normals;
  for (const std::uint32_t seed : seeds) {
    if (result.region[seed] >= 0 || dropped[seed] || !positions[seed].allFinite()) continue;
    ++result.seeds_tried;
    const std::vector<std::uint32_t> seed_points = grower.seed_region(seed, result.seed_radius);
    const auto drop = [&](std::span<const std::uint32_t> points) {
      for (const std::uint32_t i : points) dropped[i] = 1;
    };
    if (seed_points.size() < 6) {
      drop(seed_points);
      continue;
    }
    std::vector<Eigen::Vector3d> seed_xyz;
    for (const std::uint32_t i : seed_points) seed_xyz.push_back(at(positions, i));
    const FitResult initial = fit_surface(SurfaceKind::Plane, seed_xyz);
    if (!initial.ok) {
      drop(seed_points);
      continue;
    }
    Surface surface = initial.surface;
    grower.grow(surface, seed_points, true, grown);
    // Edge bands and corners: the seed's plane holds no more than the seed region there, and refits
    // would not make a region of it; dropping them at once keeps the many late seeds cheap. A plane
    // that grew on a small curved feature (G1 stops it within a few spacings) gets its refits. A
    // seed region on a surface curved across it (a fillet a few seed radii wide) is steeper than G1
    // allows at its rim: the simplest primitive of the seed region gets one growth before the drop.
    const auto stalled = [&] {
      return 2 * grown.members.size() < result.min_region && 2 * grown.members.size() < 3 * seed_points.size();
    };
    if (stalled()) {
      const FitResult curved = fit_simplest(seed_xyz, {}, k_seed_kinds, 0.0, fit_params, nullptr, target);
      if (curved.ok && curved.surface.kind() != SurfaceKind::Plane) {
        surface = curved.surface;
        grower.grow(surface, seed_points, false, grown);
      }
    }
    if (stalled()) {
      drop(grown.members);
      continue;
    }
    int iterations = 1;
    const auto grew = [&](std::size_t now, std::size_t was) {
      return static_cast<double>(now) > (1.0 + params.growth_stop) * static_cast<double>(was);
    };
    bool growing = grew(grown.members.size(), seed_points.size());
    while (growing && iterations < params.max_iterations) {
      const std::size_t before = grown.members.size();
      fit_sample(positions, result.normals, grown, surface, params.fit_sample, sample_points, sample_normals);
      growing = false;
      // A freeform region stays freeform as it grows (no primitive held its part of it), and its
      // surface is refitted from where it is: far fewer parameter corrections than from a plane.
      // When its spans no longer hold it within the target, a spline chooses them again.
      // A span shorter than k_min_span_spacings could bend around an edge within eps0 (a 20 degree
      // crease needs about 4 spacings): the spans a region may have follow its size.
      constexpr double k_min_span_spacings = 40.0;
      fit_params.spline_max_spans = std::clamp(
          static_cast<int>(2.0 * surface_frame(sample_points).scale / (k_min_span_spacings * result.spacing)), 1, 8);
      FitResult fit;
      if (is_freeform(surface.kind())) {
        fit = refine_surface(surface, sample_points, fit_params);
        if ((!fit.ok || fit.inlier_rms > target) && spline_allowed)
          fit = fit_surface(SurfaceKind::Spline, sample_points, sample_normals, fit_params);
      } else {
        fit = fit_simplest(sample_points, sample_normals, params.kinds, 0.0, fit_params, nullptr, target);
      }
      if (fit.ok) {
        grower.grow(fit.surface, seed_points, false, trial);
        ++iterations;
        if (trial.members.size() >= before) {  // a refit that loses ground is not kept
          surface = fit.surface;
          std::swap(grown, trial);
          growing = grew(grown.members.size(), before);
        }
      }
      // A region that stopped may be a strip of a more complex kind that the simpler one fits as
      // well where it has points (a plane along a cylinder of small radius): the more complex kinds
      // are tried, and the first that grows the region is kept.
      for (const SurfaceKind kind : params.kinds) {
        if (growing || iterations >= params.max_iterations) break;
        if (kind <= surface.kind()) continue;
        const FitResult promoted = fit_surface(kind, sample_points, sample_normals, fit_params);
        if (!promoted.ok) continue;
        grower.grow(promoted.surface, seed_points, false, trial);
        ++iterations;
        if (grew(trial.members.size(), grown.members.size())) {
          surface = promoted.surface;
          std::swap(grown, trial);
          growing = true;
        }
      }
    }
    if (grown.members.size() < result.min_region) {
      drop(grown.members);
      continue;
    }
    SegmentRegion region;
    region.surface = surface;
    region.seed = seed;
    region.iterations = iterations;
    const auto id = static_cast<std::int32_t>(result.regions.size());
    for (std::size_t m = 0; m < grown.members.size(); ++m) {
      result.region[grown.members[m]] = id;
      gap[grown.members[m]] = grown.distance[m];
    }
    result.regions.push_back(region);
  }

  result.merged = merge_fragments(positions, grower, result, gap);

  // Leftovers, then boundaries, in waves: each wave decides its points from the labels before it, so
  // the outcome does not depend on the order of the points. A leftover joins the touching region
  // whose surface is nearest, within absorb_factor x eps0 (G0 only: normals are unreliable exactly
  // there). Then a point that touches another region moves to it when that region's surface is
  // nearer than its own: growth took, first come, the points of a neighbouring surface within eps0
  // of its own near their common edge.
  constexpr int k_waves = 8;
  const double absorb_distance = params.absorb_factor * result.distance;
  std::vector<std::uint32_t> open;
  for (std::uint32_t i = 0; i < n; ++i)
    if (result.region[i] < 0 && positions[i].allFinite()) open.push_back(i);
  result.absorbed = settle(positions, grower, result.regions, absorb_distance, k_waves, open, result.region, gap);
  open.clear();
  for (std::uint32_t i = 0; i < n; ++i)
    if (const std::int32_t r = result.region[i]; r >= 0)
      for (const std::uint32_t j : grower.row(i))
        if (result.region[j] >= 0 && result.region[j] != r) {
          open.push_back(i);
          break;
        }
  result.moved = settle(positions, grower, result.regions, 0.0, k_waves, open, result.region, gap);

  std::vector<double> sum2(result.regions.size(), 0.0);
  for (std::uint32_t i = 0; i < n; ++i)
    if (const std::int32_t r = result.region[i]; r >= 0) {
      SegmentRegion& region = result.regions[r];
      ++region.points;
      sum2[r] += double(gap[i]) * gap[i];
      region.max_error = std::max(region.max_error, double(gap[i]));
    }
  for (std::size_t r = 0; r < result.regions.size(); ++r)
    result.regions[r].rms = std::sqrt(sum2[r] / static_cast<double>(std::max<std::size_t>(result.regions[r].points, 1)));
  result.unassigned = static_cast<std::size_t>(std::count(result.region.begin(), result.region.end(), -1));
  result.seconds_growth = seconds_since(growth_start);
  return result;
}

}  // namespace scanfit
