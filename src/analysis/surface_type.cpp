#include "scanfit/analysis/surface_type.h"

#include <algorithm>
#include <cmath>

#include "scanfit/core/parallel.h"
#include "scanfit/neighbors/graph.h"
#include "core/huge_pages.h"

namespace scanfit {
namespace {

// Filter passes: `reduce` gets the values of the vertex and its same-group valid neighbours, for
// each channel in turn; the neighbours are chosen once per vertex for all channels.
template <class Reduce>
std::vector<std::vector<float>> filter(const NeighborGraph& graph, std::span<const std::span<const float>> channels,
                                       int passes, std::span<const std::uint8_t> group,
                                       std::span<const std::uint8_t> valid, Reduce reduce) {
  std::vector<std::vector<float>> current, next;
  for (std::span<const float> values : channels) {
    current.push_back(detail::huge_page_vector(values.size(), 0.0f));
    std::ranges::copy(values, current.back().begin());
    next.push_back(detail::huge_page_vector(values.size(), 0.0f));
  }
  const std::size_t n = channels.empty() ? 0 : channels[0].size();
  for (int pass = 0; pass < passes; ++pass) {
    parallel_for_chunks(n, [&](std::size_t begin, std::size_t end) {
      std::vector<std::uint32_t> members;
      std::vector<float> window;
      for (std::size_t i = begin; i < end; ++i) {
        if (!valid.empty() && !valid[i]) {
          for (std::size_t c = 0; c < current.size(); ++c) next[c][i] = current[c][i];
          continue;
        }
        members.assign(1, std::uint32_t(i));
        for (std::uint32_t j : graph.neighbors(std::uint32_t(i)))
          if ((valid.empty() || valid[j]) && (group.empty() || group[j] == group[i])) members.push_back(j);
        for (std::size_t c = 0; c < current.size(); ++c) {
          window.clear();
          for (std::uint32_t j : members) window.push_back(current[c][j]);
          next[c][i] = reduce(window);
        }
      }
    });
    current.swap(next);
  }
  return current;
}

}  // namespace

std::vector<std::vector<float>> median_filter(const NeighborGraph& graph, std::span<const std::span<const float>> channels,
                                              int passes, std::span<const std::uint8_t> group,
                                              std::span<const std::uint8_t> valid) {
  return filter(graph, channels, passes, group, valid, [](std::vector<float>& window) {
    // The lower median for an even count: a value of the window, never an average of two.
    const std::size_t middle = (window.size() - 1) / 2;
    // A vertex and its dozen neighbours: the value whose stable rank (smaller values, and equal
    // ones before it) is the middle is the one a stable sort puts there. Counting ranks has no
    // data-dependent branches in its inner loops, 4 times faster than the insertion sort that
    // still serves windows with a NaN (unordered: ranks do not say where a sort leaves it).
    constexpr std::size_t k_small_window = 24;
    const std::size_t m = window.size();
    if (m <= k_small_window) {
      if (std::ranges::none_of(window, [](float v) { return std::isnan(v); }))
        for (std::size_t i = 0;; ++i) {  // the ranks are 0 .. m-1: one of them is the middle
          const float value = window[i];
          std::size_t rank = 0;
          for (std::size_t j = 0; j < i; ++j) rank += window[j] <= value;
          for (std::size_t j = i + 1; j < m; ++j) rank += window[j] < value;
          if (rank == middle) return value;
        }
      for (std::size_t a = 1; a < m; ++a) {
        const float value = window[a];
        std::size_t b = a;
        for (; b > 0 && window[b - 1] > value; --b) window[b] = window[b - 1];
        window[b] = value;
      }
      return window[middle];
    }
    std::nth_element(window.begin(), window.begin() + static_cast<std::ptrdiff_t>(middle), window.end());
    return window[middle];
  });
}

std::vector<std::vector<float>> mean_filter(const NeighborGraph& graph, std::span<const std::span<const float>> channels,
                                            int passes, std::span<const std::uint8_t> group,
                                            std::span<const std::uint8_t> valid) {
  return filter(graph, channels, passes, group, valid, [](const std::vector<float>& window) {
    double sum = 0.0;
    for (float v : window) sum += v;
    return static_cast<float>(sum / double(window.size()));
  });
}

SurfaceType surface_type(double mean, double gaussian, double zero) {
  const double root = std::sqrt(std::max(0.0, mean * mean - gaussian));
  const double smaller = std::abs(mean) - root;  // |k| of the principal curvature nearer zero
  const int h = std::abs(mean) <= zero ? 0 : (mean < 0 ? -1 : 1);
  const int k = smaller <= zero && smaller >= -zero ? 0 : (gaussian > 0 ? 1 : -1);
  if (h < 0) return k > 0 ? SurfaceType::peak : k == 0 ? SurfaceType::ridge : SurfaceType::saddle_ridge;
  if (h > 0) return k > 0 ? SurfaceType::pit : k == 0 ? SurfaceType::valley : SurfaceType::saddle_valley;
  return k < 0 ? SurfaceType::minimal : SurfaceType::flat;
}

}  // namespace scanfit
