#include "scanfit/synthetic/score.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/neighbors/kdtree.h"

namespace scanfit {
namespace {

void check_mask(std::span<const std::uint8_t> mask, std::size_t n, const char* what) {
  if (!mask.empty() && mask.size() != n) throw InputError(std::string(what) + ": mask size differs from the points");
}

// RMS, max and mean of per-point values, summed in index order so that the result does not depend
// on how the values were computed in parallel.
DistanceStats summarize(const std::vector<double>& values, std::span<const std::uint8_t> mask) {
  DistanceStats stats;
  double sum = 0.0;
  double sum2 = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!mask.empty() && mask[i] == 0) continue;
    sum += values[i];
    sum2 += values[i] * values[i];
    stats.max = std::max(stats.max, values[i]);
    ++count;
  }
  if (count == 0) return stats;
  stats.mean = sum / static_cast<double>(count);
  stats.rms = std::sqrt(sum2 / static_cast<double>(count));
  return stats;
}

// Sizes of the groups of equal keys in a sorted sequence.
template <class Key>
std::vector<double> run_lengths(std::vector<Key>& keys) {
  std::sort(keys.begin(), keys.end());
  std::vector<double> lengths;
  for (std::size_t i = 0; i < keys.size();) {
    std::size_t j = i;
    while (j < keys.size() && keys[j] == keys[i]) ++j;
    lengths.push_back(static_cast<double>(j - i));
    i = j;
  }
  return lengths;
}

// Sum of C(n, 2) over the groups, in long double: for 4M points the terms reach 8e12 and their
// products in the index below 1e26, so rounding must not eat the difference of nearly equal terms.
long double pairs(const std::vector<double>& lengths) {
  long double total = 0.0L;
  for (const double n : lengths) total += static_cast<long double>(n) * (n - 1.0) / 2.0L;
  return total;
}

std::uint64_t pair_key(std::int32_t a, std::int32_t b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

}  // namespace

DistanceStats distance_to_truth(std::span<const Eigen::Vector3f> points, const Shape& truth,
                                std::span<const std::uint8_t> mask) {
  check_mask(mask, points.size(), "distance_to_truth");
  if (truth.size() == 0 || !truth.has_normals()) throw InputError("distance_to_truth: truth needs points and normals");
  const KdTree tree(truth.positions);
  std::vector<double> distances(points.size(), 0.0);
  parallel_for_chunks(points.size(), [&](std::size_t begin, std::size_t end) {
    std::vector<Neighbor> nearest;
    for (std::size_t i = begin; i < end; ++i) {
      if (!mask.empty() && mask[i] == 0) continue;
      tree.knn(points[i], 1, nearest);
      const std::uint32_t j = nearest.front().index;
      distances[i] = std::abs((points[i] - truth.positions[j]).cast<double>().dot(truth.normals[j].cast<double>().normalized()));
    }
  });
  return summarize(distances, mask);
}

DistanceStats normal_angle_error(std::span<const Eigen::Vector3f> normals, std::span<const Eigen::Vector3f> truth,
                                 bool unoriented, std::span<const std::uint8_t> mask) {
  if (normals.size() != truth.size()) throw InputError("normal_angle_error: normals and truth differ in size");
  check_mask(mask, normals.size(), "normal_angle_error");
  std::vector<double> angles(normals.size(), 0.0);
  parallel_for(normals.size(), [&](std::size_t i) {
    const Eigen::Vector3d a = normals[i].cast<double>();
    const Eigen::Vector3d b = truth[i].cast<double>();
    // atan2 of sine and cosine stays accurate for tiny angles, where acos of a dot product does not.
    const double angle = std::atan2(a.cross(b).norm(), a.dot(b));
    angles[i] = unoriented ? std::min(angle, std::numbers::pi - angle) : angle;
  });
  return summarize(angles, mask);
}

double adjusted_rand_index(std::span<const std::int32_t> a, std::span<const std::int32_t> b) {
  if (a.size() != b.size()) throw InputError("adjusted_rand_index: labelings differ in size");
  std::vector<std::int32_t> rows(a.begin(), a.end());
  std::vector<std::int32_t> columns(b.begin(), b.end());
  std::vector<std::uint64_t> cells(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) cells[i] = pair_key(a[i], b[i]);
  const long double index = pairs(run_lengths(cells));
  const long double row_pairs = pairs(run_lengths(rows));
  const long double column_pairs = pairs(run_lengths(columns));
  const long double n = static_cast<long double>(a.size());
  const long double all_pairs = n * (n - 1.0L) / 2.0L;
  if (all_pairs == 0.0L) return 1.0;
  const long double expected = row_pairs * column_pairs / all_pairs;
  const long double maximum = (row_pairs + column_pairs) / 2.0L;
  // Equal maximum and expectation means both partitions are trivial the same way (one cluster,
  // or all singletons): identical, so 1 as in the usual convention.
  if (maximum == expected) return 1.0;
  return static_cast<double>((index - expected) / (maximum - expected));
}

double purity(std::span<const std::int32_t> regions, std::span<const std::int32_t> labels) {
  if (regions.size() != labels.size()) throw InputError("purity: regions and labels differ in size");
  std::vector<std::uint64_t> cells;
  cells.reserve(regions.size());
  for (std::size_t i = 0; i < regions.size(); ++i)
    if (regions[i] != -1) cells.push_back(pair_key(regions[i], labels[i]));
  if (cells.empty()) return 0.0;
  std::sort(cells.begin(), cells.end());
  // Cells are sorted by region first: each region's runs are adjacent; keep the longest.
  std::size_t majority_total = 0;
  for (std::size_t i = 0; i < cells.size();) {
    const std::uint64_t region = cells[i] >> 32;
    std::size_t best = 0;
    while (i < cells.size() && cells[i] >> 32 == region) {
      std::size_t j = i;
      while (j < cells.size() && cells[j] == cells[i]) ++j;
      best = std::max(best, j - i);
      i = j;
    }
    majority_total += best;
  }
  return static_cast<double>(majority_total) / static_cast<double>(cells.size());
}

}  // namespace scanfit
