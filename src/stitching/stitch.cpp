#include "scanfit/stitching/stitch.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <string>
#include <tuple>
#include <utility>

#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/fitting/bezier.h"
#include "scanfit/fitting/primitive_fit.h"
#include "scanfit/fitting/spline.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/neighbors/scan_context.h"

namespace scanfit {
namespace {

struct PairGap {
  double gap = 0.0;
  double angle = 0.0;
};

// The pair's meeting point nearest p: both surfaces' feet there, and their gap and angle.
struct Meeting {
  std::array<Projection, 2> foot;
  PairGap gap;
};

Meeting meeting_at(const Surface& a, const Surface& b, const Eigen::Vector3d& p, double radius) {
  const std::array<const Surface*, 2> both{&a, &b};
  const Eigen::Vector3d x = meeting_point(both, p, radius);
  const Projection pa = a.project(x), pb = b.project(x);
  return {{pa, pb},
          {std::abs(pa.signed_distance) + std::abs(pb.signed_distance),
           std::acos(std::clamp(std::abs(pa.normal.dot(pb.normal)), 0.0, 1.0))}};
}

// The pair's figures from its gaps along the boundary.
Continuity summarize(std::span<const PairGap> gaps) {
  Continuity c;
  c.boundary_points = gaps.size();
  for (const PairGap& g : gaps) {
    c.gap_max = std::max(c.gap_max, g.gap);
    c.angle_max = std::max(c.angle_max, g.angle);
    c.gap_mean += g.gap;
    c.angle_mean += g.angle;
  }
  if (!gaps.empty()) {
    c.gap_mean /= static_cast<double>(gaps.size());
    c.angle_mean /= static_cast<double>(gaps.size());
  }
  return c;
}

Eigen::Vector3d at(std::span<const Eigen::Vector3f> positions, std::uint32_t i) { return positions[i].cast<double>(); }

// Per boundary point, how far from it the gap search goes: `radius`, or twice its longest edge into
// the other region.
std::vector<double> search_radii(const RegionBoundary& boundary, double radius) {
  std::vector<double> reach;
  reach.reserve(boundary.edge.size());
  for (const double edge : boundary.edge) reach.push_back(std::max(radius, 2.0 * edge));
  return reach;
}

// meeting_at()'s gap at every boundary point, each within its own search radius.
std::vector<PairGap> boundary_gaps(const Surface& a, const Surface& b, std::span<const Eigen::Vector3f> positions,
                                   std::span<const std::uint32_t> boundary, std::span<const double> radius) {
  std::vector<PairGap> gaps(boundary.size());
  parallel_for(
      boundary.size(), [&](std::size_t i) { gaps[i] = meeting_at(a, b, at(positions, boundary[i]), radius[i]).gap; }, 64);
  return gaps;
}

struct Segment {
  std::vector<std::uint32_t> members;   // own points, ascending
  std::vector<std::uint8_t> inlier;     // per member
  SurfaceFrame frame;
  double noise = 0.0;                   // inlier RMS on the original fit
  std::vector<std::uint32_t> accepted;  // points of other segments taken in
  std::vector<std::size_t> pairs;       // indices into the pair list
};

struct Pair {
  std::size_t a, b;  // surface indices, a < b
  std::span<const std::uint32_t> boundary;
  std::vector<double> reach;  // per boundary point, the gap search radius
  Continuity before, current;
  std::size_t added = 0;
  bool stitched = false;
  bool stalled = false;  // a refit for it made no pair closer or opened one: not offered again
};

// Seed 001's Algorithms 1 to 3 over a surface model, round by round (the rule is stated at stitch()).
class Stitcher {
 public:
  Stitcher(std::span<const Eigen::Vector3f> positions, SurfaceModel& model, double radius, const StitchParams& params)
      : positions_(positions),
        model_(model),
        params_(params),
        surface_of_(index_surfaces(model)),
        segment_of_(positions.size(), -1),
        segments_(model.surfaces.size()),
        mark_(positions.size(), 0),
        distance_(positions.size(), 0.0f) {
    for (std::uint32_t i = 0; i < positions.size(); ++i) {
      const std::int64_t s = model.region[i] < 0 ? -1 : surface_index(model.region[i]);
      if (s < 0) continue;
      segment_of_[i] = static_cast<std::int32_t>(s);
      segments_[static_cast<std::size_t>(s)].members.push_back(i);
    }
    find_supports();
    find_pairs(radius);
  }

  StitchResult run();

 private:
  // Region id -> surface index, checked to be one to one.
  static std::map<std::int64_t, std::int64_t> index_surfaces(const SurfaceModel& model) {
    std::map<std::int64_t, std::int64_t> of;
    for (std::size_t s = 0; s < model.surfaces.size(); ++s)
      if (!of.emplace(model.surfaces[s].region, static_cast<std::int64_t>(s)).second)
        throw InputError("stitch: region " + std::to_string(model.surfaces[s].region) + " has two surfaces");
    return of;
  }
  std::int64_t surface_index(std::int64_t region) const {
    const auto found = surface_of_.find(region);
    return found == surface_of_.end() ? -1 : found->second;
  }

  Eigen::Vector3d at(std::uint32_t i) const { return positions_[i].cast<double>(); }
  const Surface& surface(std::size_t s) const { return model_.surfaces[s].surface; }
  void find_supports();
  void find_pairs(double radius);
  double tolerance(const Pair& pair) const;
  bool open(const Pair& pair) const { return pair.current.gap_max > tolerance(pair); }
  bool apart(const Pair& pair) const { return !pair.stalled && open(pair); }
  std::vector<std::pair<float, std::uint32_t>> candidates(std::size_t s);
  bool refit(std::size_t s);
  double tangent_angle() const;
  // A seam across which the data are tangent.
  bool tangent(const Pair& pair) const { return pair.before.angle_mean <= tangent_angle(); }
  struct Movable;
  std::vector<std::vector<SeamTarget>> seam_targets(std::span<const Movable> movable,
                                                    std::span<const std::uint8_t> changed);
  Movable movable(std::size_t s) const;
  std::optional<Surface> refit_to_targets(std::size_t s, const Movable& f, std::span<const SeamTarget> targets) const;
  void close_seams();
  void finish(StitchResult& result);

  std::span<const Eigen::Vector3f> positions_;
  SurfaceModel& model_;
  const StitchParams& params_;
  std::map<std::int64_t, std::int64_t> surface_of_;
  std::vector<std::int32_t> segment_of_;
  std::vector<Segment> segments_;
  std::vector<Pair> pairs_;
  std::vector<std::int32_t> taken_by_;
  std::vector<std::uint8_t> mark_;  // the current surface's accepted points
  std::vector<float> distance_;     // scratch: a neighbouring segment's distances to the current surface
};

// Own supports: the segment's points less its outliers (robust sigma of the residuals).
void Stitcher::find_supports() {
  parallel_for(
      segments_.size(),
      [&](std::size_t s) {
        Segment& seg = segments_[s];
        std::vector<Eigen::Vector3d> points;
        std::vector<double> residual;
        for (const std::uint32_t i : seg.members) {
          points.push_back(at(i));
          residual.push_back(surface(s).distance(points.back()));
        }
        seg.frame = surface_frame(points);
        if (!(seg.frame.scale > 0.0)) seg.frame.scale = 1.0;
        std::vector<double> sorted = residual;
        double limit = std::numeric_limits<double>::infinity();
        if (!sorted.empty() && params_.trim > 0.0) {
          std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
          if (sorted[sorted.size() / 2] > 0.0) limit = params_.trim * 1.4826 * sorted[sorted.size() / 2];
        }
        double sum = 0.0;
        std::size_t count = 0;
        seg.inlier.resize(seg.members.size());
        for (std::size_t m = 0; m < residual.size(); ++m)
          if ((seg.inlier[m] = residual[m] <= limit)) sum += residual[m] * residual[m], ++count;
        seg.noise = count > 0 ? std::sqrt(sum / static_cast<double>(count)) : 0.0;
      },
      1);
}

// The model's boundaries between regions that both have a surface, each point with its
// search_radii() (the boundary lies between it and its neighbours in the other region).
void Stitcher::find_pairs(double radius) {
  for (const RegionBoundary& boundary : model_.boundaries) {
    const std::int64_t sa = surface_index(boundary.a), sb = surface_index(boundary.b);
    if (sa < 0 || sb < 0) continue;
    Pair pair{.a = static_cast<std::size_t>(std::min(sa, sb)),
              .b = static_cast<std::size_t>(std::max(sa, sb)),
              .boundary = boundary.points,
              .reach = search_radii(boundary, radius)};
    pairs_.push_back(std::move(pair));
  }
  std::sort(pairs_.begin(), pairs_.end(),
            [](const Pair& x, const Pair& y) { return std::tie(x.a, x.b) < std::tie(y.a, y.b); });
  for (std::size_t p = 0; p < pairs_.size(); ++p) {
    Pair& pair = pairs_[p];
    segments_[pair.a].pairs.push_back(p);
    segments_[pair.b].pairs.push_back(p);
    pair.current = measure_continuity(surface(pair.a), surface(pair.b), positions_, pair.boundary, pair.reach);
    pair.before = pair.current;
  }
}

// The floor: float coordinates carry about 1e-7 of the part's size, so smaller gaps are rounding.
double Stitcher::tolerance(const Pair& pair) const {
  if (params_.gap_tolerance > 0.0) return params_.gap_tolerance;
  const Segment &a = segments_[pair.a], &b = segments_[pair.b];
  return std::max(0.1 * std::max(a.noise, b.noise), 1e-6 * std::max(a.frame.scale, b.frame.scale));
}

// Algorithms 1 and 2: from each adjacent segment still apart, its points within their mean distance
// to surface s, in one array nearest first. Points s took in an earlier round count neither in the
// mean nor as candidates, so every round offers the nearer part of what is left, and two segments
// of one surface end in one support.
std::vector<std::pair<float, std::uint32_t>> Stitcher::candidates(std::size_t s) {
  const Segment& seg = segments_[s];
  for (const std::uint32_t i : seg.accepted) mark_[i] = 1;
  std::vector<std::pair<float, std::uint32_t>> out;
  for (const std::size_t p : seg.pairs) {
    if (!apart(pairs_[p])) continue;
    pairs_[p].stitched = true;
    const Segment& other = segments_[pairs_[p].a == s ? pairs_[p].b : pairs_[p].a];
    parallel_for(other.members.size(), [&](std::size_t m) {
      const std::uint32_t i = other.members[m];
      distance_[m] = other.inlier[m] && !mark_[i] ? static_cast<float>(surface(s).distance(at(i))) : -1.0f;
    });
    double sum = 0.0;
    std::size_t count = 0;
    for (std::size_t m = 0; m < other.members.size(); ++m)
      if (distance_[m] >= 0.0f) sum += distance_[m], ++count;
    const double delta = count > 0 ? sum / static_cast<double>(count) : 0.0;
    for (std::size_t m = 0; m < other.members.size(); ++m)
      if (distance_[m] >= 0.0f && distance_[m] <= delta) out.emplace_back(distance_[m], other.members[m]);
  }
  for (const std::uint32_t i : seg.accepted) mark_[i] = 0;
  std::sort(out.begin(), out.end());
  return out;
}

// Algorithm 3 for surface s: add the candidates nearest first while the surface stays within xi of
// where this refit began. The refit is kept only if it brings an apart pair closer and opens no pair
// beyond its tolerance or its gap before; otherwise the pairs it was for cannot be collected and
// are not offered again. Returns whether s changed.
bool Stitcher::refit(std::size_t s) {
  if (is_freeform(surface(s).kind())) return false;  // close_seams() refits it
  const std::vector<std::pair<float, std::uint32_t>> offered = candidates(s);
  if (offered.empty()) return false;
  Segment& seg = segments_[s];
  std::vector<Eigen::Vector3d> support;
  support.reserve(seg.members.size() + seg.accepted.size());
  for (std::size_t m = 0; m < seg.members.size(); ++m)
    if (seg.inlier[m]) support.push_back(at(seg.members[m]));
  for (const std::uint32_t i : seg.accepted) support.push_back(at(i));
  IncrementalFit fit(surface(s), seg.frame, support);
  const Eigen::Vector3d direction = surface(s).direction();
  const Eigen::VectorXd start = surface(s).normalized_parameters(seg.frame, direction);
  std::vector<std::uint32_t> taken;
  for (const auto& [d, i] : offered) {
    const Surface trial = fit.try_add(at(i));
    if ((trial.normalized_parameters(seg.frame, direction) - start).norm() >= params_.xi) break;
    fit.commit();
    taken.push_back(i);
  }
  if (taken.empty()) return false;
  const Surface refitted = fit.current();
  std::vector<Continuity> after(seg.pairs.size());
  bool closer = false, worse = false;
  for (std::size_t k = 0; k < seg.pairs.size(); ++k) {
    const Pair& pair = pairs_[seg.pairs[k]];
    after[k] = measure_continuity(pair.a == s ? refitted : surface(pair.a), pair.b == s ? refitted : surface(pair.b),
                                  positions_, pair.boundary, pair.reach);
    closer |= apart(pair) && after[k].gap_max < pair.current.gap_max;
    worse |= after[k].gap_max > std::max(pair.current.gap_max, tolerance(pair));
    // Nor may it turn a tangent seam (beyond a tenth of the G1 threshold from where it began):
    // collection closes a tangent gap by turning the primitive until it crosses the other (the 1M
    // panel's fillet and flange: 0.76 -> 4.6 degrees).
    worse |= tangent(pair) &&
             after[k].angle_mean > std::max(pair.current.angle_mean, pair.before.angle_mean + 0.1 * tangent_angle());
  }
  if (!closer || worse) {
    for (const std::size_t p : seg.pairs)
      if (apart(pairs_[p])) pairs_[p].stalled = true;
    return false;
  }
  model_.surfaces[s].surface = refitted;
  for (std::size_t k = 0; k < seg.pairs.size(); ++k) pairs_[seg.pairs[k]].current = after[k];
  for (const std::uint32_t i : taken) {
    seg.accepted.push_back(i);
    taken_by_[i] = static_cast<std::int32_t>(s);
    for (const std::size_t p : seg.pairs)
      if (pairs_[p].a == static_cast<std::size_t>(segment_of_[i]) ||
          pairs_[p].b == static_cast<std::size_t>(segment_of_[i]))
        ++pairs_[p].added;
  }
  return true;
}

StitchResult Stitcher::run() {
  StitchResult result;
  taken_by_.assign(positions_.size(), -1);
  for (int round = 1; round <= params_.max_rounds; ++round) {
    bool changed = false;
    for (std::size_t s = 0; s < segments_.size(); ++s) changed |= refit(s);
    result.rounds = round;
    if (params_.progress) params_.progress(static_cast<double>(round) / params_.max_rounds);
    if (!changed) {
      result.converged = true;
      break;
    }
  }
  close_seams();
  finish(result);
  return result;
}

double Stitcher::tangent_angle() const {
  if (params_.tangent_angle > 0.0) return params_.tangent_angle;
  return model_.angle > 0.0 ? model_.angle : std::numbers::pi / 180.0;
}

// A surface in close_seams(): where its refits hold it. A freeform one, its inliers' feet and their
// parameters; a primitive, its support (inliers and the points it took in) and their signed
// distances before any refit.
struct Stitcher::Movable {
  std::optional<SplineTargetFit> spline;  // freeform: held at its inliers' feet
  SplineSurface start;                    // freeform: before any refit
  std::vector<Eigen::Vector3d> points;    // primitive: its support (inliers and the points it took in)
  std::vector<double> distance;           // primitive: their signed distances before any refit
  double weight = 0.0;                    // the targets' total weight, in points
  bool frozen = true;                     // takes no (further) part
};

// Per surface, its targets on every seam of a surface that takes part (see close_seams()), in pair
// order and boundary order; and, from the same meeting points, the continuity of every pair with a
// side in `changed`.
std::vector<std::vector<SeamTarget>> Stitcher::seam_targets(std::span<const Movable> movable,
                                                            std::span<const std::uint8_t> changed) {
  std::vector<std::vector<SeamTarget>> targets(segments_.size());
  std::vector<std::array<SeamTarget, 2>> found;
  std::vector<PairGap> gaps;
  for (Pair& pair : pairs_) {
    const std::array<std::size_t, 2> sides{pair.a, pair.b};
    const std::array<bool, 2> moves{!movable[pair.a].frozen, !movable[pair.b].frozen};
    const bool measured = changed[pair.a] || changed[pair.b];
    if (!moves[0] && !moves[1] && !measured) continue;
    found.assign(pair.boundary.size(), {});
    gaps.assign(pair.boundary.size(), {});
    parallel_for(
        pair.boundary.size(),
        [&](std::size_t i) {
          const Meeting meeting = meeting_at(surface(pair.a), surface(pair.b), at(pair.boundary[i]), pair.reach[i]);
          const std::array<Projection, 2>& foot = meeting.foot;
          gaps[i] = meeting.gap;
          // Where both move, they meet halfway; one that stays is come to.
          const Eigen::Vector3d meet = 0.5 * (foot[0].foot + foot[1].foot);
          for (int k = 0; k < 2; ++k)
            if (moves[k]) found[i][k] = {.parameters = foot[k].parameters, .point = moves[1 - k] ? meet : foot[1 - k].foot};
        },
        64);
    for (int k = 0; k < 2; ++k)
      if (moves[k])
        for (const std::array<SeamTarget, 2>& t : found) targets[sides[k]].push_back(t[k]);
    if (measured) pair.current = summarize(gaps), pair.stitched = true;
  }
  return targets;
}

// Freeform: a seam of it is apart; primitive: a tangent seam of it is, since collection closes the
// others.
Stitcher::Movable Stitcher::movable(std::size_t s) const {
  Movable f;
  const bool freeform = is_freeform(surface(s).kind());
  const bool takes_part = std::any_of(segments_[s].pairs.begin(), segments_[s].pairs.end(),
                                      [&](std::size_t p) { return open(pairs_[p]) && (freeform || tangent(pairs_[p])); });
  if (!takes_part) return f;
  const Segment& seg = segments_[s];
  std::vector<Eigen::Vector3d> points;
  for (std::size_t m = 0; m < seg.members.size(); ++m)
    if (seg.inlier[m]) points.push_back(at(seg.members[m]));
  f.weight = static_cast<double>(points.size());
  f.frozen = points.empty();
  if (f.frozen) return f;
  if (freeform) {
    // The feet are read once, into the fit's sums.
    std::vector<Eigen::Vector2d> parameters(points.size());
    parallel_for(points.size(), [&](std::size_t k) {
      const Projection foot = surface(s).project(points[k]);
      parameters[k] = foot.parameters;
      points[k] = foot.foot;
    });
    f.start = as_spline(surface(s));
    const double fairness =
        surface(s).kind() == SurfaceKind::Bezier ? BezierFitParams{}.fairness : SplineFitParams{}.fairness;
    f.spline.emplace(f.start, points, parameters, fairness);
    return f;
  }
  for (const std::uint32_t i : seg.accepted) points.push_back(at(i));
  f.distance.resize(points.size());
  parallel_for(points.size(), [&](std::size_t k) { f.distance[k] = surface(s).signed_distance(points[k]); });
  f.points = std::move(points);
  return f;
}

// Surface s refitted to `targets` and held by its points (see Movable); nothing when the fit fails
// or moves it on its points by more than a quarter of its noise (RMS).
std::optional<Surface> Stitcher::refit_to_targets(std::size_t s, const Movable& f,
                                                  std::span<const SeamTarget> targets) const {
  const double weight = f.weight / static_cast<double>(targets.size());
  const double limit = 0.25 * segments_[s].noise;
  if (f.spline) {
    const std::optional<SplineSurface> spline = f.spline->refit(targets, weight);
    if (!spline || f.spline->rms_difference(*spline, f.start) > limit) return std::nullopt;
    return freeform_surface(surface(s).kind(), *spline);
  }
  const std::optional<Surface> out = refit_primitive_to_targets(surface(s), segments_[s].frame, f.points, targets, weight);
  if (!out) return std::nullopt;
  std::vector<double> moved(f.points.size());
  parallel_for(f.points.size(), [&](std::size_t k) { moved[k] = out->signed_distance(f.points[k]) - f.distance[k]; });
  double sum = 0.0;
  for (const double m : moved) sum += m * m;
  if (std::sqrt(sum / static_cast<double>(f.points.size())) > limit) return std::nullopt;
  return out;
}

// After the collection rounds, the seams it leaves are closed by refitting surfaces to targets on
// them (refit_to_targets()): splines and Bezier patches, which are not collected point by point
// (IncrementalFit keeps them: the seed's algorithm is for primitives), and primitives on tangent
// seams, which collection would close only by turning them (see refit()). Each surface that takes
// part gets targets on all its seams at once (so those that meet stay met): at each boundary
// point's meeting point, the other surface's foot where that one stays, the midpoint of the two
// feet where both move (the targets of a pass come from the surfaces before it). The targets'
// weight grows fourfold a pass while a seam is apart; a surface whose refit fails keeps the last one
// and takes no further part.
void Stitcher::close_seams() {
  std::vector<Movable> movable(segments_.size());
  bool any = false;
  for (std::size_t s = 0; s < segments_.size(); ++s) any |= !(movable[s] = this->movable(s)).frozen;
  std::vector<std::uint8_t> changed(segments_.size(), 0);
  std::vector<std::vector<SeamTarget>> targets = seam_targets(movable, changed);
  constexpr int k_passes = 8;
  for (int pass = 0; any && pass < k_passes; ++pass) {
    std::vector<std::optional<Surface>> refitted(segments_.size());
    for (std::size_t s = 0; s < segments_.size(); ++s) {
      if (movable[s].frozen || targets[s].empty()) continue;
      refitted[s] = refit_to_targets(s, movable[s], targets[s]);
      movable[s].frozen = !refitted[s];
    }
    for (std::size_t s = 0; s < segments_.size(); ++s) {
      changed[s] = refitted[s].has_value();
      if (refitted[s]) model_.surfaces[s].surface = *refitted[s];
    }
    // The pairs measured at the targets of the next pass.
    targets = seam_targets(movable, changed);
    any = false;
    for (std::size_t s = 0; s < segments_.size(); ++s)
      if (!movable[s].frozen &&
          std::any_of(segments_[s].pairs.begin(), segments_[s].pairs.end(), [&](std::size_t p) { return open(pairs_[p]); }))
        movable[s].weight *= 4.0, any = true;
  }
}

// The seams, and every surface's figures on its own segment after the refits.
void Stitcher::finish(StitchResult& result) {
  model_.seams.clear();
  for (const Pair& pair : pairs_)
    model_.seams.push_back({pair.a, pair.b, pair.before, pair.current, pair.added, pair.stitched});
  result.points_added.assign(segments_.size(), 0);
  for (std::size_t s = 0; s < segments_.size(); ++s) result.points_added[s] = segments_[s].accepted.size();
  parallel_for(
      segments_.size(),
      [&](std::size_t s) {
        double sum = 0.0, worst = 0.0;
        for (const std::uint32_t i : segments_[s].members) {
          const double d = surface(s).distance(at(i));
          sum += d * d;
          worst = std::max(worst, d);
        }
        const std::size_t count = segments_[s].members.size();
        SurfaceEntry& entry = model_.surfaces[s];
        entry.points = count;
        entry.rms = count > 0 ? std::sqrt(sum / static_cast<double>(count)) : 0.0;
        entry.max_error = worst;
      },
      1);
  result.taken_by = std::move(taken_by_);
}

}  // namespace

Continuity measure_continuity(const Surface& a, const Surface& b, std::span<const Eigen::Vector3f> positions,
                              std::span<const std::uint32_t> boundary, std::span<const double> radius) {
  return summarize(boundary_gaps(a, b, positions, boundary, radius));
}

StitchResult stitch(ScanContext& context, SurfaceModel& model, const StitchParams& params) {
  if (model.region.size() != context.size())
    throw InputError("stitch: " + std::to_string(model.region.size()) + " regions for " + std::to_string(context.size()) +
                     " points");
  if (!(params.xi > 0.0)) throw InputError::parameter("stitch", "xi", "> 0", params.xi);
  if (model.boundaries.empty()) {
    // A cloud's boundaries from its k-NN rows, the graph's edges, unless the graph is built: the
    // graph's build was two thirds of stitch's peak memory on a 1M-point cloud.
    if (context.is_mesh() || context.has_graph()) {
      model.find_boundaries(context.positions(), context.graph());
    } else {
      const std::vector<std::uint32_t> rows = context.cloud_rows();
      model.find_boundaries(context.positions(), rows, context.size() == 0 ? 0 : rows.size() / context.size());
    }
  }
  const double radius = params.boundary_radius > 0.0 ? params.boundary_radius : 3.0 * context.spacing();
  return Stitcher(context.positions(), model, radius, params).run();
}

SeamContinuity seam_continuity(ScanContext& context, const SurfaceModel& model, double radius) {
  if (model.region.size() != context.size())
    throw InputError("seam continuity: " + std::to_string(model.region.size()) + " regions for " +
                     std::to_string(context.size()) + " points");
  SurfaceModel found;  // the boundaries, when the model has none yet
  if (model.boundaries.empty()) {
    found.region = model.region;
    found.find_boundaries(context.positions(), context.graph());
  }
  const std::vector<RegionBoundary>& boundaries = model.boundaries.empty() ? found.boundaries : model.boundaries;
  if (!(radius > 0.0)) radius = 3.0 * context.spacing();
  std::map<std::int64_t, const Surface*> surface_of;
  for (const SurfaceEntry& entry : model.surfaces) surface_of[entry.region] = &entry.surface;
  const std::span<const Eigen::Vector3f> positions = context.positions();
  SeamContinuity out{std::vector<float>(context.size(), std::numeric_limits<float>::quiet_NaN()),
                     std::vector<float>(context.size(), std::numeric_limits<float>::quiet_NaN())};
  for (const RegionBoundary& boundary : boundaries) {
    const auto a = surface_of.find(boundary.a), b = surface_of.find(boundary.b);
    if (a == surface_of.end() || b == surface_of.end()) continue;
    const std::vector<PairGap> gaps =
        boundary_gaps(*a->second, *b->second, positions, boundary.points, search_radii(boundary, radius));
    for (std::size_t i = 0; i < gaps.size(); ++i) {
      const std::uint32_t p = boundary.points[i];
      if (!(out.gap[p] >= static_cast<float>(gaps[i].gap))) {  // NaN or smaller
        out.gap[p] = static_cast<float>(gaps[i].gap);
        out.angle[p] = static_cast<float>(gaps[i].angle);
      }
    }
  }
  return out;
}

void store_seam_continuity(AttributeSet& attributes, const SeamContinuity& seams) {
  for (const auto& [name, values] :
       {std::pair{prop::k_seam_gap, &seams.gap}, std::pair{prop::k_seam_angle, &seams.angle}}) {
    Attribute& column = attributes.add(name, ScalarType::Float32, values->size());
    std::copy(values->begin(), values->end(), column.values<float>().begin());
  }
}

void store_stitched(AttributeSet& attributes, const SurfaceModel& model, const StitchResult& result) {
  const std::size_t n = result.taken_by.size();
  Attribute& stitched = attributes.add(prop::k_stitched, ScalarType::Int32, n);
  for (std::size_t i = 0; i < n; ++i)
    stitched.set(i, result.taken_by[i] < 0 ? -1.0 : static_cast<double>(model.surfaces[result.taken_by[i]].id));
}

}  // namespace scanfit
