#include "reconstruction/dual_contour.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <limits>
#include <numeric>

#include <tbb/parallel_sort.h>
#include <Eigen/Eigenvalues>

#include "scanfit/core/parallel.h"

namespace scanfit::reconstruction {
namespace {

constexpr int k_block_bits = 2;  // blocks of 4^3 sites: a sheet through one uses a fair share of it
constexpr int k_block = 1 << k_block_bits;
constexpr std::uint32_t k_block_sites = k_block * k_block * k_block;
constexpr std::uint32_t k_none = std::numeric_limits<std::uint32_t>::max();
// Lattice coordinates are cell coordinates plus this, so that the reach around the scan stays positive.
constexpr int k_margin = 5;
// Eigenvalues of the quadric error below this share of the largest are dropped: 1 - cos(8 deg) over
// 1 + cos(8 deg), so the vertex of a crease of more than about 8 degrees stays on it.
constexpr double k_eigen_share = 0.005;

std::uint64_t pack(const Eigen::Vector3i& b) {
  return static_cast<std::uint64_t>(b.x()) | static_cast<std::uint64_t>(b.y()) << 21 |
         static_cast<std::uint64_t>(b.z()) << 42;
}
// The block of a lattice point (coordinates are never negative).
Eigen::Vector3i block_at(const Eigen::Vector3i& p) {
  return p.unaryExpr([](int v) { return v >> k_block_bits; });
}
Eigen::Vector3i unpack(std::uint64_t key) {
  const auto part = [&](int shift) { return static_cast<int>((key >> shift) & 0x1fffff); };
  return {part(0), part(21), part(42)};
}

// The edges of a cell: edge a * 4 + eb + 2 ec runs along axis a from the corner with bit eb on
// axis (a + 1) % 3 and bit ec on axis (a + 2) % 3. Corners are numbered x + 2 y + 4 z.
struct CellEdge {
  int axis, from, to, eb, ec;
};
constexpr std::array<CellEdge, 12> make_edges() {
  std::array<CellEdge, 12> edges{};
  for (int a = 0; a < 3; ++a)
    for (int bits = 0; bits < 4; ++bits) {
      const int eb = bits & 1, ec = bits >> 1;
      const int from = eb << ((a + 1) % 3) | ec << ((a + 2) % 3);
      edges[static_cast<std::size_t>(a) * 4 + static_cast<std::size_t>(bits)] = {a, from, from | 1 << a, eb, ec};
    }
  return edges;
}
constexpr std::array<CellEdge, 12> k_edges = make_edges();

// The four cells around an edge, counter-clockwise about its axis: the slot of the cell whose edge
// it is at (eb, ec).
constexpr int ring_slot(int eb, int ec) { return eb == 1 ? (ec == 1 ? 0 : 3) : (ec == 1 ? 1 : 2); }

struct UnionFind {
  std::array<int, 12> parent;
  UnionFind() { std::iota(parent.begin(), parent.end(), 0); }
  int find(int e) {
    while (parent[static_cast<std::size_t>(e)] != e)
      e = parent[static_cast<std::size_t>(e)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(e)])];
    return e;
  }
  void unite(int a, int b) { parent[static_cast<std::size_t>(find(a))] = find(b); }
};

// The surface components of a cell with corner signs `inside` (bit c set where f < 0): Marching
// Cubes' polygons as groups of crossing edges. On a face with four crossings the two outside corners
// are cut off, a rule both cells of the face apply alike. component[e] is -1 for edges without a
// crossing; returns the number of components.
int cell_components(std::uint32_t inside, std::array<int, 12>& component) {
  const auto crosses = [&](int e) {
    const CellEdge& edge = k_edges[static_cast<std::size_t>(e)];
    return ((inside >> edge.from) & 1u) != ((inside >> edge.to) & 1u);
  };
  UnionFind sets;
  for (int a = 0; a < 3; ++a)
    for (int s = 0; s < 2; ++s) {
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      // The face's corner (i, j) (bits on b and c) touches the edge along b at c-bit j and the one along c at b-bit i.
      const auto along_b = [&](int j) { return b * 4 + j + 2 * s; };
      const auto along_c = [&](int i) { return c * 4 + s + 2 * i; };
      const std::array<int, 4> face{along_b(0), along_b(1), along_c(0), along_c(1)};
      std::array<int, 4> crossing{};
      int count = 0;
      for (int e : face)
        if (crosses(e)) crossing[static_cast<std::size_t>(count++)] = e;
      if (count == 2) sets.unite(crossing[0], crossing[1]);
      if (count != 4) continue;
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j)
          if (((inside >> (s << a | i << b | j << c)) & 1u) == 0) sets.unite(along_b(j), along_c(i));
    }
  std::array<int, 12> label;
  label.fill(-1);
  int components = 0;
  for (int e = 0; e < 12; ++e) {
    component[static_cast<std::size_t>(e)] = -1;
    if (!crosses(e)) continue;
    int& root = label[static_cast<std::size_t>(sets.find(e))];
    if (root < 0) root = components++;
    component[static_cast<std::size_t>(e)] = root;
  }
  return components;
}

// The point minimising the squared distances to the crossings' tangent planes, from their mean
// (the directions the planes do not fix stay there), clamped to the cell.
Eigen::Vector3d place_vertex(std::span<const Eigen::Vector3d> points, std::span<const Eigen::Vector3d> normals,
                             const Eigen::Vector3d& low, double cell) {
  Eigen::Vector3d mass = Eigen::Vector3d::Zero();
  for (const auto& p : points) mass += p;
  mass /= static_cast<double>(points.size());
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < points.size(); ++i) {
    A += normals[i] * normals[i].transpose();
    b += normals[i] * normals[i].dot(points[i] - mass);
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen;
  eigen.computeDirect(A);
  const Eigen::Vector3d values = eigen.eigenvalues();
  Eigen::Vector3d step = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k)
    if (values[k] > k_eigen_share * values[2])
      step += eigen.eigenvectors().col(k) * (eigen.eigenvectors().col(k).dot(b) / values[k]);
  const Eigen::Vector3d high = low + Eigen::Vector3d::Constant(cell);
  return (mass + step).cwiseMax(low).cwiseMin(high);
}

}  // namespace

namespace {

class Contourer {
 public:
  Contourer(const Field& field, const LatticeParams& lattice, const VertexFilter& keep)
      : field_(field), lattice_(lattice), keep_(keep) {}

  ContourResult run(std::span<const Eigen::Vector3f> seeds) {
    make_blocks(seeds);
    mark(seeds);
    evaluate_corners();
    find_crossings();
    place_vertices();
    return make_mesh();
  }

 private:
  Eigen::Vector3i seed_cell(const Eigen::Vector3f& p) const {
    const Eigen::Vector3d q = (p.cast<double>() - lattice_.origin) / lattice_.cell;
    return (q.array().floor().cast<int>() + k_margin).max(k_margin).matrix();
  }
  Eigen::Vector3d world(const Eigen::Vector3i& site) const {
    return lattice_.origin + (site.array() - k_margin).cast<double>().matrix() * lattice_.cell;
  }
  std::uint32_t block_of(const Eigen::Vector3i& b) const {
    const std::uint64_t key = pack(b);
    const auto it = std::lower_bound(keys_.begin(), keys_.end(), key);
    return it != keys_.end() && *it == key ? static_cast<std::uint32_t>(it - keys_.begin()) : k_none;
  }
  static std::uint32_t local(const Eigen::Vector3i& p) {
    return static_cast<std::uint32_t>((p.x() & (k_block - 1)) | (p.y() & (k_block - 1)) << k_block_bits |
                                      (p.z() & (k_block - 1)) << (2 * k_block_bits));
  }
  Eigen::Vector3i block_coordinates(std::uint32_t block) const { return unpack(keys_[block]); }
  // The crossing on the edge along `axis` from `site` (which has one).
  std::uint32_t crossing_on(std::uint32_t site, int axis) const {
    const auto before =
        static_cast<std::uint32_t>(std::popcount(static_cast<unsigned>(crossing_axes_[site] & ((1u << axis) - 1u))));
    return first_crossing_[site] + before;
  }
  // The site at lattice point p, p in the block `home` or one next to it; k_none where no block holds it.
  std::uint32_t near_site(std::uint32_t home, const Eigen::Vector3i& p) const {
    const Eigen::Vector3i d = block_at(p) - block_coordinates(home) + Eigen::Vector3i::Ones();
    const std::uint32_t block = neighbours_[home][static_cast<std::size_t>(d.x()) + 3 * static_cast<std::size_t>(d.y()) +
                                                  9 * static_cast<std::size_t>(d.z())];
    return block == k_none ? k_none : block * k_block_sites + local(p);
  }
  Eigen::Vector3i site_position(std::uint32_t block, std::uint32_t offset) const {
    const Eigen::Vector3i in(static_cast<int>(offset & (k_block - 1)),
                             static_cast<int>((offset >> k_block_bits) & (k_block - 1)),
                             static_cast<int>(offset >> (2 * k_block_bits)));
    return block_coordinates(block) * k_block + in;
  }

  // Each block's share of an array filled block by block: offsets[b] to offsets[b + 1].
  template <class Count>
  std::vector<std::size_t> block_offsets(Count&& count) const {
    std::vector<std::size_t> offsets(keys_.size() + 1, 0);
    parallel_for(
        keys_.size(), [&](std::size_t b) { offsets[b + 1] = count(static_cast<std::uint32_t>(b)); }, 16);
    std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
    return offsets;
  }
  template <class Fn>
  void for_each_block(Fn&& fn) const {
    parallel_for(
        keys_.size(), [&](std::size_t b) { fn(static_cast<std::uint32_t>(b)); }, 16);
  }

  void make_blocks(std::span<const Eigen::Vector3f> seeds);
  void mark(std::span<const Eigen::Vector3f> seeds);
  void evaluate_corners();
  void find_crossings();
  void place_vertices();
  ContourResult make_mesh();
  struct Crossing {
    Eigen::Vector3d point, normal;
  };
  Crossing crossing_at(const Eigen::Vector3d& p0, double f0, const Eigen::Vector3d& p1, double f1) const;
  std::array<Triangle, 2> split_quad(const std::array<std::uint32_t, 4>& quad, const Eigen::Vector3d& normal) const;

  const Field& field_;
  LatticeParams lattice_;
  const VertexFilter& keep_;

  std::vector<std::uint64_t> keys_;                        // blocks, sorted
  std::vector<std::array<std::uint32_t, 27>> neighbours_;  // per block, the blocks around it (k_none: absent)
  std::vector<std::uint8_t> seed_, active_, needed_;  // per site: a scan point's cell; a cell polygonized; a corner of one
  std::vector<float> values_;                         // per site: f, NaN where not needed or undefined
  // Per site: the crossings on the edges from it, consecutive in axis order from the first.
  std::vector<std::uint32_t> first_crossing_;
  std::vector<std::uint8_t> crossing_axes_;                        // bit a: the edge along axis a has one
  std::vector<Eigen::Vector3f> crossing_point_, crossing_normal_;  // float: the lattice is far coarser
  std::vector<std::uint8_t> crossing_rises_;        // f < 0 at the edge's start: the surface faces along the axis
  std::vector<std::array<std::uint32_t, 4>> ring_;  // per crossing, the vertices of its four cells
  // float, as the mesh holds them: a double each would be the largest part of the peak
  std::vector<Eigen::Vector3f> vertex_point_, vertex_normal_, vertex_centroid_;
  std::vector<std::uint8_t> vertex_kept_;
  std::size_t cells_ = 0;
};

}  // namespace

namespace {

void Contourer::make_blocks(std::span<const Eigen::Vector3f> seeds) {
  constexpr std::size_t k_chunk = 4096;
  const std::size_t chunks = (seeds.size() + k_chunk - 1) / k_chunk;
  std::vector<std::vector<std::uint64_t>> found(chunks);
  parallel_for(
      chunks,
      [&](std::size_t c) {
        std::vector<std::uint64_t>& out = found[c];
        for (std::size_t i = c * k_chunk; i < std::min(seeds.size(), (c + 1) * k_chunk); ++i) {
          // Sites from `reach` below a seed's cell to reach + 1 above: the corners of the cells within reach.
          const Eigen::Vector3i cell = seed_cell(seeds[i]);
          const Eigen::Vector3i low = block_at(cell - Eigen::Vector3i::Constant(lattice_.reach));
          const Eigen::Vector3i high = block_at(cell + Eigen::Vector3i::Constant(lattice_.reach + 1));
          for (int z = low.z(); z <= high.z(); ++z)
            for (int y = low.y(); y <= high.y(); ++y)
              for (int x = low.x(); x <= high.x(); ++x) out.push_back(pack({x, y, z}));
        }
        std::sort(out.begin(), out.end());
        out.erase(std::unique(out.begin(), out.end()), out.end());
      },
      1);
  for (const auto& part : found) keys_.insert(keys_.end(), part.begin(), part.end());
  tbb::parallel_sort(keys_.begin(), keys_.end());
  keys_.erase(std::unique(keys_.begin(), keys_.end()), keys_.end());
  neighbours_.resize(keys_.size());
  for_each_block([&](std::uint32_t b) {
    const Eigen::Vector3i at = block_coordinates(b);
    for (int d = 0; d < 27; ++d)
      neighbours_[b][static_cast<std::size_t>(d)] = block_of(at + Eigen::Vector3i(d % 3 - 1, (d / 3) % 3 - 1, d / 9 - 1));
  });
  const std::size_t sites = keys_.size() * k_block_sites;
  seed_.assign(sites, 0);
  active_.assign(sites, 0);
  needed_.assign(sites, 0);
  values_.assign(sites, std::numeric_limits<float>::quiet_NaN());
}

void Contourer::mark(std::span<const Eigen::Vector3f> seeds) {
  parallel_for(seeds.size(), [&](std::size_t i) {
    const Eigen::Vector3i cell = seed_cell(seeds[i]);
    const std::uint32_t block = block_of(block_at(cell));
    std::atomic_ref<std::uint8_t>(seed_[block * k_block_sites + local(cell)]).store(1, std::memory_order_relaxed);
  });
  // A cell is polygonized when a seed lies within `reach` cells of it; its corners are needed.
  const auto any_around = [&](const std::vector<std::uint8_t>& flag, std::uint32_t b, const Eigen::Vector3i& p, int from,
                              int to) {
    for (int z = from; z <= to; ++z)
      for (int y = from; y <= to; ++y)
        for (int x = from; x <= to; ++x) {
          const std::uint32_t site = near_site(b, p + Eigen::Vector3i(x, y, z));
          if (site != k_none && flag[site]) return true;
        }
    return false;
  };
  for_each_block([&](std::uint32_t b) {
    for (std::uint32_t offset = 0; offset < k_block_sites; ++offset)
      active_[b * k_block_sites + offset] =
          any_around(seed_, b, site_position(b, offset), -lattice_.reach, lattice_.reach) ? 1 : 0;
  });
  for_each_block([&](std::uint32_t b) {
    for (std::uint32_t offset = 0; offset < k_block_sites; ++offset)
      needed_[b * k_block_sites + offset] = any_around(active_, b, site_position(b, offset), -1, 0) ? 1 : 0;
  });
}

void Contourer::evaluate_corners() {
  for_each_block([&](std::uint32_t b) {
    for (std::uint32_t offset = 0; offset < k_block_sites; ++offset) {
      const std::uint32_t site = b * k_block_sites + offset;
      if (!needed_[site]) continue;
      const auto f = field_(world(site_position(b, offset)));
      if (f) values_[site] = static_cast<float>(f->value);
    }
  });
  std::vector<std::uint8_t>().swap(seed_);
  std::vector<std::uint8_t>().swap(needed_);
}

Contourer::Crossing Contourer::crossing_at(const Eigen::Vector3d& p0, double f0, const Eigen::Vector3d& p1,
                                           double f1) const {
  // False position, three evaluations: f is close to a distance, so the first is already close.
  double t0 = 0.0, t1 = 1.0;
  double t = f0 / (f0 - f1);
  Crossing crossing{p0 + t * (p1 - p0), Eigen::Vector3d::Zero()};
  for (int step = 0; step < 3; ++step) {
    const Eigen::Vector3d x = p0 + t * (p1 - p0);
    const auto f = field_(x);
    if (!f) break;
    crossing = {x, f->gradient};
    if (step == 2 || f->value == 0.0) break;
    if ((f->value < 0.0) == (f0 < 0.0))
      t0 = t, f0 = f->value;
    else
      t1 = t, f1 = f->value;
    t = t0 + (t1 - t0) * f0 / (f0 - f1);
  }
  if (crossing.normal.squaredNorm() > 0.0)
    crossing.normal.normalize();
  else
    crossing.normal = (p1 - p0).normalized() * (f1 > f0 ? 1.0 : -1.0);
  return crossing;
}

void Contourer::find_crossings() {
  const auto crossing_end = [&](std::uint32_t b, std::uint32_t offset, int axis) {
    const std::uint32_t site = b * k_block_sites + offset;
    if (std::isnan(values_[site])) return k_none;
    const std::uint32_t other = near_site(b, site_position(b, offset) + Eigen::Vector3i::Unit(axis));
    if (other == k_none || std::isnan(values_[other]) || (values_[site] < 0.0f) == (values_[other] < 0.0f)) return k_none;
    return other;
  };
  const auto offsets = block_offsets([&](std::uint32_t b) {
    std::size_t count = 0;
    for (std::uint32_t offset = 0; offset < k_block_sites; ++offset)
      for (int axis = 0; axis < 3; ++axis) count += crossing_end(b, offset, axis) != k_none ? 1 : 0;
    return count;
  });
  const std::size_t total = offsets.back();
  first_crossing_.assign(values_.size(), k_none);
  crossing_axes_.assign(values_.size(), 0);
  crossing_point_.resize(total);
  crossing_normal_.resize(total);
  crossing_rises_.resize(total);
  ring_.assign(total, {k_none, k_none, k_none, k_none});
  for_each_block([&](std::uint32_t b) {
    std::size_t next = offsets[b];
    for (std::uint32_t offset = 0; offset < k_block_sites; ++offset)
      for (int axis = 0; axis < 3; ++axis) {
        const std::uint32_t other = crossing_end(b, offset, axis);
        if (other == k_none) continue;
        const std::uint32_t site = b * k_block_sites + offset;
        const Eigen::Vector3i at = site_position(b, offset);
        const Eigen::Vector3d p0 = world(at), p1 = world(at + Eigen::Vector3i::Unit(axis));
        const Crossing crossing = crossing_at(p0, values_[site], p1, values_[other]);
        crossing_point_[next] = crossing.point.cast<float>();
        crossing_normal_[next] = crossing.normal.cast<float>();
        crossing_rises_[next] = values_[site] < 0.0f ? 1 : 0;
        if (crossing_axes_[site] == 0) first_crossing_[site] = static_cast<std::uint32_t>(next);
        crossing_axes_[site] |= static_cast<std::uint8_t>(1u << axis);
        ++next;
      }
  });
}

}  // namespace

namespace {

void Contourer::place_vertices() {
  // The corners' inside mask of a polygonized cell whose corners are all defined, else nullopt.
  const auto inside_mask = [&](std::uint32_t b, std::uint32_t offset) -> std::optional<std::uint32_t> {
    if (!active_[b * k_block_sites + offset]) return std::nullopt;
    const Eigen::Vector3i at = site_position(b, offset);
    std::uint32_t inside = 0;
    for (int c = 0; c < 8; ++c) {
      const std::uint32_t site = near_site(b, at + Eigen::Vector3i(c & 1, (c >> 1) & 1, (c >> 2) & 1));
      if (site == k_none || std::isnan(values_[site])) return std::nullopt;
      if (values_[site] < 0.0f) inside |= 1u << c;
    }
    return inside;
  };
  std::vector<std::size_t> cells_per_block(keys_.size(), 0);
  const auto offsets = block_offsets([&](std::uint32_t b) {
    std::size_t count = 0;
    std::array<int, 12> component;
    for (std::uint32_t offset = 0; offset < k_block_sites; ++offset) {
      const auto inside = inside_mask(b, offset);
      if (!inside) continue;
      ++cells_per_block[b];
      if (*inside != 0 && *inside != 0xffu) count += static_cast<std::size_t>(cell_components(*inside, component));
    }
    return count;
  });
  cells_ = std::accumulate(cells_per_block.begin(), cells_per_block.end(), std::size_t{0});
  vertex_point_.resize(offsets.back());
  vertex_normal_.resize(offsets.back());
  vertex_centroid_.resize(offsets.back());
  vertex_kept_.resize(offsets.back());
  for_each_block([&](std::uint32_t b) {
    std::size_t next = offsets[b];
    std::array<int, 12> component;
    std::array<std::uint32_t, 12> crossing;
    std::vector<Eigen::Vector3d> points, normals;
    for (std::uint32_t offset = 0; offset < k_block_sites; ++offset) {
      const auto inside = inside_mask(b, offset);
      if (!inside || *inside == 0 || *inside == 0xffu) continue;
      const int components = cell_components(*inside, component);
      const Eigen::Vector3i at = site_position(b, offset);
      for (int e = 0; e < 12; ++e) {
        const CellEdge& edge = k_edges[static_cast<std::size_t>(e)];
        const std::uint32_t from =
            near_site(b, at + Eigen::Vector3i(edge.from & 1, (edge.from >> 1) & 1, (edge.from >> 2) & 1));
        crossing[static_cast<std::size_t>(e)] =
            component[static_cast<std::size_t>(e)] < 0 ? k_none : crossing_on(from, edge.axis);
      }
      for (int k = 0; k < components; ++k, ++next) {
        points.clear();
        normals.clear();
        for (int e = 0; e < 12; ++e) {
          if (component[static_cast<std::size_t>(e)] != k) continue;
          const std::uint32_t c = crossing[static_cast<std::size_t>(e)];
          points.emplace_back(crossing_point_[c].cast<double>());
          normals.emplace_back(crossing_normal_[c].cast<double>());
          const CellEdge& edge = k_edges[static_cast<std::size_t>(e)];
          ring_[c][static_cast<std::size_t>(ring_slot(edge.eb, edge.ec))] = static_cast<std::uint32_t>(next);
        }
        const Eigen::Vector3d placed = place_vertex(points, normals, world(at), lattice_.cell);
        vertex_point_[next] = placed.cast<float>();
        Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
        for (const auto& p : points) centroid += p / static_cast<double>(points.size());
        vertex_centroid_[next] = centroid.cast<float>();
        Eigen::Vector3d normal = Eigen::Vector3d::Zero();
        for (const auto& n : normals) normal += n;
        vertex_normal_[next] = normal.normalized().cast<float>();
        vertex_kept_[next] = keep_(placed) ? 1 : 0;
      }
    }
  });
}

std::array<Triangle, 2> Contourer::split_quad(const std::array<std::uint32_t, 4>& q, const Eigen::Vector3d& normal) const {
  const auto p = [&](int i) -> Eigen::Vector3d { return vertex_point_[q[static_cast<std::size_t>(i)]].cast<double>(); };
  const auto face_normal = [&](int a, int b, int c) { return Eigen::Vector3d((p(b) - p(a)).cross(p(c) - p(a))); };
  // Split along 0-2 or along 1-3; a split whose triangles turn against the gradient folds.
  const std::array<Eigen::Vector3d, 2> along02{face_normal(0, 1, 2), face_normal(0, 2, 3)};
  const std::array<Eigen::Vector3d, 2> along13{face_normal(0, 1, 3), face_normal(1, 2, 3)};
  const auto folds = [&](const std::array<Eigen::Vector3d, 2>& n) {
    return (n[0].dot(normal) <= 0.0 ? 1 : 0) + (n[1].dot(normal) <= 0.0 ? 1 : 0);
  };
  const auto bend = [](const std::array<Eigen::Vector3d, 2>& n) {
    const double length = n[0].norm() * n[1].norm();
    return length > 0.0 ? n[0].dot(n[1]) / length : -1.0;
  };
  bool use02;
  if (folds(along02) != folds(along13)) {
    use02 = folds(along02) < folds(along13);
  } else if (std::min(bend(along02), bend(along13)) > 0.996) {
    // Flat (within 5 degrees either way): the shorter diagonal makes the better triangles.
    use02 = (p(2) - p(0)).squaredNorm() <= (p(3) - p(1)).squaredNorm();
  } else {
    // Across a crease the diagonal on it lies on the surface, the other cuts under or over it.
    const auto off = [&](int a, int b) {
      const auto f = field_(0.5 * (p(a) + p(b)));
      return f ? std::abs(f->value) : std::numeric_limits<double>::infinity();
    };
    use02 = off(0, 2) <= off(1, 3);
  }
  if (use02) return {Triangle{q[0], q[1], q[2]}, Triangle{q[0], q[2], q[3]}};
  return {Triangle{q[0], q[1], q[3]}, Triangle{q[1], q[2], q[3]}};
}

ContourResult Contourer::make_mesh() {
  // The lattice and the crossings' points are done with: memory for the mesh.
  std::vector<float>().swap(values_);
  std::vector<std::uint32_t>().swap(first_crossing_);
  std::vector<std::uint8_t>().swap(crossing_axes_);
  std::vector<Eigen::Vector3f>().swap(crossing_point_);
  const std::size_t crossings = ring_.size();
  const auto quad_of = [&](std::size_t c) -> std::optional<std::array<std::uint32_t, 4>> {
    std::array<std::uint32_t, 4> quad = ring_[c];
    for (std::uint32_t v : quad)
      if (v == k_none || !vertex_kept_[v]) return std::nullopt;
    if (!crossing_rises_[c]) std::reverse(quad.begin(), quad.end());
    return quad;
  };
  std::vector<std::uint32_t> first(crossings + 1, 0);  // 2 x the quads before each crossing's
  parallel_for(crossings, [&](std::size_t c) { first[c + 1] = quad_of(c) ? 2 : 0; });
  std::partial_sum(first.begin(), first.end(), first.begin());
  ContourResult result;
  result.cells = cells_;
  result.crossings = crossings;
  Shape& mesh = result.mesh;
  mesh.triangles.resize(first.back());
  parallel_for(crossings, [&](std::size_t c) {
    if (const auto quad = quad_of(c)) {
      const auto halves = split_quad(*quad, crossing_normal_[c].cast<double>());
      mesh.triangles[first[c]] = halves[0];
      mesh.triangles[first[c] + 1] = halves[1];
    }
  });
  std::vector<std::array<std::uint32_t, 4>>().swap(ring_);
  std::vector<Eigen::Vector3f>().swap(crossing_normal_);
  std::vector<std::uint32_t> index(vertex_point_.size(), k_none);
  for (const Triangle& t : mesh.triangles)
    for (std::uint32_t v : t) index[v] = 0;
  const auto used = static_cast<std::size_t>(std::count(index.begin(), index.end(), 0u));
  mesh.positions.reserve(used);
  mesh.normals.reserve(used);
  result.centroids.reserve(used);
  for (std::size_t v = 0; v < vertex_point_.size(); ++v) {
    result.dropped += vertex_kept_[v] ? 0 : 1;
    if (index[v] == k_none) continue;
    index[v] = static_cast<std::uint32_t>(mesh.positions.size());
    mesh.positions.push_back(vertex_point_[v]);
    mesh.normals.push_back(vertex_normal_[v]);
    result.centroids.push_back(vertex_centroid_[v]);
  }
  for (Triangle& t : mesh.triangles)
    for (std::uint32_t& v : t) v = index[v];
  return result;
}

}  // namespace

ContourResult dual_contour(const Field& field, std::span<const Eigen::Vector3f> seeds, const LatticeParams& lattice,
                           const VertexFilter& keep) {
  return Contourer(field, lattice, keep).run(seeds);
}

}  // namespace scanfit::reconstruction
