#include "scanfit/neighbors/grid_sample.h"

#include <cmath>

#include <tbb/parallel_sort.h>

#include "scanfit/core/parallel.h"
#include "scanfit/geometry/shape.h"
#include "core/huge_pages.h"

namespace scanfit {
namespace {

constexpr int k_axis_bits = 21;

std::vector<std::uint32_t> all_finite(std::span<const Eigen::Vector3f> positions) {
  std::vector<std::uint32_t> chosen;
  chosen.reserve(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i)
    if (positions[i].allFinite()) chosen.push_back(static_cast<std::uint32_t>(i));
  return chosen;
}

}  // namespace

std::vector<std::uint32_t> grid_sample(std::span<const Eigen::Vector3f> positions, double cell) {
  BoundingBox box;
  for (const Eigen::Vector3f& p : positions)
    if (p.allFinite()) box.extend(p.cast<double>());
  if (!(cell > 0.0) || box.empty()) return all_finite(positions);
  const Eigen::Vector3d cells = (box.extent() / cell).array().floor() + 1.0;
  if (!(cells.maxCoeff() < double(1 << k_axis_bits))) return all_finite(positions);

  // Sorting by (cell, distance to its centre, index) puts each cell's choice first.
  struct Entry {
    std::uint64_t cell;
    float distance;
    std::uint32_t index;
    bool operator<(const Entry& o) const {
      if (cell != o.cell) return cell < o.cell;
      if (distance != o.distance) return distance < o.distance;
      return index < o.index;
    }
  };
  constexpr std::uint64_t k_none = ~std::uint64_t{0};
  auto entries = detail::huge_page_vector(positions.size(), Entry{});
  parallel_for(positions.size(), [&](std::size_t i) {
    if (!positions[i].allFinite()) {
      entries[i] = {k_none, 0.0f, static_cast<std::uint32_t>(i)};
      return;
    }
    const Eigen::Vector3d t = (positions[i].cast<double>() - box.min) / cell;
    const Eigen::Vector3d c = t.array().floor().min(cells.array() - 1.0);
    std::uint64_t key = 0;
    for (int a = 0; a < 3; ++a) key = (key << k_axis_bits) | static_cast<std::uint64_t>(c[a]);
    const double d = (t - c - Eigen::Vector3d::Constant(0.5)).squaredNorm();
    entries[i] = {key, static_cast<float>(d), static_cast<std::uint32_t>(i)};
  });
  tbb::parallel_sort(entries.begin(), entries.end());

  std::vector<std::uint32_t> chosen;
  for (std::size_t i = 0; i < entries.size() && entries[i].cell != k_none; ++i)
    if (i == 0 || entries[i].cell != entries[i - 1].cell) chosen.push_back(entries[i].index);
  tbb::parallel_sort(chosen.begin(), chosen.end());
  return chosen;
}

}  // namespace scanfit
