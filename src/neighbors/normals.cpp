#include "scanfit/neighbors/normals.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <tbb/parallel_sort.h>

#include "scanfit/core/parallel.h"
#include "scanfit/neighbors/graph.h"
#include "scanfit/neighbors/kdtree.h"
#include "core/huge_pages.h"

namespace scanfit {

std::vector<Eigen::Vector3f> angle_weighted_normals(std::span<const Eigen::Vector3f> positions,
                                                    std::span<const Triangle> triangles) {
  // The vertices in blocks, each block in parallel over all the faces for its own corners: each
  // vertex still sums its corners in face order, as one pass over the faces would, whatever the
  // threads. A fixed block count, so that neither depends on them.
  constexpr std::size_t k_blocks = 8;
  const std::size_t block = (positions.size() + k_blocks - 1) / k_blocks;
  std::vector<Eigen::Vector3d> sum(positions.size(), Eigen::Vector3d::Zero());
  parallel_for(
      k_blocks,
      [&](std::size_t k) {
        const std::size_t low = std::min(positions.size(), k * block);
        const std::size_t high = std::min(positions.size(), (k + 1) * block);
        const auto mine = [&](std::uint32_t v) { return v >= low && v < high; };
        for (const Triangle& t : triangles) {
          if (!mine(t[0]) && !mine(t[1]) && !mine(t[2])) continue;
          const Eigen::Vector3d p[3] = {positions[t[0]].cast<double>(), positions[t[1]].cast<double>(),
                                        positions[t[2]].cast<double>()};
          const Eigen::Vector3d face = (p[1] - p[0]).cross(p[2] - p[0]);
          const double area2 = face.norm();
          if (!(area2 > 0.0)) continue;
          const Eigen::Vector3d unit = face / area2;
          for (int c = 0; c < 3; ++c) {
            if (!mine(t[c])) continue;
            const Eigen::Vector3d a = p[(c + 1) % 3] - p[c];
            const Eigen::Vector3d b = p[(c + 2) % 3] - p[c];
            // atan2 of |a x b| and a.b is accurate for thin corners, unlike acos of the cosine.
            const double angle = std::atan2(a.cross(b).norm(), a.dot(b));
            sum[t[c]] += angle * unit;
          }
        }
      },
      1);
  std::vector<Eigen::Vector3f> normals(positions.size(), Eigen::Vector3f::Zero());
  parallel_for(positions.size(), [&](std::size_t v) {
    const double length = sum[v].norm();
    if (length > 0.0) normals[v] = (sum[v] / length).cast<float>();
  });
  return normals;
}

namespace {

// Unit normal of point i and its neighbours by PCA: the eigenvector of the smallest eigenvalue of
// their covariance, centred on their mean in double (float covariances lose the smallest
// eigenvalue on scans far from the origin). Zero when the points coincide.
Eigen::Vector3f pca_normal(std::span<const Eigen::Vector3f> positions, std::uint32_t i,
                           std::span<const std::uint32_t> neighbors) {
  if (neighbors.size() < 2) return Eigen::Vector3f::Zero();
  Eigen::Vector3d mean = positions[i].cast<double>();
  for (std::uint32_t j : neighbors) mean += positions[j].cast<double>();
  mean /= static_cast<double>(neighbors.size() + 1);
  Eigen::Vector3d d = positions[i].cast<double>() - mean;
  Eigen::Matrix3d covariance = d * d.transpose();
  for (std::uint32_t j : neighbors) {
    d = positions[j].cast<double>() - mean;
    covariance += d * d.transpose();
  }
  if (!(covariance.trace() > 0.0)) return Eigen::Vector3f::Zero();
  // The closed form is several times faster than the iterative solver, and accurate in double for
  // the smallest eigenvector when it is well separated, as on a surface; scale first, as it asks.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(covariance / covariance.trace());
  return solver.eigenvectors().col(0).normalized().cast<float>();
}

}  // namespace

NeighborhoodPca neighborhood_pca(std::span<const Eigen::Vector3f> positions, std::uint32_t i,
                                 std::span<const Neighbor> found) {
  // Relative to the point itself: scans far from the origin keep their small eigenvalues.
  const Eigen::Vector3d origin = positions[i].cast<double>();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Neighbor& f : found) {
    const Eigen::Vector3d d = positions[f.index].cast<double>() - origin;
    mean += d;
    scatter += d * d.transpose();
  }
  NeighborhoodPca pca;
  if (found.empty()) return pca;
  const double m = static_cast<double>(found.size());
  mean /= m;
  const Eigen::Matrix3d covariance = scatter / m - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen;
  eigen.computeDirect(covariance);
  const Eigen::Vector3d lambda = eigen.eigenvalues().cwiseMax(0.0);
  const double total = lambda.sum();
  if (!(total > 0.0)) return pca;
  pca.variation = lambda[0] / total;
  pca.normal = eigen.eigenvectors().col(0).normalized();
  pca.valid = true;
  return pca;
}

bool consistently_wound(std::span<const Triangle> triangles) {
  // Consistent winding: no directed edge a -> b is traversed twice.
  std::vector<std::uint64_t> edges(3 * triangles.size());
  parallel_for(triangles.size(), [&](std::size_t f) {
    for (int c = 0; c < 3; ++c) edges[3 * f + c] = std::uint64_t{triangles[f][c]} << 32 | triangles[f][(c + 1) % 3];
  });
  tbb::parallel_sort(edges.begin(), edges.end());
  return std::adjacent_find(edges.begin(), edges.end()) == edges.end();
}

std::vector<Eigen::Vector3f> pca_normals(std::span<const Eigen::Vector3f> positions, const KdTree& tree,
                                         const PcaNormalParams& params) {
  const std::size_t n = positions.size();
  std::vector<Eigen::Vector3f> normals(n, Eigen::Vector3f::Zero());
  if (n == 0) return normals;
  // One k-NN pass serves the covariances and the orientation graph.
  const std::vector<std::uint32_t> rows = tree.knn_all(params.k > 0 ? params.k - 1 : 0);
  const std::size_t width = rows.size() / n;
  const std::span<const std::uint32_t> order = tree.order();
  parallel_for(n, [&](std::size_t r) {
    const std::uint32_t i = order[r];
    normals[i] = pca_normal(positions, i, {rows.data() + std::size_t(i) * width, width});
  });
  if (params.orient) orient_normals(positions, symmetric_knn_graph(rows, width, params.orient_k), normals);
  return normals;
}

std::vector<Eigen::Vector3f> unoriented_pca_normals(std::span<const Eigen::Vector3f> positions,
                                                    const NeighborGraph& graph) {
  std::vector<Eigen::Vector3f> normals = detail::huge_page_vector(positions.size(), Eigen::Vector3f::Zero().eval());
  parallel_for(positions.size(), [&](std::size_t i) {
    normals[i] = pca_normal(positions, static_cast<std::uint32_t>(i), graph.neighbors(static_cast<std::uint32_t>(i)));
  });
  return normals;
}

std::vector<Eigen::Vector3f> graph_pca_normals(std::span<const Eigen::Vector3f> positions, const NeighborGraph& graph) {
  std::vector<Eigen::Vector3f> normals = unoriented_pca_normals(positions, graph);
  orient_normals(positions, graph, normals);
  return normals;
}

void orient_normals(std::span<const Eigen::Vector3f> positions, const NeighborGraph& graph,
                    std::span<Eigen::Vector3f> normals) {
  const std::size_t n = normals.size();
  std::vector<std::uint8_t> done(n, 0);
  // Components start at their highest point, so one pass over the points sorted by height, highest
  // first, finds each component's start; ties by index keep it deterministic.
  std::vector<std::uint32_t> by_height(n);
  for (std::uint32_t i = 0; i < n; ++i) by_height[i] = i;
  tbb::parallel_sort(by_height.begin(), by_height.end(), [&](std::uint32_t a, std::uint32_t b) {
    return positions[a].z() > positions[b].z() || (positions[a].z() == positions[b].z() && a < b);
  });

  // Bucket queue keyed by the angle between neighbouring normals (sqrt(1 - |cos|) grows like the
  // angle for small angles, and costs no acos): O(1) push and pop instead of a heap's log.
  constexpr std::size_t k_buckets = 256;
  struct Candidate {
    std::uint32_t vertex;
    std::uint32_t from;
  };
  std::vector<std::vector<Candidate>> buckets(k_buckets);
  std::vector<std::size_t> heads(k_buckets, 0);
  std::size_t lowest = k_buckets;
  const auto push_neighbors = [&](std::uint32_t v) {
    for (std::uint32_t w : graph.neighbors(v)) {
      if (done[w] || normals[w].isZero()) continue;
      // A neighbour more than 45 degrees off v's tangent plane is across a thin wall (or a sharp
      // edge): its outward normal is opposite, and agreeing with it would flip the whole far side.
      const Eigen::Vector3f offset = positions[w] - positions[v];
      if (2.0f * normals[v].dot(offset) * normals[v].dot(offset) > offset.squaredNorm()) continue;
      const float closeness = std::max(0.0f, 1.0f - std::abs(normals[v].dot(normals[w])));
      const std::size_t b = std::min<std::size_t>(k_buckets - 1, static_cast<std::size_t>(std::sqrt(closeness) * k_buckets));
      buckets[b].push_back({w, v});
      lowest = std::min(lowest, b);
    }
  };
  const auto pop = [&](Candidate& out) {
    while (lowest < k_buckets) {
      std::vector<Candidate>& bucket = buckets[lowest];
      if (heads[lowest] < bucket.size()) {
        out = bucket[heads[lowest]++];
        return true;
      }
      bucket.clear();
      heads[lowest] = 0;
      ++lowest;
    }
    return false;
  };
  for (std::uint32_t start : by_height) {
    if (done[start] || normals[start].isZero()) continue;
    if (normals[start].z() < 0.0f) normals[start] = -normals[start];
    done[start] = 1;
    push_neighbors(start);
    Candidate c{};
    while (pop(c)) {
      if (done[c.vertex]) continue;
      if (normals[c.from].dot(normals[c.vertex]) < 0.0f) normals[c.vertex] = -normals[c.vertex];
      done[c.vertex] = 1;
      push_neighbors(c.vertex);
    }
  }
}

// Octahedral map: the unit sphere onto the square |x| + |y| <= 1 (the lower half folded out to the
// corners), 16 bits a coordinate; (-32768, -32768), never produced otherwise, is the zero normal.
namespace {

constexpr std::uint32_t k_zero_normal = 0x80008000u;

// The fold between the lower half and the corners; its own inverse.
Eigen::Vector2d fold(const Eigen::Vector2d& p) {
  const auto sign = [](double c) { return c < 0.0 ? -1.0 : 1.0; };
  return {(1.0 - std::abs(p.y())) * sign(p.x()), (1.0 - std::abs(p.x())) * sign(p.y())};
}

}  // namespace

std::uint32_t pack_normal(const Eigen::Vector3f& normal) {
  const Eigen::Vector3d n = normal.cast<double>();
  const double l1 = n.cwiseAbs().sum();
  if (!(l1 > 0.0)) return k_zero_normal;
  Eigen::Vector2d p = n.head<2>() / l1;
  if (n.z() < 0.0) p = fold(p);
  const auto quantize = [](double c) {
    return static_cast<std::uint16_t>(static_cast<std::int16_t>(std::lround(std::clamp(c, -1.0, 1.0) * 32767.0)));
  };
  return std::uint32_t{quantize(p.x())} | (std::uint32_t{quantize(p.y())} << 16);
}

Eigen::Vector3d unpack_normal(std::uint32_t code) {
  if (code == k_zero_normal) return Eigen::Vector3d::Zero();
  const Eigen::Vector2d p(static_cast<std::int16_t>(code & 0xffffu) / 32767.0,
                          static_cast<std::int16_t>(code >> 16) / 32767.0);
  const double z = 1.0 - p.cwiseAbs().sum();
  const Eigen::Vector2d q = z < 0.0 ? fold(p) : p;
  return Eigen::Vector3d(q.x(), q.y(), z).normalized();
}

}  // namespace scanfit
