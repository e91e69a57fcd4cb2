#include "scanfit/neighbors/graph.h"

#include <algorithm>
#include <atomic>
#include <limits>
#include <memory>
#include <string>

#include <tbb/parallel_sort.h>

#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/neighbors/kdtree.h"
#include "core/huge_pages.h"

namespace scanfit {
namespace {

// Builds CSR rows from directed pairs without materialising a pair list: `emit(item, add)` calls
// add(source, target) for the pairs of one item, for items 0..item_count-1 in parallel, twice: once
// to count and once to fill. Rows are then sorted and deduplicated, so neither the order in which
// threads fill them nor repeated pairs show in the result.
template <class Emit>
NeighborGraph build_csr(std::size_t vertex_count, std::size_t item_count, Emit&& emit) {
  std::vector<std::uint32_t> offsets(vertex_count + 1, 0);
  // Counts are 64-bit while counting: a graph whose pairs 32-bit offsets cannot hold is refused,
  // rather than wrapped into writes past the targets.
  {
    std::vector<std::uint64_t> counts(vertex_count + 1, 0);
    parallel_for(item_count, [&](std::size_t item) {
      emit(item, [&](std::uint32_t source, std::uint32_t) {
        std::atomic_ref<std::uint64_t>(counts[source + 1]).fetch_add(1, std::memory_order_relaxed);
      });
    });
    std::uint64_t total = 0;
    for (std::size_t v = 0; v < vertex_count; ++v) {
      total += counts[v + 1];
      if (total > std::numeric_limits<std::uint32_t>::max())
        throw InputError("neighbourhood graph too large: more than 2^32 vertex pairs");
      offsets[v + 1] = static_cast<std::uint32_t>(total);
    }
  }
  std::vector<std::uint32_t> targets(offsets.back());
  {
    std::vector<std::uint32_t> cursor(offsets.begin(), offsets.end() - 1);
    parallel_for(item_count, [&](std::size_t item) {
      emit(item, [&](std::uint32_t source, std::uint32_t target) {
        targets[std::atomic_ref<std::uint32_t>(cursor[source]).fetch_add(1, std::memory_order_relaxed)] = target;
      });
    });
  }

  std::vector<std::uint32_t> row_size(vertex_count);
  parallel_for(vertex_count, [&](std::size_t v) {
    auto begin = targets.begin() + offsets[v];
    auto end = targets.begin() + offsets[v + 1];
    std::sort(begin, end);
    row_size[v] = static_cast<std::uint32_t>(std::unique(begin, end) - begin);
  });
  // Compacting in place is safe front to back: a row never moves to the right.
  std::uint32_t write = 0;
  for (std::size_t v = 0; v < vertex_count; ++v) {
    const std::uint32_t read = offsets[v];
    std::copy_n(targets.begin() + read, row_size[v], targets.begin() + write);
    offsets[v] = write;
    write += row_size[v];
  }
  offsets[vertex_count] = write;
  targets.resize(write);
  targets.shrink_to_fit();
  return NeighborGraph(std::move(offsets), std::move(targets));
}

}  // namespace

NeighborGraph::NeighborGraph(std::vector<std::uint32_t> offsets, std::vector<std::uint32_t> targets)
    : offsets_(std::move(offsets)), targets_(std::move(targets)) {}

NeighborGraph mesh_graph(std::span<const Triangle> triangles, std::size_t vertex_count) {
  for (std::size_t f = 0; f < triangles.size(); ++f) {
    for (std::uint32_t v : triangles[f]) {
      if (v >= vertex_count)
        throw TopologyError("triangle " + std::to_string(f) + " refers to vertex " + std::to_string(v) + " of " +
                            std::to_string(vertex_count));
    }
  }
  return build_csr(vertex_count, triangles.size(), [&](std::size_t f, auto&& add) {
    const Triangle& t = triangles[f];
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t a = t[c];
      const std::uint32_t b = t[(c + 1) % 3];
      if (a == b) continue;
      add(a, b);
      add(b, a);
    }
  });
}

namespace {

// The symmetric graph of per-point rows `own` (row v at v * k, its first own_size[v] entries
// sorted, distinct, without v). Row v of the graph is v's own row merged with the points that
// have v in theirs but are not in v's. Those reverse-only pairs are few on a surface (about 4% of
// the k-NN pairs on scans), so they are collected and sorted, and no row needs atomics.
NeighborGraph symmetric_graph(std::span<const std::uint32_t> own, std::span<const std::uint32_t> own_size,
                              std::size_t k) {
  const std::size_t n = own_size.size();
  const auto own_row = [&](std::size_t v) {
    return std::span<const std::uint32_t>(own.data() + v * k, own_size[v]);
  };
  // Whether w's row lacks v: a scan of the whole short row without branches beats a binary search,
  // whose mispredicted compares made this the graph's slowest step. Each pair is tested once.
  const auto reverse_only = [&](std::size_t v, std::uint32_t w) {
    bool found = false;
    for (const std::uint32_t u : own_row(w)) found |= u == v;
    return !found;
  };
  std::vector<std::uint8_t> only_reverse = detail::huge_page_vector<std::uint8_t>(n * k, 0);
  std::vector<std::uint64_t> reverse_start = detail::huge_page_vector<std::uint64_t>(n + 1, 0);
  parallel_for(n, [&](std::size_t v) {
    const auto row = own_row(v);
    for (std::size_t j = 0; j < row.size(); ++j) reverse_start[v + 1] += only_reverse[v * k + j] = reverse_only(v, row[j]);
  });
  for (std::size_t v = 0; v < n; ++v) reverse_start[v + 1] += reverse_start[v];
  std::vector<std::pair<std::uint32_t, std::uint32_t>> reverse(reverse_start[n]);  // (target, source)
  parallel_for(n, [&](std::size_t v) {
    std::uint64_t slot = reverse_start[v];
    const auto row = own_row(v);
    for (std::size_t j = 0; j < row.size(); ++j)
      if (only_reverse[v * k + j]) reverse[slot++] = {row[j], static_cast<std::uint32_t>(v)};
  });
  tbb::parallel_sort(reverse.begin(), reverse.end());

  std::vector<std::uint32_t> offsets = detail::huge_page_vector<std::uint32_t>(n + 1, 0);
  std::vector<std::size_t> reverse_begin = detail::huge_page_vector<std::size_t>(n + 1, reverse.size());
  {
    std::uint64_t total = 0;
    std::size_t r = 0;
    for (std::size_t v = 0; v < n; ++v) {
      reverse_begin[v] = r;
      while (r < reverse.size() && reverse[r].first == v) ++r;
      total += own_size[v] + (r - reverse_begin[v]);
      if (total > std::numeric_limits<std::uint32_t>::max())
        throw InputError("neighbourhood graph too large: more than 2^32 vertex pairs");
      offsets[v + 1] = static_cast<std::uint32_t>(total);
    }
  }
  std::vector<std::uint32_t> targets = detail::huge_page_vector<std::uint32_t>(offsets[n], 0);
  parallel_for(n, [&](std::size_t v) {
    // Both sorted and disjoint: a merge keeps the row sorted without repeats.
    const auto row = own_row(v);
    auto out = targets.begin() + offsets[v];
    std::size_t a = 0, r = reverse_begin[v];
    const std::size_t reverse_end = reverse_begin[v + 1];
    while (a < row.size() || r < reverse_end)
      *out++ = r == reverse_end || (a < row.size() && row[a] < reverse[r].second) ? row[a++] : reverse[r++].second;
  });
  return NeighborGraph(std::move(offsets), std::move(targets));
}

}  // namespace

NeighborGraph knn_graph(const KdTree& tree, std::size_t k) {
  // knn_all's rows are distinct and without the point itself: sorted in place, they are the own rows.
  std::vector<std::uint32_t> rows = tree.knn_all(k);
  const std::size_t n = tree.size();
  k = n == 0 ? 0 : rows.size() / n;
  parallel_for(n, [&](std::size_t v) { std::sort(rows.begin() + std::ptrdiff_t(v * k), rows.begin() + std::ptrdiff_t((v + 1) * k)); });
  return symmetric_graph(rows, std::vector<std::uint32_t>(n, static_cast<std::uint32_t>(k)), k);
}

NeighborGraph symmetric_knn_graph(std::span<const std::uint32_t> rows, std::size_t width, std::size_t k) {
  const std::size_t n = width == 0 ? 0 : rows.size() / width;
  k = std::min(k, width);
  std::vector<std::uint32_t> own(n * k);
  std::vector<std::uint32_t> own_size(n);
  parallel_for(n, [&](std::size_t v) {
    const auto begin = own.begin() + std::ptrdiff_t(v * k);
    const auto end = std::remove(std::copy_n(rows.begin() + std::ptrdiff_t(v * width), k, begin), begin + std::ptrdiff_t(k),
                                 static_cast<std::uint32_t>(v));
    std::sort(begin, end);
    own_size[v] = static_cast<std::uint32_t>(std::unique(begin, end) - begin);
  });
  return symmetric_graph(own, own_size, k);
}

namespace {

// A mesh's graph; `tree` (of its positions) may be null: it is built only if some vertex is isolated.
NeighborGraph mesh_neighbor_graph(const Shape& shape, const KdTree* tree, std::size_t cloud_k) {
  NeighborGraph graph = mesh_graph(shape.triangles, shape.size());
  // Isolated vertices (in no triangle) would be invisible to every algorithm; give them spatial
  // neighbours so a mesh with stray points still behaves like the cloud it also is.
  std::vector<std::uint32_t> isolated;
  for (std::uint32_t v = 0; v < graph.size(); ++v)
    if (graph.neighbors(v).empty()) isolated.push_back(v);
  if (isolated.empty()) return graph;

  std::unique_ptr<KdTree> own_tree;
  if (!tree) tree = (own_tree = std::make_unique<KdTree>(shape.positions)).get();

  std::vector<std::vector<Neighbor>> nearest(isolated.size());
  for (std::size_t i = 0; i < isolated.size(); ++i) tree->knn(shape.positions[isolated[i]], cloud_k + 1, nearest[i]);
  // Items: every vertex with its mesh neighbours, then every isolated vertex with its nearest.
  return build_csr(shape.size(), graph.size() + isolated.size(), [&](std::size_t item, auto&& add) {
    if (item < graph.size()) {
      const auto v = static_cast<std::uint32_t>(item);
      for (std::uint32_t w : graph.neighbors(v)) add(v, w);
      return;
    }
    const std::size_t i = item - graph.size();
    for (const Neighbor& n : nearest[i]) {
      if (n.index == isolated[i]) continue;
      add(isolated[i], n.index);
      add(n.index, isolated[i]);
    }
  });
}

}  // namespace

NeighborGraph neighbor_graph(const Shape& shape, std::size_t cloud_k) {
  return shape.is_mesh() ? mesh_neighbor_graph(shape, nullptr, cloud_k) : knn_graph(KdTree(shape.positions), cloud_k);
}

NeighborGraph neighbor_graph(const Shape& shape, const KdTree& tree, std::size_t cloud_k) {
  return shape.is_mesh() ? mesh_neighbor_graph(shape, &tree, cloud_k) : knn_graph(tree, cloud_k);
}

}  // namespace scanfit
