#include "scanfit/segmentation/segment_points.h"

#include "growth.h"

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>

#include <Eigen/Eigenvalues>
#include <tbb/parallel_sort.h>

#include "scanfit/analysis/percentile.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/fitting/height_field.h"
#include "scanfit/fitting/primitive_fit.h"
#include "scanfit/neighbors/kdtree.h"
#include "scanfit/neighbors/normals.h"
#include "scanfit/neighbors/scan_context.h"

namespace scanfit {
namespace {

using Clock = std::chrono::steady_clock;

// A region's noise may rise to 4 sigma: the table of the PCL stereo scene shows 3.3 (plane RMS
// 0.75 mm at sigma 0.23 mm), and a higher bound would let a poor fit widen eps0 over real shape.
constexpr double k_region_noise_ceiling = 4.0;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

Eigen::Vector3d at(std::span<const Eigen::Vector3f> positions, std::uint32_t i) { return positions[i].cast<double>(); }

// The direction of (x, y) as a fraction of a turn, 0 to 1, measured along the diamond |x| + |y| = 1
// rather than the circle: monotonic in the angle, exact at multiples of 45 degrees (so 8 sectors are
// the 8 octants), and far cheaper than atan2 in the hot loop. A zero vector is at 0.
double turn(double x, double y) {
  const double l1 = std::abs(x) + std::abs(y);
  if (!(l1 > 0.0)) return 0.0;
  const double quarter = y >= 0.0 ? (x >= 0.0 ? y / l1 : 1.0 - x / l1) : (x < 0.0 ? 2.0 - y / l1 : 3.0 + x / l1);
  return std::min(quarter * 0.25, std::nextafter(1.0, 0.0));
}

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
    const double at_turn = turn(d.dot(u), d.dot(v));
    const std::size_t sector = std::min(width - 1, static_cast<std::size_t>(at_turn * static_cast<double>(width)));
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

// A region of this many points is a surface at any scan size: n / 2000 of a 10M-point multi-part
// scan was 5,000, and the countersinks (4,470 points each) vanished there.
constexpr std::size_t k_min_region_cap = 1000;

// The seed order's key of a surface variation: its float's top 16 bits (a bfloat16: monotonic for
// non-negative values, 0.4% apart), 2 bytes a point where the features' memory peaks.
std::uint16_t variation_key(float variation) {
  return static_cast<std::uint16_t>(std::bit_cast<std::uint32_t>(variation) >> 16);
}

// The surface variation above which a point cannot seed a region: a neighbourhood twice as thick
// about its plane as the median point's, whose thickness is the noise's where most of the scan is a
// surface (k = 16 neighbours estimate the thickness within about 30%, so a surface's own points
// stay below), or a cylinder 3 spacings in radius on clean data. Foliage and other volume scatter
// (0.12 and up, as a plane whose noise is 0.6 spacings) lies above it: tried as seeds, its points
// took 29 of the 32 s of the building scan's growth (45k attempts for 35 regions).
float seed_variation_cutoff(float median) { return std::max(0.03f, 4.0f * median / (1.0f + 3.0f * median)); }

float variation_of_key(std::uint16_t key) { return std::bit_cast<float>(std::uint32_t{key} << 16); }

// Per point: PCA normal, surface variation and the growth row, from one k-NN query. Queries run
// in the tree's Morton order, so consecutive queries touch the same nodes.
void point_features(std::span<const Eigen::Vector3f> positions, const KdTree& tree, std::size_t k,
                    growth::PackedRows& rows, std::vector<std::uint32_t>& normals,
                    std::vector<std::uint16_t>& variation) {
  const std::span<const std::uint32_t> order = tree.order();
  parallel_for_chunks(
      positions.size(),
      [&](std::size_t begin, std::size_t end) {
        std::vector<Neighbor> found;
        std::vector<std::uint32_t> row(rows.width());
        for (std::size_t r = begin; r < end; ++r) {
          const std::uint32_t i = order[r];
          std::fill(row.begin(), row.end(), i);  // a short row repeats the point itself: a no-op neighbour
          normals[i] = pack_normal(Eigen::Vector3f::Zero());
          variation[i] = variation_key(1.0f);  // never an early seed
          if (!positions[i].allFinite()) {
            rows.set(i, row);
            continue;
          }
          tree.knn(positions[i], k, found);
          if (const NeighborhoodPca pca = neighborhood_pca(positions, i, found); pca.valid) {
            variation[i] = variation_key(static_cast<float>(pca.variation));
            normals[i] = pack_normal(pca.normal.cast<float>());
            balanced_row(positions, i, pca.normal, found, row);
          }
          rows.set(i, row);
        }
      },
      64);
}

}  // namespace

SegmentResult segment_points(ScanContext& context, const SegmentParams& params) {
  if (params.k < 4 || params.k > 64 || params.growth_k < 1 || params.growth_k >= params.k || params.growth_k > 16)
    throw InputError("segment_points: need 4 <= k <= 64 and 1 <= growth_k < k, growth_k <= 16");
  if (params.kinds.empty() || params.fit_sample < 64 || params.max_iterations < 1 || params.distance < 0.0 ||
      params.angle < 0.0 || params.seed_radius < 0.0)
    throw InputError("segment_points: kinds, fit_sample >= 64, max_iterations >= 1, non-negative thresholds");
  const auto start = Clock::now();
  const std::span<const Eigen::Vector3f> positions = context.positions();
  const std::size_t n = positions.size();
  SegmentResult result;
  if (n < params.k) {
    result.region.assign(n, -1);
    result.unassigned = n;
    return result;
  }
  // Compact per-point storage (packed rows and normals, the variation gone once the seeds are
  // sorted): about 70 bytes a point at the peaks, the positions included.
  growth::PackedRows rows(n, params.growth_k);
  std::vector<std::uint32_t> normals(n);
  const growth::Normals normal_field(std::span<const std::uint32_t>{normals});
  std::vector<std::uint32_t> seeds;
  NoiseEstimate noise;
  double spacing = 0.0;
  {
    std::vector<std::uint16_t> variation(n);
    point_features(positions, context.kd_tree(), params.k, rows, normals, variation);
    noise = context.noise();
    spacing = context.spacing();
    context.done_with_kd_tree();
    seeds.resize(n);
    std::iota(seeds.begin(), seeds.end(), 0u);
    tbb::parallel_sort(seeds.begin(), seeds.end(), [&](std::uint32_t a, std::uint32_t b) {
      return variation[a] < variation[b] || (variation[a] == variation[b] && a < b);
    });
    const std::uint16_t cutoff = variation_key(seed_variation_cutoff(variation_of_key(variation[seeds[n / 2]])));
    const auto above = [&](std::uint16_t key, std::uint32_t i) { return key < variation[i]; };
    seeds.erase(std::upper_bound(seeds.begin(), seeds.end(), cutoff, above), seeds.end());
  }
  result.spacing = spacing;
  result.noise_sigma = noise.sigma;
  // Floors for noise-free data: a 1e-3 spacing distance and a 1 degree angle are rounding-level there.
  result.distance = params.distance > 0.0 ? params.distance : std::max(3.0 * noise.sigma, 1e-3 * spacing);
  result.angle = params.angle > 0.0 ? params.angle : std::max(3.0 * noise.normal_noise, std::numbers::pi / 180.0);
  result.seed_radius = params.seed_radius > 0.0 ? params.seed_radius : 3.0 * spacing;
  result.min_region = params.min_region > 0 ? params.min_region : std::clamp<std::size_t>(n / 2000, 100, k_min_region_cap);
  result.seconds_features = seconds_since(start);

  const auto growth_start = Clock::now();
  result.region.assign(n, -1);  // after the tree: the features' peak is the tree's
  std::vector<float> gap(n, 0.0f);
  growth::Output out{.region = result.region, .gap = gap, .foot = {}};
  growth::Params growth_params{.distance = result.distance,
                               .angle = result.angle,
                               .sigma = result.noise_sigma,
                               .spacing = result.spacing,
                               .seed_radius = result.seed_radius,
                               .min_region = result.min_region,
                               .fit_sample = params.fit_sample,
                               .max_iterations = params.max_iterations,
                               .growth_stop = params.growth_stop,
                               .absorb_factor = params.absorb_factor,
                               // A tolerance the user gave is a bound; sigma estimated from
                               // neighbourhoods may be less than the noise a region sees.
                               .noise_ceiling = params.distance > 0.0 ? 1.0 : k_region_noise_ceiling,
                               .kinds = params.kinds};
  // The features take about a tenth of the time on clean scans, far less on noisy ones.
  if (params.progress) {
    params.progress(0.1);
    growth_params.progress = [&](double f) { params.progress(0.1 + 0.9 * f); };
  }
  growth::grow_regions(positions, normal_field, growth::Adjacency(rows), {}, seeds, growth_params, out);
  result.regions = std::move(out.regions);
  result.seeds_tried = out.seeds_tried;
  result.merged = out.merged;
  result.absorbed = out.absorbed;
  result.moved = out.moved;
  result.unassigned = growth::region_statistics(result.region, gap, result.regions);
  result.seconds_growth = seconds_since(growth_start);
  return result;
}

}  // namespace scanfit
