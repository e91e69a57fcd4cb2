#include "growth.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>

#include "scanfit/core/parallel.h"
#include "scanfit/fitting/primitive_fit.h"
#include "scanfit/neighbors/graph.h"

namespace scanfit::growth {

PackedRows::PackedRows(std::size_t points, std::size_t width)
    : width_(width), index_bytes_(points <= (std::size_t{1} << 24) ? 3 : 4) {
  bytes_.resize(points * width * index_bytes_ + 1);
}

void PackedRows::set(std::uint32_t i, std::span<const std::uint32_t> row) {
  std::uint8_t* at = bytes_.data() + static_cast<std::size_t>(i) * width_ * index_bytes_;
  for (std::size_t c = 0; c < width_; ++c, at += index_bytes_) std::memcpy(at, &row[c], index_bytes_);  // little-endian
}

Adjacency::Adjacency(const NeighborGraph& graph)
    : bytes_(reinterpret_cast<const std::uint8_t*>(graph.targets().data())), index_bytes_(4),
      offsets_(graph.offsets()) {}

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

std::uint32_t Normals::pack(const Eigen::Vector3f& normal) {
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

Eigen::Vector3d Normals::unpack(std::uint32_t code) {
  if (code == k_zero_normal) return Eigen::Vector3d::Zero();
  const Eigen::Vector2d p(static_cast<std::int16_t>(code & 0xffffu) / 32767.0, static_cast<std::int16_t>(code >> 16) / 32767.0);
  const double z = 1.0 - p.cwiseAbs().sum();
  const Eigen::Vector2d q = z < 0.0 ? fold(p) : p;
  return Eigen::Vector3d(q.x(), q.y(), z).normalized();
}

namespace {

Eigen::Vector3d at(std::span<const Eigen::Vector3f> positions, std::uint32_t i) { return positions[i].cast<double>(); }

// Breadth-first region growth over the adjacency. One instance per segmentation; the stamp marks
// the points a growth has looked at, so nothing is cleared between most growths.
class Grower {
 public:
  Grower(std::span<const Eigen::Vector3f> positions, const Normals& normals, const Adjacency& adjacency,
         std::span<const std::uint8_t> blocked, std::span<const std::int32_t> region, double distance, double angle)
      : positions_(positions), normals_(normals), adjacency_(adjacency), blocked_(blocked), region_(region),
        stamp_(positions.size(), 0), distance_(distance), cos_angle_(std::cos(angle)) {}

  bool open(std::uint32_t j) const { return region_[j] < 0 && (blocked_.empty() || !blocked_[j]); }

  // The open points within `radius` of `seed` reachable through open points.
  std::vector<std::uint32_t> seed_region(std::uint32_t seed, double radius) {
    next_stamp();
    std::vector<std::uint32_t> out{seed};
    stamp_[seed] = current_;
    const Eigen::Vector3f centre = positions_[seed];
    const float radius2 = static_cast<float>(radius * radius);
    for (std::size_t q = 0; q < out.size(); ++q)
      for (const std::uint32_t j : adjacency_(out[q]))
        if (stamp_[j] != current_ && open(j) && (positions_[j] - centre).squaredNorm() < radius2) {
          stamp_[j] = current_;
          out.push_back(j);
        }
    return out;
  }

  struct Grown {
    std::vector<std::uint32_t> members;  // breadth-first order, the seed region's first
    std::vector<Eigen::Vector2f> uv;     // foot parameters (start of the neighbours' projections)
  };

  // The seed region (`whole_seed`) or its G0 and G1 compatible points, and every open point
  // connected to them through compatible points. The first plane of a curved seed region is
  // steeper than G1 allows at its rim, so it keeps the whole seed region; a refitted surface keeps
  // only what it holds (a seed region that reached over an edge). Candidates of one breadth-first
  // wave are tested in parallel and appended in wave order.
  void grow(const Surface& surface, std::span<const std::uint32_t> seed, bool whole_seed, Grown& out) {
    next_stamp();
    accepted_.assign(seed.size(), 0);
    foot_.resize(seed.size());
    gap_.resize(seed.size());
    parallel_for(seed.size(), [&](std::size_t s) {
      stamp_[seed[s]] = current_;
      accepted_[s] = compatible(surface, seed[s], nullptr, foot_[s], gap_[s]) || whole_seed;
    }, 64);
    out.members.clear();
    out.uv.clear();
    append_accepted(seed, out);
    waves(surface, out);
  }

  // Extends `grown` (members kept, untested) by every open point connected to it through points
  // compatible with `surface`, breadth first from all its members.
  void extend(const Surface& surface, Grown& grown) {
    next_stamp();
    for (const std::uint32_t i : grown.members) stamp_[i] = current_;
    waves(surface, grown);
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
    return d < distance_ && std::abs(p.normal.dot(normals_(j))) >= cos_angle_;
  }

  const Adjacency& adjacency() const { return adjacency_; }
  // The G0 threshold of the growths and tests that follow (a region's own, from its noise).
  void set_distance(double distance) { distance_ = distance; }

 private:
  // Breadth-first waves from all of out.members: each wave's candidates are tested in parallel and
  // appended in wave order.
  void waves(const Surface& surface, Grown& out) {
    for (std::size_t begin = 0; begin < out.members.size();) {
      const std::size_t end = out.members.size();
      candidates_.clear();
      from_.clear();
      for (std::size_t m = begin; m < end; ++m)
        for (const std::uint32_t j : adjacency_(out.members[m]))
          if (stamp_[j] != current_ && open(j)) {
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

  // Appends the points of `tested` whose test passed, in their order (deterministic).
  void append_accepted(std::span<const std::uint32_t> tested, Grown& out) const {
    for (std::size_t c = 0; c < tested.size(); ++c)
      if (accepted_[c]) {
        out.members.push_back(tested[c]);
        out.uv.push_back(foot_[c]);
      }
  }

  std::span<const Eigen::Vector3f> positions_;
  const Normals& normals_;
  const Adjacency& adjacency_;
  std::span<const std::uint8_t> blocked_;
  std::span<const std::int32_t> region_;
  // One byte a point: when the stamps run out (every 255 growths) they are all cleared.
  void next_stamp() {
    if (current_ == 255) std::fill(stamp_.begin(), stamp_.end(), 0), current_ = 0;
    ++current_;
  }

  std::vector<std::uint8_t> stamp_;
  std::uint8_t current_ = 0;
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

// A surface holds a region when it holds at least this fraction of its points.
constexpr double k_held = 0.95;

bool is_freeform(SurfaceKind kind) { return kind == SurfaceKind::Bezier || kind == SurfaceKind::Spline; }

// Every m-th member (m the smallest leaving at most `limit`), with its normal turned to the side of
// the surface's normal: the cone's start uses the normals' mean, which needs one orientation.
void fit_sample(std::span<const Eigen::Vector3f> positions, const Normals& normals,
                const Grower::Grown& grown, const Surface& surface, std::size_t limit,
                std::vector<Eigen::Vector3d>& points, std::vector<Eigen::Vector3d>& sample_normals) {
  const std::size_t n = grown.members.size();
  const std::size_t stride = (n + limit - 1) / limit;
  points.clear();
  sample_normals.clear();
  for (std::size_t m = 0; m < n; m += stride) {
    const std::uint32_t i = grown.members[m];
    points.push_back(at(positions, i));
    Eigen::Vector3d normal = normals(i);
    if (normal.dot(surface.project(points.back(), grown.uv[m].cast<double>()).normal) < 0.0) normal = -normal;
    sample_normals.push_back(normal);
  }
}

// Distance (and, when kept, foot) of region `id`'s points on its new surface. A freeform surface's
// points are projected breadth first over the adjacency, each from a neighbour's foot, and only the
// first of each connected piece by a global search, which costs several times more.
void place_region(std::span<const Eigen::Vector3f> positions, const Adjacency& adjacency, const Surface& surface,
                  std::int32_t id, std::span<const std::uint32_t> points, std::vector<std::uint8_t>& seen,
                  Output& out) {
  const auto put = [&](std::uint32_t i, const Projection& p) {
    out.gap[i] = static_cast<float>(std::abs(p.signed_distance));
    if (!out.foot.empty()) out.foot[i] = p.parameters.cast<float>();
  };
  if (!is_freeform(surface.kind())) {
    parallel_for(points.size(), [&](std::size_t m) { put(points[m], surface.project(at(positions, points[m]))); }, 64);
    return;
  }
  std::vector<std::uint32_t> wave, next, parent;
  std::vector<Eigen::Vector2d> feet, next_feet;
  for (const std::uint32_t first : points) {
    if (seen[first]) continue;
    seen[first] = 1;
    const Projection p = surface.project(at(positions, first));
    put(first, p);
    wave.assign(1, first);
    feet.assign(1, p.parameters);
    while (!wave.empty()) {
      next.clear();
      parent.clear();
      for (std::size_t w = 0; w < wave.size(); ++w)
        for (const std::uint32_t j : adjacency(wave[w]))
          if (!seen[j] && out.region[j] == id) {
            seen[j] = 1;
            next.push_back(j);
            parent.push_back(static_cast<std::uint32_t>(w));
          }
      next_feet.resize(next.size());
      parallel_for(next.size(), [&](std::size_t c) {
        const Projection q = surface.project(at(positions, next[c]), feet[parent[c]]);
        put(next[c], q);
        next_feet[c] = q.parameters;
      }, 64);
      wave.swap(next);
      feet.swap(next_feet);
    }
  }
}

// Fragments: growth from one seed can stop short of the end of its surface (G1 on a stretch of
// noisier normals, a narrow band whose first fits were poor), and a later seed then grows the rest
// as a region of its own. In increasing size, a region joins a larger touching region when that
// one's surface, refitted to both (`refit_both(smaller's surface, larger's, their members)`),
// holds at least 95% of each, G0 (each at its own tolerance) and G1 (on every m-th point, at most
// 256 of the smaller and 512 of the larger); the first such touching region in id order; the
// merged region keeps the larger tolerance. Returns the number of regions merged away; ids are
// compacted in their order and the points of the regions that grew are placed on the refitted
// surface.
template <class Refit>
std::size_t merge_fragments(std::span<const Eigen::Vector3f> positions, Grower& grower, Refit refit_both,
                            Output& out) {
  constexpr std::size_t k_probe_small = 256, k_probe_large = 512;
  const std::size_t count = out.regions.size();
  const std::size_t n = positions.size();
  std::vector<std::vector<std::uint32_t>> members(count);
  std::vector<std::vector<std::int32_t>> touching(count);
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::int32_t a = out.region[i];
    if (a < 0) continue;
    members[a].push_back(i);
    for (const std::uint32_t j : grower.adjacency()(i))
      if (const std::int32_t b = out.region[j]; b >= 0 && b != a) touching[a].push_back(b);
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
    std::vector<std::uint32_t> sample;
    for (std::size_t m = 0; m < points.size(); m += stride) sample.push_back(points[m]);
    return sample;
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
      std::vector<Eigen::Vector3d> probes;
      for (const std::uint32_t i : large) probes.push_back(at(positions, i));
      for (const std::uint32_t i : small) probes.push_back(at(positions, i));
      const FitResult fit = refit_both(out.regions[a].surface, out.regions[b].surface, probes, members[a], members[b]);
      if (!fit.ok) continue;
      grower.set_distance(out.regions[a].tolerance);
      if (held(fit.surface, small) < k_held) continue;
      grower.set_distance(out.regions[b].tolerance);
      if (held(fit.surface, large) < k_held) continue;
      out.regions[b].surface = fit.surface;
      out.regions[b].tolerance = std::max(out.regions[a].tolerance, out.regions[b].tolerance);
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
      kept.push_back(out.regions[r]);
    }
  for (std::int32_t& r : out.region)
    if (r >= 0) r = new_id[find(r)];
  out.regions = std::move(kept);
  std::vector<std::uint8_t> seen(n, 0);
  for (std::size_t r = 0; r < count; ++r)
    if (grew[r] && new_id[r] >= 0)
      place_region(positions, grower.adjacency(), out.regions[new_id[r]].surface, new_id[r], members[r], seen, out);
  return merged;
}

// Waves of reassignment of `open` points to the touching region (own included) whose surface is
// nearest and within `limits[r]` of region r: an unlabeled point joins one, a labeled one moves to
// a nearer one (ties to the lower id, its own region first). Each wave decides its points from the
// labels before it; the next wave decides again the points next to one that changed, unlabeled
// ones only while `absorbing`. Returns the points that changed.
std::size_t settle(std::span<const Eigen::Vector3f> positions, const Grower& grower, std::span<const double> limits,
                   bool absorbing, int waves, std::vector<std::uint32_t> open, Output& out) {
  struct Choice {
    std::int32_t region;
    float gap;
    Eigen::Vector2f foot;  // kept only with out.foot
  };
  std::vector<Choice> choice;
  std::vector<std::uint8_t> queued(positions.size(), 0);
  std::vector<std::uint32_t> next;
  std::size_t changed = 0;
  for (int wave = 0; wave < waves && !open.empty(); ++wave) {
    choice.assign(open.size(), {-1, 0.0f, Eigen::Vector2f::Zero()});
    parallel_for(open.size(), [&](std::size_t o) {
      const std::uint32_t i = open[o];
      const Eigen::Vector3d x = at(positions, i);
      const std::int32_t own = out.region[i];
      double best = own >= 0 ? out.gap[i] : std::numeric_limits<double>::infinity();
      for (const std::uint32_t j : grower.adjacency()(i)) {
        const std::int32_t r = out.region[j];
        if (r < 0 || r == own || r == choice[o].region) continue;
        // With feet kept, the projection starts at the neighbour's foot on that surface: no
        // global search, and the foot comes with it.
        const Surface& surface = out.regions[r].surface;
        Eigen::Vector2f foot = Eigen::Vector2f::Zero();
        double d;
        if (out.foot.empty()) {
          d = surface.distance(x);
        } else {
          const Projection p = surface.project(x, out.foot[j].cast<double>());
          d = std::abs(p.signed_distance);
          foot = p.parameters.cast<float>();
        }
        if (d >= limits[r]) continue;
        if (d < best || (d == best && choice[o].region >= 0 && r < choice[o].region))
          best = d, choice[o] = {r, static_cast<float>(d), foot};
      }
    }, 64);
    next.clear();
    for (std::size_t o = 0; o < open.size(); ++o) {
      if (choice[o].region < 0) continue;
      const std::uint32_t i = open[o];
      out.region[i] = choice[o].region;
      out.gap[i] = choice[o].gap;
      if (!out.foot.empty()) out.foot[i] = choice[o].foot;
      ++changed;
      for (const std::uint32_t j : grower.adjacency()(i))
        if (!queued[j] && positions[j].allFinite()) queued[j] = 1, next.push_back(j);
    }
    for (const std::uint32_t j : next) queued[j] = 0;
    if (next.empty()) break;
    std::erase_if(next, [&](std::uint32_t j) { return (out.region[j] < 0) != absorbing; });
    open.swap(next);
  }
  return changed;
}

}  // namespace

void grow_regions(std::span<const Eigen::Vector3f> positions, const Normals& normals,
                  const Adjacency& adjacency, std::span<const std::uint8_t> blocked,
                  std::span<const std::uint32_t> seeds, const Params& params, Output& out) {
  const std::size_t n = positions.size();
  const double target = 1.2 * params.sigma;
  FitParams fit_params = region_fit(target);
  const bool spline_allowed =
      std::find(params.kinds.begin(), params.kinds.end(), SurfaceKind::Spline) != params.kinds.end();
  // A span shorter than k_min_span_spacings could bend around an edge within eps0 (a 20 degree
  // crease needs about 4 spacings): the spans a region may have follow its size.
  constexpr double k_min_span_spacings = 40.0;
  // Rounds after one that grew the region by less than this extend it rather than grow it again.
  constexpr double k_extend_below = 0.25;
  const auto span_cap = [&](std::span<const Eigen::Vector3d> points) {
    return std::clamp(static_cast<int>(2.0 * surface_frame(points).scale / (k_min_span_spacings * params.spacing)), 1, 8);
  };
  // Points of dropped attempts: open to growth, but never seeds again (-1 again after the seeds).
  constexpr std::int32_t k_dropped = -2;
  Grower grower(positions, normals, adjacency, blocked, out.region, params.distance, params.angle);
  Grower::Grown grown, trial;
  // Room for every point at once: pages never touched take no memory, and a growing buffer never
  // holds its old and new copies together (1.5 times the largest region's, at the peak).
  for (Grower::Grown* buffer : {&grown, &trial}) buffer->members.reserve(n), buffer->uv.reserve(n);
  std::vector<Eigen::Vector3d> sample_points, sample_normals;
  std::vector<SurfaceKind> promotions;
  std::vector<FitResult> promoted_fits, candidates;
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    if (params.progress && s % 4096 == 0) params.progress(static_cast<double>(s) / static_cast<double>(seeds.size()));
    const std::uint32_t seed = seeds[s];
    if (!grower.open(seed) || out.region[seed] == k_dropped || !positions[seed].allFinite()) continue;
    ++out.seeds_tried;
    grower.set_distance(params.distance);
    const std::vector<std::uint32_t> seed_points = grower.seed_region(seed, params.seed_radius);
    const auto drop = [&](std::span<const std::uint32_t> points) {
      for (const std::uint32_t i : points) out.region[i] = k_dropped;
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
      return 2 * grown.members.size() < params.min_region && 2 * grown.members.size() < 3 * seed_points.size();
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
    // The region's noise, as a multiple of sigma (Params::noise_ceiling): 1 while the last choice
    // among all kinds found one within 1.2 sigma, else the RMS of the best of them. G0 and the
    // target of kinds follow it; a kind chosen against a smaller noise is chosen again. The
    // spline's spans are still chosen against 1.2 sigma: a target that followed the noise would
    // let a spline's RMS, and so the noise, rise with it round after round.
    double noise = 1.0, kind_noise = 1.0, next_noise = 1.0;
    const auto set_noise = [&](double scale) {
      noise = scale;
      grower.set_distance(scale * params.distance);
    };
    const auto choose = [&] {
      candidates.clear();
      const FitResult chosen =
          fit_simplest(sample_points, sample_normals, params.kinds, 0.0, fit_params, &candidates, noise * target);
      kind_noise = noise;
      double best = std::numeric_limits<double>::infinity();
      for (const FitResult& c : candidates)
        if (c.ok) best = std::min(best, c.inlier_rms);
      if (params.noise_ceiling > 1.0 && params.sigma > 0.0 && std::isfinite(best))
        next_noise = best > target ? std::min(best / params.sigma, params.noise_ceiling) : 1.0;
      return chosen;
    };
    const auto grew = [&](std::size_t now, std::size_t was) {
      return static_cast<double>(now) > (1.0 + params.growth_stop) * static_cast<double>(was);
    };
    bool growing = grew(grown.members.size(), seed_points.size());
    bool unverified = false;  // members kept from an earlier surface, not tested against this one
    bool rechosen = false;    // the kind was chosen again on the whole region
    bool simpler = false;     // ... and a simpler one kept
    double gain = std::numeric_limits<double>::infinity();  // the last round's growth, a fraction
    while (growing && iterations < params.max_iterations) {
      const std::size_t before = grown.members.size();
      fit_sample(positions, normals, grown, surface, params.fit_sample, sample_points, sample_normals);
      growing = false;
      // A freeform region stays freeform as it grows (no primitive held its part of it), and its
      // surface is refitted from where it is: far fewer parameter corrections than from a plane.
      // When its spans no longer hold it within the target (1.2x the region's noise), a spline
      // chooses them again. Any region whose noise rose compares every kind again.
      fit_params.spline_max_spans = span_cap(sample_points);
      // A primitive is refitted from where it is while that holds the region within the target
      // (the simplest kind stays the simplest as the region grows within it); when it no longer
      // does, every kind is fitted and the simplest within max(1.25 x the best, the target) is taken.
      FitResult fit;
      bool warm = false;  // refitted from where it was, same kind and spans, within the target
      const bool rechoose = noise > 1.1 * kind_noise;
      if (!rechoose && (is_freeform(surface.kind()) || iterations > 1)) {
        fit = refine_surface(surface, sample_points, fit_params);
        warm = fit.ok && fit.inlier_rms <= noise * target;
      }
      if (rechoose || (!warm && !is_freeform(surface.kind())))
        fit = choose();
      else if (!warm && spline_allowed)
        fit = fit_surface(SurfaceKind::Spline, sample_points, sample_normals, fit_params);
      if (fit.ok) {
        ++iterations;
        if (warm && gain < k_extend_below) {
          // The region's tail: a warm refit after a small gain moves the surface little, so the
          // region is extended from its rim, its members kept untested; it is grown again from the
          // seed once it stops, which gives the final surface's exact region.
          grower.extend(fit.surface, grown);
          surface = fit.surface;
          unverified = true;
          growing = grew(grown.members.size(), before);
        } else {
          grower.grow(fit.surface, seed_points, false, trial);
          if (trial.members.size() >= before) {  // a refit that loses ground is not kept
            surface = fit.surface;
            std::swap(grown, trial);
            unverified = false;
            growing = grew(grown.members.size(), before);
            if (std::abs(next_noise - noise) > 0.05 * noise) {
              set_noise(next_noise);
              growing = true;
            }
          }
        }
        gain = static_cast<double>(grown.members.size()) / static_cast<double>(before) - 1.0;
      }
      if (!growing && unverified) {
        grower.grow(surface, seed_points, false, grown);
        unverified = false;
      }
      // A region whose noise was revised chooses its kind once more when it stops, on all of it: the
      // kind was last chosen on points an earlier surface had selected (a cylinder of 20 m radius on
      // a bowed stereo table). A simpler kind within the tolerance is kept when it holds the region
      // (k_held of its points); its RMS is then the region's noise, and the region grows on with it.
      if (!growing && noise > 1.0 && !rechosen && surface.kind() != SurfaceKind::Plane &&
          iterations < params.max_iterations) {
        rechosen = true;
        fit_sample(positions, normals, grown, surface, params.fit_sample, sample_points, sample_normals);
        const FitResult simplest = choose();
        if (simplest.ok && simplest.surface.kind() < surface.kind()) {
          grower.grow(simplest.surface, seed_points, false, trial);
          ++iterations;
          if (static_cast<double>(trial.members.size()) >= k_held * static_cast<double>(grown.members.size())) {
            surface = simplest.surface;
            std::swap(grown, trial);
            set_noise(std::clamp(simplest.inlier_rms / params.sigma, noise, params.noise_ceiling));
            kind_noise = next_noise = noise;
            simpler = growing = true;
          }
        }
      }
      // A region that stopped may be a strip of a more complex kind that the simpler one fits as
      // well where it has points (a plane along a cylinder of small radius): the more complex kinds
      // are tried, and the first that grows the region is kept. Their fits run side by side. Not
      // after a simpler kind was chosen on the whole region.
      promotions.clear();
      if (!growing && !simpler && iterations < params.max_iterations)
        for (const SurfaceKind kind : params.kinds)
          if (kind > surface.kind()) promotions.push_back(kind);
      promoted_fits.assign(promotions.size(), FitResult{});
      parallel_for(promotions.size(), [&](std::size_t k) {
        promoted_fits[k] = fit_surface(promotions[k], sample_points, sample_normals, fit_params);
      }, 1);
      for (const FitResult& promoted : promoted_fits) {
        if (growing || iterations >= params.max_iterations) break;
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
    if (unverified) grower.grow(surface, seed_points, false, grown);
    if (grown.members.size() < params.min_region) {
      drop(grown.members);
      continue;
    }
    SegmentRegion region;
    region.surface = surface;
    region.tolerance = noise * params.distance;
    region.seed = seed;
    region.iterations = iterations;
    const auto id = static_cast<std::int32_t>(out.regions.size());
    // Distances are not kept per growth (4 bytes a point less in each of the two buffers): one
    // projection from each member's own foot gives them again, converged at once.
    parallel_for(grown.members.size(), [&](std::size_t m) {
      const std::uint32_t i = grown.members[m];
      const Projection p = surface.project(at(positions, i), grown.uv[m].cast<double>());
      out.region[i] = id;
      out.gap[i] = static_cast<float>(std::abs(p.signed_distance));
      if (!out.foot.empty()) out.foot[i] = p.parameters.cast<float>();
    }, 256);
    out.regions.push_back(region);
  }
  std::replace(out.region.begin(), out.region.end(), k_dropped, -1);
  // The growths' buffers are as large as the largest region: freed before merging needs its own.
  grown = {};
  trial = {};

  // A freeform surface joining two freeform regions chooses its spans again: the larger one's were
  // chosen for its part only; the new spans must hold both within the target (they could bend
  // round an edge between them). A primitive's region joining a freeform one keeps the spans.
  // A primitive, or a spline keeping its spans, is refitted on the probes; new spans are chosen on
  // every m-th point of each region, half of fit_sample at most from each.
  const auto refit_both = [&](const Surface& small, const Surface& large, std::span<const Eigen::Vector3d> probes,
                              std::span<const std::uint32_t> a, std::span<const std::uint32_t> b) {
    if (!is_freeform(small.kind()) || !is_freeform(large.kind()) || !spline_allowed) return refine_surface(large, probes);
    std::vector<Eigen::Vector3d> points;
    double apart2 = 0.0;  // squared distances to their own surfaces
    for (const std::span<const std::uint32_t> members : {a, b}) {
      const std::size_t stride = std::max<std::size_t>(1, 2 * members.size() / params.fit_sample);
      for (std::size_t m = 0; m < members.size(); m += stride) {
        points.push_back(at(positions, members[m]));
        apart2 += double(out.gap[members[m]]) * out.gap[members[m]];
      }
    }
    FitParams both = fit_params;
    both.spline_max_spans = span_cap(points);
    FitResult fit = fit_surface(SurfaceKind::Spline, points, {}, both);
    // Within the target, and within fit_simplest's 25% of the two surfaces apart: on clean data a
    // spline bent round a feature edge holds both within the target, but far worse than they do.
    const double apart = std::sqrt(apart2 / static_cast<double>(std::max<std::size_t>(points.size(), 1)));
    return fit.ok && fit.rms <= target && fit.rms <= 1.25 * apart ? fit : refine_surface(large, probes);
  };
  out.merged = merge_fragments(positions, grower, refit_both, out);

  // Leftovers, then boundaries, in waves: each wave decides its points from the labels before it, so
  // the outcome does not depend on the order of the points. A leftover joins the touching region
  // whose surface is nearest, within absorb_factor x that region's eps0 (G0 only: normals are
  // unreliable exactly there). Then a point that touches another region moves to it when that
  // region's surface is nearer than its own, and within the same limit: growth took, first come,
  // the points of a neighbouring surface within eps0 of its own near their common edge.
  constexpr int k_move_waves = 8;
  std::vector<std::uint32_t> open;
  for (std::uint32_t i = 0; i < n; ++i)
    if (out.region[i] < 0 && positions[i].allFinite()) open.push_back(i);
  std::vector<double> absorb_limits;
  for (const SegmentRegion& region : out.regions) absorb_limits.push_back(params.absorb_factor * region.tolerance);
  out.absorbed = settle(positions, grower, absorb_limits, true, params.absorb_waves, std::move(open), out);
  open.clear();
  for (std::uint32_t i = 0; i < n; ++i)
    if (const std::int32_t r = out.region[i]; r >= 0)
      for (const std::uint32_t j : adjacency(i))
        if (out.region[j] >= 0 && out.region[j] != r) {
          open.push_back(i);
          break;
        }
  out.moved = settle(positions, grower, absorb_limits, false, k_move_waves, std::move(open), out);
  if (params.progress) params.progress(1.0);
}

std::size_t region_statistics(std::span<const std::int32_t> region, std::span<const float> gap,
                              std::span<SegmentRegion> regions) {
  std::vector<double> sum2(regions.size(), 0.0);
  for (SegmentRegion& r : regions) r.points = 0, r.max_error = 0.0;
  std::size_t unassigned = 0;
  for (std::size_t i = 0; i < region.size(); ++i) {
    const std::int32_t r = region[i];
    if (r < 0) {
      ++unassigned;
      continue;
    }
    ++regions[r].points;
    sum2[r] += double(gap[i]) * gap[i];
    regions[r].max_error = std::max(regions[r].max_error, double(gap[i]));
  }
  for (std::size_t r = 0; r < regions.size(); ++r)
    regions[r].rms = std::sqrt(sum2[r] / static_cast<double>(std::max<std::size_t>(regions[r].points, 1)));
  return unassigned;
}

}  // namespace scanfit::growth
