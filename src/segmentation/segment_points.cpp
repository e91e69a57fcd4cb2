#include "scanfit/segmentation/segment_points.h"

#include <algorithm>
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

// Per point: PCA normal, surface variation and the growth rows, from one k-NN query. Queries run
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
          std::uint32_t* row = rows.data() + static_cast<std::size_t>(i) * width;
          std::fill(row, row + width, i);  // a short row repeats the point itself: a no-op neighbour
          normals[i] = Eigen::Vector3f::Zero();
          variation[i] = 1.0f;  // never an early seed
          if (!positions[i].allFinite()) continue;
          tree.knn(positions[i], k, found);
          const Eigen::Vector3d origin = at(positions, i);
          Eigen::Vector3d mean = Eigen::Vector3d::Zero();
          Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
          std::size_t t = 0;
          for (const Neighbor& f : found) {
            const Eigen::Vector3d d = at(positions, f.index) - origin;
            mean += d;
            scatter += d * d.transpose();
            if (f.index != i && t < width) row[t++] = f.index;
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
          normals[i] = eigen.eigenvectors().col(0).normalized().cast<float>();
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
  const std::size_t neighbours = std::max<std::size_t>(k, 20);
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
    std::vector<std::uint32_t> members;  // breadth-first order, the seed region first
    std::vector<Eigen::Vector2f> uv;     // foot parameters (start of the neighbours' projections)
    std::vector<float> distance;         // |distance| to the surface, model units
  };

  // The seed region and every unlabeled point connected to it through G0 and G1 compatible points.
  // Candidates of one breadth-first wave are tested in parallel and appended in wave order.
  void grow(const Surface& surface, std::span<const std::uint32_t> seed, Grown& out) {
    ++current_;
    out.members.assign(seed.begin(), seed.end());
    out.uv.resize(seed.size());
    out.distance.resize(seed.size());
    parallel_for(seed.size(), [&](std::size_t s) {
      stamp_[seed[s]] = current_;
      const Projection p = surface.project(at(positions_, seed[s]));
      out.uv[s] = p.parameters.cast<float>();
      out.distance[s] = static_cast<float>(std::abs(p.signed_distance));
    }, 64);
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
        const std::uint32_t j = candidates_[c];
        if (!positions_[j].allFinite()) return;
        const Projection p = surface.project(at(positions_, j), out.uv[from_[c]].cast<double>());
        const double d = std::abs(p.signed_distance);
        const bool g1 = std::abs(p.normal.dot(normals_[j].cast<double>())) >= cos_angle_;
        accepted_[c] = d < distance_ && g1;
        foot_[c] = p.parameters.cast<float>();
        gap_[c] = static_cast<float>(d);
      }, 128);
      for (std::size_t c = 0; c < candidates_.size(); ++c)
        if (accepted_[c]) {
          out.members.push_back(candidates_[c]);
          out.uv.push_back(foot_[c]);
          out.distance.push_back(gap_[c]);
        }
      begin = end;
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

}  // namespace

SegmentResult segment_points(std::span<const Eigen::Vector3f> positions, const SegmentParams& params) {
  if (params.k < 4 || params.growth_k < 1 || params.growth_k >= params.k)
    throw std::invalid_argument("segment_points: need k >= 4 and 1 <= growth_k < k");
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
  result.min_region = params.min_region > 0 ? params.min_region : std::max<std::size_t>(30, n / 2000);
  result.seconds_features = seconds_since(start);

  const auto growth_start = Clock::now();
  std::vector<std::uint32_t> seeds(n);
  std::iota(seeds.begin(), seeds.end(), 0u);
  const std::span<const float> variation = result.surface_variation;
  tbb::parallel_sort(seeds.begin(), seeds.end(), [&](std::uint32_t a, std::uint32_t b) {
    return variation[a] < variation[b] || (variation[a] == variation[b] && a < b);
  });

  std::vector<std::uint8_t> dropped(n, 0);  // points of dropped attempts: available, but never seeds
  Grower grower(positions, result.normals, rows, width, result.region, result.distance, result.angle);
  Grower::Grown grown, previous;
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
    grower.grow(surface, seed_points, grown);
    // Edge bands and corners: the seed's plane reaches few points there, and refits would not make
    // a region of them; dropping them at once keeps the many late seeds cheap.
    if (2 * grown.members.size() < result.min_region) {
      drop(grown.members);
      continue;
    }
    int iterations = 1;
    std::size_t before = seed_points.size();
    while (iterations < params.max_iterations &&
           static_cast<double>(grown.members.size()) > (1.0 + params.growth_stop) * static_cast<double>(before)) {
      before = grown.members.size();
      fit_sample(positions, result.normals, grown, surface, params.fit_sample, sample_points, sample_normals);
      std::vector<SurfaceKind> kinds;
      for (const SurfaceKind kind : params.kinds)
        if (kind >= surface.kind()) kinds.push_back(kind);
      const FitResult fit = fit_simplest(sample_points, sample_normals, kinds);
      if (!fit.ok) break;
      const Surface last = surface;
      surface = fit.surface;
      std::swap(previous, grown);
      grower.grow(surface, seed_points, grown);
      ++iterations;
      if (grown.members.size() < before) {  // the refit lost ground: keep the larger region
        std::swap(previous, grown);
        surface = last;
        break;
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
    double sum = 0.0;
    for (std::size_t m = 0; m < grown.members.size(); ++m) {
      result.region[grown.members[m]] = id;
      sum += double(grown.distance[m]) * grown.distance[m];
      region.max_error = std::max(region.max_error, double(grown.distance[m]));
    }
    region.points = grown.members.size();
    region.rms = sum;  // a sum of squares until absorption is done
    result.regions.push_back(region);
  }

  // Leftovers, in waves: each wave decides every unlabeled point from the labels before it, so the
  // outcome does not depend on the order of the points.
  constexpr int k_absorb_waves = 8;
  const double absorb_distance = params.absorb_factor * result.distance;
  std::vector<std::uint32_t> open;
  for (std::uint32_t i = 0; i < n; ++i)
    if (result.region[i] < 0 && positions[i].allFinite()) open.push_back(i);
  std::vector<std::int32_t> choice;
  std::vector<float> choice_distance;
  for (int wave = 0; wave < k_absorb_waves && !open.empty() && absorb_distance > 0.0; ++wave) {
    choice.assign(open.size(), -1);
    choice_distance.assign(open.size(), 0.0f);
    parallel_for(open.size(), [&](std::size_t o) {
      const std::uint32_t i = open[o];
      double best = absorb_distance;
      for (const std::uint32_t j : grower.row(i)) {
        const std::int32_t r = result.region[j];
        if (r < 0 || r == choice[o]) continue;
        const double d = result.regions[r].surface.distance(at(positions, i));
        if (d < best || (d == best && choice[o] >= 0 && r < choice[o])) best = d, choice[o] = r;
      }
      choice_distance[o] = static_cast<float>(best);
    }, 64);
    std::size_t kept = 0, joined = 0;
    for (std::size_t o = 0; o < open.size(); ++o) {
      if (choice[o] < 0) {
        open[kept++] = open[o];
        continue;
      }
      SegmentRegion& region = result.regions[choice[o]];
      result.region[open[o]] = choice[o];
      region.rms += double(choice_distance[o]) * choice_distance[o];
      region.max_error = std::max(region.max_error, double(choice_distance[o]));
      ++region.points;
      ++joined;
    }
    open.resize(kept);
    result.absorbed += joined;
    if (joined == 0) break;
  }
  for (SegmentRegion& region : result.regions) region.rms = std::sqrt(region.rms / static_cast<double>(region.points));
  result.unassigned = static_cast<std::size_t>(std::count(result.region.begin(), result.region.end(), -1));
  result.seconds_growth = seconds_since(growth_start);
  return result;
}

}  // namespace scanfit
