#include "growth.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>

#include "scanfit/core/parallel.h"
#include "scanfit/fitting/primitive_fit.h"
#include "scanfit/neighbors/graph.h"
#include "scanfit/neighbors/kdtree.h"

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
  bool blocked(std::uint32_t j) const { return !blocked_.empty() && blocked_[j]; }
  Eigen::Vector3d normal(std::uint32_t j) const { return normals_(j); }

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

// Waves of reassignment of `open` points to the touching region (own included) whose surface is
// nearest and within `limits[r]` of region r: an unlabeled point joins one, a labeled one moves to
// a nearer one (ties to the lower id, its own region first); with `angle`, only to a surface within
// that angle of the point's normal. Each wave decides its points from the labels before it; the
// next wave decides again the points next to one that changed, unlabeled ones only while
// `absorbing`. Returns the points that changed.
std::size_t settle(std::span<const Eigen::Vector3f> positions, const Grower& grower, std::span<const double> limits,
                   double angle, bool absorbing, int waves, std::vector<std::uint32_t> open, Output& out) {
  // G1 as well where asked, but not at blocked points: their normals straddle the crease.
  const double cos_angle = angle > 0.0 ? std::cos(std::min(angle, std::numbers::pi / 2.0)) : -1.0;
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
      const bool test_normal = cos_angle > -1.0 && !grower.blocked(i);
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
        if (out.foot.empty() && !test_normal) {
          d = surface.distance(x);
        } else {
          const Projection p = out.foot.empty() ? surface.project(x) : surface.project(x, out.foot[j].cast<double>());
          d = std::abs(p.signed_distance);
          foot = p.parameters.cast<float>();
          if (test_normal && !(std::abs(p.normal.dot(grower.normal(i))) >= cos_angle)) continue;  // NaN fails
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

// Points of dropped attempts: open to growth, but never seeds again (-1 again after the seeds).
constexpr std::int32_t k_dropped = -2;
// A span shorter than k_min_span_spacings could bend around an edge within eps0 (a 20 degree
// crease needs about 4 spacings): the spans a region chooses follow its size (the PCL table scene's
// regions at 30: the table 74k points, not 104k).
constexpr double k_min_span_spacings = 40.0;
// A spline fitted over two regions that merge has spans at least this long: at 20 spacings
// fandisk's regions merged across 48 of its feature edges; the merged sheet of `generate hood`
// needs spans of 30 spacings or shorter (at 40 it stays in pieces).
constexpr double k_min_merged_span_spacings = 30.0;
// A refined spline's spans (refine_spans()) may be this short, and hold this many control points at
// most: its parameter correction solves a dense system of 3 unknowns a control point.
constexpr double k_min_refined_span_spacings = 10.0;
constexpr int k_max_refined_controls = 256;
// Points a control point in a refined spline's fit sample, at least (fit_sample's limit rises with
// them): with fewer, parameter correction on noisy points leaves spans that their points do not
// determine (a 16 x 9 spline on 9 points a control point: 3 mm off between them; on 37, 0.25 at most).
constexpr std::size_t k_sample_per_control = 32;
// Rounds after one that grew the region by less than this extend it rather than grow it again.
constexpr double k_extend_below = 0.25;

// One seed's attempt at a region: its surface, the noise its tolerances follow, and where its
// refit-and-regrow rounds stand. The region's points are the solver's `grown_`.
struct Attempt {
  std::uint32_t seed = 0;
  std::vector<std::uint32_t> seed_points;  // the seed region: every growth but an extension starts from it
  Surface surface;
  int iterations = 1;
  // Of the iterations, rounds that extended the region from its rim by more than growth_stop: they
  // cost the new points and a fit of the sample, and a large smooth region takes many of them.
  int extensions = 0;
  // The region's noise, as a multiple of sigma (Params::noise_ceiling): 1 while the last choice
  // among all kinds found one within 1.2 sigma, else the RMS of the best of them. G0 and the
  // target of kinds follow it; a kind chosen against a smaller noise is chosen again. The
  // spline's spans are still chosen against 1.2 sigma: a target that followed the noise would
  // let a spline's RMS, and so the noise, rise with it round after round.
  double noise = 1.0;
  double kind_noise = 1.0;  // the noise the kind was last chosen against
  double next_noise = 1.0;  // the noise the last choice among all kinds measured
  bool growing = false;     // the last round grew the region (or revised its noise): another round
  bool unverified = false;  // members kept from an earlier surface, not tested against this one
  bool rechosen = false;    // the kind was chosen again on the whole region
  bool refined = false;     // a spline's spans were refined (refine_spans())
  bool simpler = false;     // ... and a simpler one kept
  double gain = std::numeric_limits<double>::infinity();  // the last round's growth, a fraction
};

// The regions as fragment merging sees them: each one's points, the regions it touches (with
// repeats), and the region it joined (union-find).
struct Fragments {
  std::vector<std::vector<std::uint32_t>> members;
  std::vector<std::vector<std::int32_t>> touching;
  std::vector<std::vector<std::int32_t>> near;  // not touching, but near (add_near_regions())
  std::vector<std::int32_t> root;
  std::vector<std::uint8_t> grew;  // took another one in: its points are placed on the refitted surface

  std::int32_t find(std::int32_t r) {
    while (root[r] != r) r = root[r] = root[root[r]];
    return r;
  }
};

// A freeform surface's control points (none for a primitive), without copying the spline.
std::size_t control_count(const Surface& surface) {
  if (surface.kind() == SurfaceKind::Spline) return surface.as<SplineSurface>().control().size();
  return surface.kind() == SurfaceKind::Bezier ? 16 : 0;
}

// The length of a spline's spans: the shorter of its two middle spans' chords.
double span_length(const SplineSurface& spline) {
  const double du = 0.5 / spline.spans_u(), dv = 0.5 / spline.spans_v();
  return std::min((spline.point(0.5 + du, 0.5) - spline.point(0.5 - du, 0.5)).norm(),
                  (spline.point(0.5, 0.5 + dv) - spline.point(0.5, 0.5 - dv)).norm());
}

// Every m-th of `points`, m = max(1, size / limit): the probes of a region's fit.
std::vector<std::uint32_t> thinned(std::span<const std::uint32_t> points, std::size_t limit) {
  const std::size_t stride = std::max<std::size_t>(1, points.size() / limit);
  std::vector<std::uint32_t> sample;
  for (std::size_t m = 0; m < points.size(); m += stride) sample.push_back(points[m]);
  return sample;
}

// The whole growth of grow_regions(), one seed at a time, then fragment merging, absorption and
// boundary settling. One instance per segmentation: the growths' buffers, the fit samples and the
// fit parameters carry from seed to seed.
class RegionGrower {
 public:
  RegionGrower(std::span<const Eigen::Vector3f> positions, const Normals& normals, const Adjacency& adjacency,
               std::span<const std::uint8_t> blocked, const Params& params, Output& out);
  void grow_all(std::span<const std::uint32_t> seeds);

 private:
  void grow_from(std::uint32_t seed);
  bool seed_surface(Attempt& attempt);
  bool stalled(const Attempt& attempt) const;
  bool spent(const Attempt& attempt) const;
  void round(Attempt& attempt);
  void refit(Attempt& attempt, std::size_t before);
  FitResult choose_kind(Attempt& attempt);
  void rechoose_kind(Attempt& attempt);
  void promote(Attempt& attempt);
  void refine_spans(Attempt& attempt);
  std::size_t sample_limit(std::size_t controls) const;
  void keep(const Attempt& attempt);

  std::size_t trial_growth(const Attempt& attempt, const Surface& surface);
  void adopt(Attempt& attempt, const Surface& surface);
  void regrow(const Attempt& attempt);
  void set_noise(Attempt& attempt, double scale);
  void drop(std::span<const std::uint32_t> points);
  bool grew(std::size_t now, std::size_t was) const;
  int span_cap(std::span<const Eigen::Vector3d> points) const;

  std::size_t merge_fragments(bool into_grown);
  Fragments collect_fragments() const;
  void add_near_regions(std::span<const std::uint32_t> rim, Fragments& fragments) const;
  bool join_larger(Fragments& fragments, std::int32_t a, bool into_grown);
  bool meet_tangent(Fragments& fragments, std::int32_t a, std::int32_t b, bool both_freeform) const;
  FitResult refit_pair(const Surface& small, const Surface& large, std::span<const Eigen::Vector3d> probes,
                       std::span<const std::uint32_t> a, std::span<const std::uint32_t> b) const;
  double held(const Surface& surface, std::span<const std::uint32_t> points) const;
  void renumber(Fragments& fragments);

  std::vector<double> absorb_limits() const;
  std::size_t absorb(std::span<const double> limits);
  std::size_t settle_boundaries(std::span<const double> limits);
  std::size_t dissolve_islands(std::span<const double> limits);
  std::size_t release_shrunk_regions();
  std::vector<std::size_t> region_sizes() const;
  void drop_empty_regions();

  std::span<const Eigen::Vector3f> positions_;
  const Normals& normals_;
  const Adjacency& adjacency_;
  const Params& params_;
  Output& out_;
  const double target_;  // 1.2 sigma: the RMS a region's fit should stay within
  FitParams fit_params_;
  const bool spline_allowed_;
  const bool plane_allowed_;
  Grower grower_;
  Grower::Grown grown_, trial_;  // the attempt's region, and the one a trial surface would grow
  std::vector<Eigen::Vector3d> sample_points_, sample_normals_;
  std::vector<SurfaceKind> promotions_;
  std::vector<FitResult> promoted_fits_, kind_fits_;
  std::vector<std::uint8_t> took_in_;  // by region: it took another in at the last merge_fragments()
};

RegionGrower::RegionGrower(std::span<const Eigen::Vector3f> positions, const Normals& normals, const Adjacency& adjacency,
                           std::span<const std::uint8_t> blocked, const Params& params, Output& out)
    : positions_(positions),
      normals_(normals),
      adjacency_(adjacency),
      params_(params),
      out_(out),
      target_(1.2 * params.sigma),
      fit_params_(region_fit(target_)),
      spline_allowed_(std::find(params.kinds.begin(), params.kinds.end(), SurfaceKind::Spline) != params.kinds.end()),
      plane_allowed_(std::find(params.kinds.begin(), params.kinds.end(), SurfaceKind::Plane) != params.kinds.end()),
      grower_(positions, normals, adjacency, blocked, out.region, params.distance, params.angle) {
  // Room for every point at once: pages never touched take no memory, and a growing buffer never
  // holds its old and new copies together (1.5 times the largest region's, at the peak).
  for (Grower::Grown* buffer : {&grown_, &trial_})
    buffer->members.reserve(positions.size()), buffer->uv.reserve(positions.size());
}

void RegionGrower::grow_all(std::span<const std::uint32_t> seeds) {
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    if (params_.progress && s % 4096 == 0) params_.progress(static_cast<double>(s) / static_cast<double>(seeds.size()));
    const std::uint32_t seed = seeds[s];
    if (!grower_.open(seed) || out_.region[seed] == k_dropped || !positions_[seed].allFinite()) continue;
    grow_from(seed);
  }
  std::replace(out_.region.begin(), out_.region.end(), k_dropped, -1);
  // The growths' buffers are as large as the largest region: freed before merging needs its own.
  grown_ = {};
  trial_ = {};
  // A fragment tried before two larger regions joined may join their union: once more, into the
  // regions that took others in.
  out_.merged = merge_fragments(false);
  if (out_.merged > 0) out_.merged += merge_fragments(true);
  const std::vector<double> limits = absorb_limits();
  out_.absorbed = absorb(limits);
  out_.moved = settle_boundaries(limits);
  out_.moved += dissolve_islands(limits);
  if (release_shrunk_regions() > 0) out_.absorbed += absorb(limits);
  drop_empty_regions();
  if (params_.progress) params_.progress(1.0);
}

// An attempt from `seed`: its first surface, then rounds until the region stops growing; kept when
// it reaches min_region, else dropped.
void RegionGrower::grow_from(std::uint32_t seed) {
  ++out_.seeds_tried;
  grower_.set_distance(params_.distance);
  Attempt attempt{.seed = seed, .seed_points = grower_.seed_region(seed, params_.seed_radius)};
  if (!seed_surface(attempt)) return;
  attempt.growing = grew(grown_.members.size(), attempt.seed_points.size());
  while (attempt.growing && !spent(attempt)) round(attempt);
  if (attempt.unverified) regrow(attempt);
  if (grown_.members.size() < params_.min_region) {
    drop(grown_.members);
    return;
  }
  keep(attempt);
}

// The seed region's plane and the region it grows; false, its points dropped, where the attempt
// ends there. Edge bands and corners: the seed's plane holds no more than the seed region there,
// and refits would not make a region of it; dropping them at once keeps the many late seeds cheap.
// A plane that grew on a small curved feature (G1 stops it within a few spacings) gets its refits.
// A seed region on a surface curved across it (a fillet a few seed radii wide) is steeper than G1
// allows at its rim: the simplest primitive of the seed region gets one growth before the drop.
bool RegionGrower::seed_surface(Attempt& attempt) {
  if (attempt.seed_points.size() < 6) {
    drop(attempt.seed_points);
    return false;
  }
  std::vector<Eigen::Vector3d> seed_xyz;
  for (const std::uint32_t i : attempt.seed_points) seed_xyz.push_back(at(positions_, i));
  const FitResult initial = fit_surface(SurfaceKind::Plane, seed_xyz);
  if (!initial.ok) {
    drop(attempt.seed_points);
    return false;
  }
  attempt.surface = initial.surface;
  grower_.grow(attempt.surface, attempt.seed_points, true, grown_);
  if (stalled(attempt)) {
    const FitResult curved = fit_simplest(seed_xyz, {}, k_seed_kinds, 0.0, fit_params_, nullptr, target_);
    if (curved.ok && curved.surface.kind() != SurfaceKind::Plane) {
      attempt.surface = curved.surface;
      regrow(attempt);
    }
  }
  if (stalled(attempt)) {
    drop(attempt.seed_points);  // all of it, as when the plane stalled: a curved kind's growth holds less
    drop(grown_.members);
    return false;
  }
  return true;
}

bool RegionGrower::stalled(const Attempt& attempt) const {
  const std::size_t grown = grown_.members.size();
  return 2 * grown < params_.min_region && 2 * grown < 3 * attempt.seed_points.size();
}

// Rounds other than extensions are counted against max_iterations; all rounds against
// k_most_rounds times it, so that a growth_stop near 0 cannot make a region take a round a point.
bool RegionGrower::spent(const Attempt& attempt) const {
  constexpr int k_most_rounds = 8;
  return attempt.iterations - attempt.extensions >= params_.max_iterations ||
         attempt.iterations >= k_most_rounds * params_.max_iterations;
}

// One round: the surface refitted on a sample of the region and the region grown on it; where it
// stopped, a simpler kind on all of it, or a more complex one.
void RegionGrower::round(Attempt& attempt) {
  const std::size_t before = grown_.members.size();
  fit_sample(positions_, normals_, grown_, attempt.surface, sample_limit(control_count(attempt.surface)), sample_points_,
             sample_normals_);
  attempt.growing = false;
  refit(attempt, before);
  if (!attempt.growing && attempt.unverified) {
    regrow(attempt);
    attempt.unverified = false;
  }
  rechoose_kind(attempt);
  promote(attempt);
  refine_spans(attempt);
}

// fit_sample, or k_sample_per_control points a control point of a surface with more.
std::size_t RegionGrower::sample_limit(std::size_t controls) const {
  return std::max(params_.fit_sample, k_sample_per_control * controls);
}

// A freeform region stays freeform as it grows (no primitive held its part of it), and its surface
// is refitted from where it is: far fewer parameter corrections than from a plane. When its spans
// no longer hold it within the target (1.2x the region's noise), a spline chooses them again. A
// primitive is refitted from where it is while that holds the region within the target (the
// simplest kind stays the simplest as the region grows within it); when it no longer does, every
// kind is fitted and the simplest within max(1.25 x the best, the target) is taken. Any region
// whose noise rose compares every kind again.
void RegionGrower::refit(Attempt& attempt, std::size_t before) {
  fit_params_.spline_max_spans = span_cap(sample_points_);
  FitResult fit;
  bool warm = false;  // refitted from where it was, same kind and spans, within the target
  const bool rechoose = attempt.noise > 1.1 * attempt.kind_noise;
  const bool freeform = is_freeform(attempt.surface.kind());
  if (!rechoose && (freeform || attempt.iterations > 1)) {
    fit = refine_surface(attempt.surface, sample_points_, fit_params_);
    warm = fit.ok && fit.inlier_rms <= attempt.noise * target_;
  }
  if (rechoose || (!warm && !freeform))
    fit = choose_kind(attempt);
  else if (!warm && spline_allowed_)
    fit = fit_surface(SurfaceKind::Spline, sample_points_, sample_normals_, fit_params_);
  if (!fit.ok) return;
  ++attempt.iterations;
  if (warm && attempt.gain < k_extend_below) {
    // The region's tail: a warm refit after a small gain moves the surface little, so the region
    // is extended from its rim, its members kept untested; it is grown again from the seed once
    // it stops, which gives the final surface's exact region.
    grower_.extend(fit.surface, grown_);
    attempt.surface = fit.surface;
    attempt.unverified = true;
    attempt.growing = grew(grown_.members.size(), before);
    if (attempt.growing) ++attempt.extensions;
  } else if (trial_growth(attempt, fit.surface) >= before) {  // a refit that loses ground is not kept
    adopt(attempt, fit.surface);
    attempt.unverified = false;
    attempt.growing = grew(grown_.members.size(), before);
    if (std::abs(attempt.next_noise - attempt.noise) > 0.05 * attempt.noise) {
      set_noise(attempt, attempt.next_noise);
      attempt.growing = true;
    }
  }
  attempt.gain = static_cast<double>(grown_.members.size()) / static_cast<double>(before) - 1.0;
}

// The simplest kind within the target on the sample (fit_simplest); the noise the best of all
// kinds measures becomes the next one.
FitResult RegionGrower::choose_kind(Attempt& attempt) {
  const double floor = attempt.noise * target_;
  attempt.kind_noise = attempt.noise;
  // A plane within the target is what fit_simplest would choose (the simplest kind within it), and
  // at the region's first noise the best of all kinds then sets the next noise to 1 as well: the
  // other kinds' fits, most of the cost of the many small regions of clutter, are not needed.
  if (plane_allowed_ && attempt.noise <= 1.0 && sample_points_.size() <= k_kind_selection_points) {
    // fit_simplest's own change to the parameters (a spline's target) does not reach a plane.
    FitResult plane = fit_surface(SurfaceKind::Plane, sample_points_, sample_normals_, fit_params_);
    if (plane.ok && plane.inlier_rms <= floor) {
      if (params_.noise_ceiling > 1.0 && params_.sigma > 0.0) attempt.next_noise = 1.0;
      return plane;
    }
  }
  kind_fits_.clear();
  const FitResult chosen =
      fit_simplest(sample_points_, sample_normals_, params_.kinds, 0.0, fit_params_, &kind_fits_, floor);
  double best = std::numeric_limits<double>::infinity();
  for (const FitResult& fit : kind_fits_)
    if (fit.ok) best = std::min(best, fit.inlier_rms);
  if (params_.noise_ceiling > 1.0 && params_.sigma > 0.0 && std::isfinite(best))
    attempt.next_noise = best > target_ ? std::min(best / params_.sigma, params_.noise_ceiling) : 1.0;
  return chosen;
}

// A region whose noise was revised, or whose spline was refined, chooses its kind once more when it
// stops, on all of it: the kind was last chosen on points an earlier surface had selected (a
// cylinder of 20 m radius on a bowed stereo table; a spline promoted on a wall's strip beside a
// window, then refined over the wall). A simpler kind within the tolerance is kept when it holds the region (k_held of
// its points); its RMS is then the region's noise, and the region grows on with it.
void RegionGrower::rechoose_kind(Attempt& attempt) {
  if (attempt.growing || !(attempt.noise > 1.0 || attempt.refined) || attempt.rechosen ||
      attempt.surface.kind() == SurfaceKind::Plane || spent(attempt))
    return;
  attempt.rechosen = true;
  fit_sample(positions_, normals_, grown_, attempt.surface, params_.fit_sample, sample_points_, sample_normals_);
  const FitResult simplest = choose_kind(attempt);
  if (!simplest.ok || !(simplest.surface.kind() < attempt.surface.kind())) return;
  const std::size_t held_points = trial_growth(attempt, simplest.surface);
  ++attempt.iterations;
  if (static_cast<double>(held_points) >= k_held * static_cast<double>(grown_.members.size())) {
    adopt(attempt, simplest.surface);
    set_noise(attempt, std::clamp(simplest.inlier_rms / params_.sigma, attempt.noise, params_.noise_ceiling));
    attempt.kind_noise = attempt.next_noise = attempt.noise;
    attempt.simpler = attempt.growing = true;
  }
}

// A region that stopped may be a strip of a more complex kind that the simpler one fits as well
// where it has points (a plane along a cylinder of small radius): the more complex kinds are tried,
// and the first that grows the region is kept. Their fits run side by side. Not after a simpler
// kind was chosen on the whole region.
void RegionGrower::promote(Attempt& attempt) {
  // Not a region under half of min_region: it is dropped unless it grows past min_region, and a
  // more complex kind fitted to so few points grows it by their noise if at all (the table scene
  // spent 7.4 of its 11.6 s of growth on 1,943 attempts that ended under min_region, most of it in
  // promotions; 3.6 s without them, for one region fewer and 0.2% more of the points unassigned).
  if (attempt.growing || attempt.simpler || spent(attempt) || 2 * grown_.members.size() < params_.min_region) return;
  promotions_.clear();
  for (const SurfaceKind kind : params_.kinds)
    if (kind > attempt.surface.kind()) promotions_.push_back(kind);
  promoted_fits_.assign(promotions_.size(), FitResult{});
  parallel_for(
      promotions_.size(),
      [&](std::size_t k) { promoted_fits_[k] = fit_surface(promotions_[k], sample_points_, sample_normals_, fit_params_); },
      1);
  for (const FitResult& promoted : promoted_fits_) {
    if (attempt.growing || spent(attempt)) break;
    if (!promoted.ok) continue;
    const std::size_t grown_points = trial_growth(attempt, promoted.surface);
    ++attempt.iterations;
    if (grew(grown_points, grown_.members.size())) {
      adopt(attempt, promoted.surface);
      attempt.growing = true;
    }
  }
}

// A freeform region that stopped may have stopped where its spans no longer follow the surface at
// its rim: the fit holds the region within the target on average, least squares leaves its largest
// errors at the rim, and the rim is where growth goes on. Its spans are refined (half as many again
// each way, from its points' feet) while that grows the region; a split is left to where the data
// break G0 or G1. Not a region whose noise rose (Attempt::noise): no kind held it at the scan's
// noise, so its misfit is noise of its own, which finer spans would follow (a stereo table's bow).
void RegionGrower::refine_spans(Attempt& attempt) {
  if (attempt.growing || attempt.noise > 1.0 || !spline_allowed_ || !is_freeform(attempt.surface.kind()) || spent(attempt))
    return;
  const SplineSurface spline = as_spline(attempt.surface);
  const int longest = std::max(
      1, static_cast<int>(2.0 * surface_frame(sample_points_).scale / (k_min_refined_span_spacings * params_.spacing)));
  const int su = std::min(longest, spline.spans_u() + (spline.spans_u() + 1) / 2);
  const int sv = std::min(longest, spline.spans_v() + (spline.spans_v() + 1) / 2);
  const std::size_t controls = static_cast<std::size_t>(su + 3) * static_cast<std::size_t>(sv + 3);
  if ((su == spline.spans_u() && sv == spline.spans_v()) || controls > k_max_refined_controls) return;
  if (grown_.members.size() < k_sample_per_control * controls) return;
  fit_sample(positions_, normals_, grown_, attempt.surface, sample_limit(controls), sample_points_, sample_normals_);
  const FitResult fit = refit_with_spans(attempt.surface, sample_points_, su, sv, fit_params_);
  ++attempt.iterations;
  // The refined spline must hold the region within the target (at the scan's noise), and pay as
  // fit_spline()'s refinements do (refinement_pays()). A plane's region a spline took (a wall
  // beside a window) would otherwise bend into what stopped it.
  if (!fit.ok || !(fit.inlier_rms <= target_)) return;
  std::vector<double> before(sample_points_.size());
  parallel_for(
      sample_points_.size(),
      [&](std::size_t k) {
        const double d = attempt.surface.project(sample_points_[k]).signed_distance;
        before[k] = d * d;
      },
      64);
  const double n = static_cast<double>(sample_points_.size());
  const double rms_before = std::sqrt(std::accumulate(before.begin(), before.end(), 0.0) / n);
  const auto added = static_cast<double>(controls - spline.control().size());
  if (!refinement_pays(rms_before, fit.rms, added, sample_points_.size())) return;
  if (grew(trial_growth(attempt, fit.surface), grown_.members.size())) {
    adopt(attempt, fit.surface);
    attempt.growing = attempt.refined = true;
  }
}

// The attempt becomes the next region. Distances are not kept per growth (4 bytes a point less in
// each of the two buffers): one projection from each member's own foot gives them again,
// converged at once.
void RegionGrower::keep(const Attempt& attempt) {
  SegmentRegion region;
  region.surface = attempt.surface;
  region.tolerance = attempt.noise * params_.distance;
  region.seed = attempt.seed;
  region.iterations = attempt.iterations;
  const auto id = static_cast<std::int32_t>(out_.regions.size());
  parallel_for(
      grown_.members.size(),
      [&](std::size_t m) {
        const std::uint32_t i = grown_.members[m];
        const Projection p = attempt.surface.project(at(positions_, i), grown_.uv[m].cast<double>());
        out_.region[i] = id;
        out_.gap[i] = static_cast<float>(std::abs(p.signed_distance));
        if (!out_.foot.empty()) out_.foot[i] = p.parameters.cast<float>();
      },
      256);
  out_.regions.push_back(region);
}

// The region `surface` grows from the attempt's seed region, into trial_; its size.
std::size_t RegionGrower::trial_growth(const Attempt& attempt, const Surface& surface) {
  grower_.grow(surface, attempt.seed_points, false, trial_);
  return trial_.members.size();
}

// The trial's surface and region become the attempt's.
void RegionGrower::adopt(Attempt& attempt, const Surface& surface) {
  attempt.surface = surface;
  std::swap(grown_, trial_);
}

// The attempt's region grown again from its seed region on its own surface: exactly what it holds.
void RegionGrower::regrow(const Attempt& attempt) { grower_.grow(attempt.surface, attempt.seed_points, false, grown_); }

void RegionGrower::set_noise(Attempt& attempt, double scale) {
  attempt.noise = scale;
  grower_.set_distance(scale * params_.distance);
}

void RegionGrower::drop(std::span<const std::uint32_t> points) {
  for (const std::uint32_t i : points) out_.region[i] = k_dropped;
}

bool RegionGrower::grew(std::size_t now, std::size_t was) const {
  return static_cast<double>(now) > (1.0 + params_.growth_stop) * static_cast<double>(was);
}

int RegionGrower::span_cap(std::span<const Eigen::Vector3d> points) const {
  return std::clamp(static_cast<int>(2.0 * surface_frame(points).scale / (k_min_span_spacings * params_.spacing)), 1, 8);
}

// Fragments: growth from one seed can stop short of the end of its surface (G1 on a stretch of
// noisier normals, a narrow band whose first fits were poor), and a later seed then grows the rest
// as a region of its own. In increasing size, a region joins a larger touching (or near:
// add_near_regions()) region when that one's surface, refitted to both (refit_pair()), holds at
// least 95% of each, G0 (each at its own tolerance) and G1 (on every m-th point, at most 256 of the
// smaller and 512 of the larger); the first such touching region in id order; the merged region
// keeps the larger tolerance. Returns the number of regions merged away; ids are compacted in their
// order and the points of the regions that grew are placed on the refitted surface.
std::size_t RegionGrower::merge_fragments(bool into_grown) {
  Fragments fragments = collect_fragments();
  std::vector<std::int32_t> order(out_.regions.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) {
    return fragments.members[a].size() < fragments.members[b].size();
  });
  std::size_t merged = 0;
  for (const std::int32_t a : order)
    if (join_larger(fragments, a, into_grown)) ++merged;
  if (merged == 0) return 0;
  renumber(fragments);
  return merged;
}

Fragments RegionGrower::collect_fragments() const {
  const std::size_t count = out_.regions.size();
  Fragments fragments{.members = std::vector<std::vector<std::uint32_t>>(count),
                      .touching = std::vector<std::vector<std::int32_t>>(count),
                      .near = std::vector<std::vector<std::int32_t>>(count),
                      .root = std::vector<std::int32_t>(count),
                      .grew = std::vector<std::uint8_t>(count, 0)};
  std::vector<std::uint32_t> rim;  // region points next to another region or to none
  for (std::uint32_t i = 0; i < positions_.size(); ++i) {
    const std::int32_t a = out_.region[i];
    if (a < 0) continue;
    fragments.members[a].push_back(i);
    bool on_rim = false;
    for (const std::uint32_t j : adjacency_(i)) {
      const std::int32_t b = out_.region[j];
      if (b >= 0 && b != a) fragments.touching[a].push_back(b);
      on_rim = on_rim || b != a;
    }
    if (on_rim) rim.push_back(i);
  }
  add_near_regions(rim, fragments);
  std::iota(fragments.root.begin(), fragments.root.end(), 0);
  return fragments;
}

// Regions whose rims come within k_bridge_seed_radii seed radii of each other are near: detail that
// stands out of a surface (a ledge along a wall) cuts its growth in two, and the two halves are one
// surface. Near regions join as touching ones do, on the surface of the one that is a primitive:
// not two freeform ones, which a spline refitted to both joins with a free bend across the gap
// that the probes miss (the CGAL ball's panels joined at 18 eps0). Nor regions of fewer than
// k_bridge_points: the halves of a cut surface are regions in their own right, and a small plane's
// test is weak where eps0 is large against it (a CAD sheet's 15-vertex planes joined at 1 eps0).
void RegionGrower::add_near_regions(std::span<const std::uint32_t> rim, Fragments& fragments) const {
  constexpr double k_bridge_seed_radii = 2.0;
  constexpr std::size_t k_bridge_points = 100;
  std::vector<Eigen::Vector3f> points(rim.size());
  for (std::size_t r = 0; r < rim.size(); ++r) points[r] = positions_[rim[r]];
  const KdTree tree(points);
  const auto radius = static_cast<float>(k_bridge_seed_radii * params_.seed_radius);
  const auto bridges = [&](std::int32_t r) {
    return fragments.members[r].size() >= std::max(params_.min_region, k_bridge_points);
  };
  const auto freeform = [&](std::int32_t r) { return is_freeform(out_.regions[r].surface.kind()); };
  std::vector<std::vector<std::uint64_t>> pairs(rim.size());
  parallel_for_chunks(rim.size(), [&](std::size_t begin, std::size_t end) {
    std::vector<Neighbor> found;
    for (std::size_t r = begin; r < end; ++r) {
      const std::int32_t a = out_.region[rim[r]];
      if (!bridges(a)) continue;
      tree.radius_unordered(points[r], radius, found);
      for (const Neighbor& nb : found)
        if (const std::int32_t b = out_.region[rim[nb.index]]; b != a && bridges(b) && !(freeform(a) && freeform(b)))
          pairs[r].push_back(static_cast<std::uint64_t>(a) << 32 | static_cast<std::uint32_t>(b));
      std::sort(pairs[r].begin(), pairs[r].end());
      pairs[r].erase(std::unique(pairs[r].begin(), pairs[r].end()), pairs[r].end());
    }
  });
  std::vector<std::uint64_t> all;
  for (const std::vector<std::uint64_t>& p : pairs) all.insert(all.end(), p.begin(), p.end());
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  for (const std::uint64_t pair : all) fragments.near[pair >> 32].push_back(static_cast<std::int32_t>(pair & 0xffffffffu));
}

// Region `a` joins the first larger touching region whose refitted surface holds both; whether it did.
bool RegionGrower::join_larger(Fragments& fragments, std::int32_t a, bool into_grown) {
  constexpr std::size_t k_probe_small = 256, k_probe_large = 512;
  std::vector<std::pair<std::int32_t, bool>> neighbours;  // (region, only near), touching first
  for (const std::int32_t t : fragments.touching[a]) neighbours.emplace_back(fragments.find(t), false);
  for (const std::int32_t t : fragments.near[a]) neighbours.emplace_back(fragments.find(t), true);
  std::sort(neighbours.begin(), neighbours.end());
  neighbours.erase(std::unique(neighbours.begin(), neighbours.end(), [](auto x, auto y) { return x.first == y.first; }),
                   neighbours.end());
  std::vector<std::uint32_t>& members_a = fragments.members[a];
  const std::vector<std::uint32_t> small = thinned(members_a, k_probe_small);
  for (const auto& [b, only_near] : neighbours) {
    std::vector<std::uint32_t>& members_b = fragments.members[b];
    if (b == a || members_b.size() <= members_a.size() || (into_grown && !took_in_[b])) continue;
    const std::vector<std::uint32_t> large = thinned(members_b, k_probe_large);
    std::vector<Eigen::Vector3d> probes;
    for (const std::uint32_t i : large) probes.push_back(at(positions_, i));
    for (const std::uint32_t i : small) probes.push_back(at(positions_, i));
    SegmentRegion& region_a = out_.regions[a];
    SegmentRegion& region_b = out_.regions[b];
    const bool both_freeform = is_freeform(region_a.surface.kind()) && is_freeform(region_b.surface.kind());
    if (!only_near && is_freeform(region_b.surface.kind()) && !meet_tangent(fragments, a, b, both_freeform)) continue;
    // Across a gap, the primitive's surface (one of them is one): nothing there to bend a spline to.
    const FitResult fit =
        !only_near ? refit_pair(region_a.surface, region_b.surface, probes, members_a, members_b)
                   : refine_surface(is_freeform(region_b.surface.kind()) ? region_a.surface : region_b.surface, probes);
    if (!fit.ok) continue;
    grower_.set_distance(region_a.tolerance);
    if (held(fit.surface, small) < k_held) continue;
    grower_.set_distance(region_b.tolerance);
    if (held(fit.surface, large) < k_held) continue;
    region_b.surface = fit.surface;
    region_b.tolerance = std::max(region_a.tolerance, region_b.tolerance);
    fragments.root[a] = b;
    fragments.grew[b] = 1;
    members_b.insert(members_b.end(), members_a.begin(), members_a.end());
    members_a.clear();
    for (auto* list : {&fragments.touching, &fragments.near})
      (*list)[b].insert((*list)[b].end(), (*list)[a].begin(), (*list)[a].end());
    return true;
  }
  return false;
}

// Two touching regions that a freeform surface is to hold (b's is freeform) are one surface only
// where their surfaces do not meet at a crease: the median angle between their normals at touching
// points within 0.1 rad for two freeform regions, the turn the sharp-edge rule calls a crease
// (1/c, c = 10). Where they meet at an angle, a spline fitted over both bends round the edge, and
// on clean data it can hold both within the target (fandisk's fan surface merged across a 19
// degree edge, within its eps1 of 21 degrees). Not eps1 itself: fits meet less closely than
// points' normals scatter at their rims (the hood's pieces up to 2.3 degrees apart at eps1 = 1
// degree). A primitive fitted to part of a freeform surface meets it less closely still: there the
// limit is eps1, and 0.2 rad at least (fandisk's spline took a cone in across a 29 degree edge, and
// its regions across a crease went 12 -> 51 edges). A primitive's surface refitted to two regions
// cannot bend round an edge, and fits of a primitive's halves may meet at more (the sample's
// fillet: 5.8 degrees): not tested. Every m-th contact, m the largest leaving at least 256.
bool RegionGrower::meet_tangent(Fragments& fragments, std::int32_t a, std::int32_t b, bool both_freeform) const {
  constexpr std::size_t k_contacts = 256;
  // Ids are a pass's old ones until renumber(): b's points may carry the id of a region it took in.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> contacts;
  for (const std::uint32_t i : fragments.members[a])
    for (const std::uint32_t j : adjacency_(i))
      if (const std::int32_t r = out_.region[j]; r >= 0 && fragments.find(r) == b) {
        contacts.emplace_back(i, j);
        break;
      }
  if (contacts.empty()) return true;  // only near: no seam to measure
  const std::size_t stride = std::max<std::size_t>(1, contacts.size() / k_contacts);
  std::vector<double> angles;
  for (std::size_t c = 0; c < contacts.size(); c += stride) {
    const Eigen::Vector3d na = out_.regions[a].surface.project(at(positions_, contacts[c].first)).normal;
    const Eigen::Vector3d nb = out_.regions[b].surface.project(at(positions_, contacts[c].second)).normal;
    angles.push_back(std::acos(std::min(1.0, std::abs(na.dot(nb)))));
  }
  std::nth_element(angles.begin(), angles.begin() + angles.size() / 2, angles.end());
  constexpr double k_crease = 0.1;
  const double limit = both_freeform ? k_crease : std::max(2.0 * k_crease, params_.angle);
  return angles[angles.size() / 2] <= limit;
}

// The larger region's surface refitted to hold both regions. A freeform surface joining two
// freeform regions is fitted again over both with spans as long as its own (its span count was
// chosen for its part only); it must hold both within the target (it could bend round an edge
// between them). A primitive's region joining a freeform one keeps the spans. A primitive,
// or a spline keeping its spans, is refitted on the probes; a freeform pair on every m-th point of
// each region (`a`, `b`), the larger spline's sample_limit() at most from each.
FitResult RegionGrower::refit_pair(const Surface& small, const Surface& large, std::span<const Eigen::Vector3d> probes,
                                   std::span<const std::uint32_t> a, std::span<const std::uint32_t> b) const {
  if (!is_freeform(small.kind()) || !is_freeform(large.kind()) || !spline_allowed_) return refine_surface(large, probes);
  std::vector<Eigen::Vector3d> points;
  double apart2 = 0.0;  // squared distances to their own surfaces
  // Up to the larger's sample from each, and no more than a fit of k_max_refined_controls takes.
  const std::size_t from_each =
      std::min(sample_limit(control_count(large)), k_sample_per_control * k_max_refined_controls / 2);
  for (const std::span<const std::uint32_t> members : {a, b}) {
    const std::size_t stride = std::max<std::size_t>(1, (members.size() + from_each - 1) / from_each);
    for (std::size_t m = 0; m < members.size(); m += stride) {
      points.push_back(at(positions_, members[m]));
      apart2 += double(out_.gap[members[m]]) * out_.gap[members[m]];
    }
  }
  FitParams both = fit_params_;
  both.spline_span_length = std::max(span_length(as_spline(large)), k_min_merged_span_spacings * params_.spacing);
  both.spline_max_spans = k_max_refined_controls / 4 - 3;
  both.spline_points_per_control = k_sample_per_control;
  const FitResult fit = fit_surface(SurfaceKind::Spline, points, {}, both);
  // Within the target, and within fit_simplest's 25% of the two surfaces apart: on clean data a
  // spline bent round a feature edge holds both within the target, but far worse than they do.
  const double apart = std::sqrt(apart2 / static_cast<double>(std::max<std::size_t>(points.size(), 1)));
  return fit.ok && fit.rms <= target_ && fit.rms <= 1.25 * apart ? fit : refine_surface(large, probes);
}

// The fraction of `points` G0 and G1 compatible with `surface` (G1 too: a patch bent around an
// edge can hold two faces within eps0, but not their normals).
double RegionGrower::held(const Surface& surface, std::span<const std::uint32_t> points) const {
  std::vector<std::uint8_t> in(points.size());
  parallel_for(
      points.size(),
      [&](std::size_t q) {
        Eigen::Vector2f foot;
        float gap = 0.0f;
        in[q] = grower_.compatible(surface, points[q], nullptr, foot, gap);
      },
      16);
  return static_cast<double>(std::count(in.begin(), in.end(), 1)) /
         static_cast<double>(std::max<std::size_t>(points.size(), 1));
}

// Ids compacted in their order; the points of the regions that took others in placed on their
// refitted surfaces.
void RegionGrower::renumber(Fragments& fragments) {
  const std::size_t count = out_.regions.size();
  std::vector<std::int32_t> new_id(count, -1);
  std::vector<SegmentRegion> kept;
  for (std::size_t r = 0; r < count; ++r)
    if (fragments.find(static_cast<std::int32_t>(r)) == static_cast<std::int32_t>(r)) {
      new_id[r] = static_cast<std::int32_t>(kept.size());
      kept.push_back(out_.regions[r]);
    }
  for (std::int32_t& r : out_.region)
    if (r >= 0) r = new_id[fragments.find(r)];
  out_.regions = std::move(kept);
  took_in_.assign(out_.regions.size(), 0);
  std::vector<std::uint8_t> seen(positions_.size(), 0);
  for (std::size_t r = 0; r < count; ++r)
    if (fragments.grew[r] && new_id[r] >= 0) {
      took_in_[new_id[r]] = 1;
      place_region(positions_, adjacency_, out_.regions[new_id[r]].surface, new_id[r], fragments.members[r], seen, out_);
    }
}

// Leftovers, then boundaries, settle in waves (settle()) within absorb_factor x each region's eps0.
std::vector<double> RegionGrower::absorb_limits() const {
  std::vector<double> limits;
  for (const SegmentRegion& region : out_.regions) limits.push_back(params_.absorb_factor * region.tolerance);
  return limits;
}

// A leftover joins the touching region whose surface is nearest, within its limit (G0 only:
// normals are unreliable exactly there).
std::size_t RegionGrower::absorb(std::span<const double> limits) {
  std::vector<std::uint32_t> open;
  for (std::uint32_t i = 0; i < positions_.size(); ++i)
    if (out_.region[i] < 0 && positions_[i].allFinite()) open.push_back(i);
  return settle(positions_, grower_, limits, params_.absorb_angle, true, params_.absorb_waves, std::move(open), out_);
}

// A point that touches another region moves to it when that region's surface is nearer than its
// own, and within the same limit: growth took, first come, the points of a neighbouring surface
// within eps0 of its own near their common edge.
std::size_t RegionGrower::settle_boundaries(std::span<const double> limits) {
  constexpr int k_move_waves = 8;
  std::vector<std::uint32_t> open;
  for (std::uint32_t i = 0; i < positions_.size(); ++i)
    if (const std::int32_t r = out_.region[i]; r >= 0)
      for (const std::uint32_t j : adjacency_(i))
        if (out_.region[j] >= 0 && out_.region[j] != r) {
          open.push_back(i);
          break;
        }
  return settle(positions_, grower_, limits, params_.absorb_angle, false, k_move_waves, std::move(open), out_);
}

// A point more than half of whose neighbours lie in one other region joins it when that region's
// surface holds it within its limit. Along a tangent join the two surfaces part by less than the
// noise over a band, where the nearest surface is the noise's choice: settle_boundaries() leaves
// specks of one region in the other (on the 1M panel up to 2.6 mm into the fillet, where its
// cylinder and the flange's plane are 0.11 mm apart, and stitching measured that as their gap).
// Each wave decides from the labels before it, so the result does not depend on the order.
std::size_t RegionGrower::dissolve_islands(std::span<const double> limits) {
  constexpr int k_waves = 4;
  std::size_t changed = 0;
  struct Move {
    std::int32_t region = -1;
    float gap = 0.0f;
    Eigen::Vector2f foot = Eigen::Vector2f::Zero();  // kept only with out.foot
  };
  std::vector<Move> move(positions_.size());
  for (int wave = 0; wave < k_waves; ++wave) {
    parallel_for(
        positions_.size(),
        [&](std::size_t p) {
          const auto i = static_cast<std::uint32_t>(p);
          move[i] = {};
          const std::int32_t own = out_.region[i];
          if (own < 0) return;
          std::array<std::pair<std::int32_t, int>, 16> counts{};
          int kinds = 0, total = 0;
          for (const std::uint32_t j : adjacency_(i)) {
            if (j == i) continue;
            ++total;
            const std::int32_t r = out_.region[j];
            if (r < 0 || r == own) continue;
            int k = 0;
            while (k < kinds && counts[k].first != r) ++k;
            if (k == kinds) {
              if (kinds == static_cast<int>(counts.size())) continue;
              counts[kinds++] = {r, 0};
            }
            ++counts[k].second;
          }
          for (int k = 0; k < kinds; ++k) {
            if (2 * counts[k].second <= total) continue;
            const Projection foot = out_.regions[counts[k].first].surface.project(at(positions_, i));
            const double d = std::abs(foot.signed_distance);
            if (d < limits[counts[k].first])
              move[i] = {counts[k].first, static_cast<float>(d), foot.parameters.cast<float>()};
          }
        },
        256);
    std::size_t moved = 0;
    for (std::uint32_t i = 0; i < positions_.size(); ++i) {
      if (move[i].region < 0) continue;
      out_.region[i] = move[i].region;
      out_.gap[i] = move[i].gap;
      if (!out_.foot.empty()) out_.foot[i] = move[i].foot;
      ++moved;
    }
    changed += moved;
    if (moved == 0) break;
  }
  return changed;
}

// Regions that settling left under min_region (a region cut down to a few points along another's
// edge: whether one survives depends on the order growth met the edge, so on the points' order)
// give their points up; absorb() then gives each to a touching region that holds it, or none.
std::size_t RegionGrower::release_shrunk_regions() {
  const std::vector<std::size_t> count = region_sizes();
  std::size_t released = 0;
  for (std::size_t i = 0; i < out_.region.size(); ++i) {
    std::int32_t& r = out_.region[i];
    if (r < 0 || count[r] >= params_.min_region) continue;
    r = -1;
    out_.gap[i] = 0.0f;
    if (!out_.foot.empty()) out_.foot[i] = Eigen::Vector2f::Zero();
    ++released;
  }
  return released;
}

std::vector<std::size_t> RegionGrower::region_sizes() const {
  std::vector<std::size_t> count(out_.regions.size(), 0);
  for (const std::int32_t r : out_.region)
    if (r >= 0) ++count[r];
  return count;
}

// Regions that dissolve_islands() or release_shrunk_regions() took every point of (slivers along
// another's edge) are gone; the ids of the rest are compacted in their order.
void RegionGrower::drop_empty_regions() {
  const std::vector<std::size_t> count = region_sizes();
  if (std::find(count.begin(), count.end(), 0u) == count.end()) return;
  std::vector<std::int32_t> new_id(out_.regions.size(), -1);
  std::vector<SegmentRegion> kept;
  for (std::size_t r = 0; r < out_.regions.size(); ++r)
    if (count[r] > 0) {
      new_id[r] = static_cast<std::int32_t>(kept.size());
      kept.push_back(std::move(out_.regions[r]));
    }
  for (std::int32_t& r : out_.region)
    if (r >= 0) r = new_id[r];
  out_.regions = std::move(kept);
}

}  // namespace

void grow_regions(std::span<const Eigen::Vector3f> positions, const Normals& normals, const Adjacency& adjacency,
                  std::span<const std::uint8_t> blocked, std::span<const std::uint32_t> seeds, const Params& params,
                  Output& out) {
  RegionGrower(positions, normals, adjacency, blocked, params, out).grow_all(seeds);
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
