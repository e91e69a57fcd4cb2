#include "scanfit/stitching/stitch.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include <Eigen/Cholesky>

#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/fitting/primitive_fit.h"

namespace scanfit {
namespace {

struct PairGap {
  double gap = 0.0;
  double angle = 0.0;
};

// The x within `radius` of p closest to lying on both surfaces: Gauss-Newton on (d_a, d_b) with the
// signed distances' gradients (the foot normals), damped towards p (a trust region): a step that would
// leave the ball raises the damping instead of being cut back, so along directions in which the gap
// hardly changes (nearly parallel planes meeting far away) x stays near p while the step across
// the surfaces is still taken in full.
PairGap gap_at(const Surface& a, const Surface& b, const Eigen::Vector3d& p, double radius) {
  double pull = 1e-6;  // squared weight of |x - p| against the squared distances (dimensionless)
  Eigen::Vector3d x = p;
  Projection pa = a.project(x), pb = b.project(x);
  for (int it = 0; it < 30; ++it) {
    const Eigen::Matrix3d JJ = pa.normal * pa.normal.transpose() + pb.normal * pb.normal.transpose();
    const Eigen::Vector3d Jr = pa.normal * pa.signed_distance + pb.normal * pb.signed_distance;
    Eigen::Vector3d next = x;
    for (int tries = 0; tries < 40; ++tries, pull *= 4.0) {
      Eigen::Matrix3d A = JJ;
      A.diagonal().array() += pull;
      next = x + A.ldlt().solve(-Jr - pull * (x - p));
      if ((next - p).norm() <= radius) break;
    }
    if ((next - p).norm() > radius) break;
    const double step = (next - x).norm();
    x = next;
    pa = a.project(x);
    pb = b.project(x);
    if (step <= 1e-12 * radius) break;
  }
  return {std::abs(pa.signed_distance) + std::abs(pb.signed_distance),
          std::acos(std::clamp(std::abs(pa.normal.dot(pb.normal)), 0.0, 1.0))};
}

Eigen::Vector3d at(std::span<const Eigen::Vector3f> positions, std::uint32_t i) { return positions[i].cast<double>(); }

struct Segment {
  std::vector<std::uint32_t> members;   // own points, ascending
  std::vector<std::uint8_t> inlier;     // per member
  SurfaceFrame frame;
  double noise = 0.0;                   // inlier RMS on the original fit
  std::vector<std::uint32_t> accepted;  // points of other segments taken in
  std::vector<std::size_t> pairs;       // indices into the pair list
};

struct Pair {
  std::size_t a, b;
  std::vector<std::uint32_t> boundary;
  std::vector<double> reach;  // per boundary point, the gap search radius
  Continuity current;
  std::size_t added = 0;
  bool stitched = false;
  bool stalled = false;  // a refit for it made no pair closer or opened one: not offered again
};

}  // namespace

Continuity measure_continuity(const Surface& a, const Surface& b, std::span<const Eigen::Vector3f> positions,
                              std::span<const std::uint32_t> boundary, std::span<const double> radius) {
  std::vector<PairGap> gaps(boundary.size());
  parallel_for(boundary.size(), [&](std::size_t i) { gaps[i] = gap_at(a, b, at(positions, boundary[i]), radius[i]); }, 64);
  Continuity c;
  c.boundary_points = boundary.size();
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

StitchResult stitch(std::span<const Eigen::Vector3f> positions, std::span<const std::int32_t> regions,
                    const NeighborGraph& graph, std::span<const Surface> surfaces,
                    std::span<const std::int32_t> surface_regions, double spacing, const StitchParams& params) {
  if (regions.size() != positions.size() || graph.size() != positions.size())
    throw InputError("stitch: regions and graph must have one entry per point");
  if (surface_regions.size() != surfaces.size()) throw InputError("stitch: one region per surface");
  if (!(params.xi > 0.0)) throw InputError::parameter("stitch", "xi", "> 0", params.xi);
  const double radius = params.boundary_radius > 0.0 ? params.boundary_radius : 3.0 * spacing;

  std::map<std::int32_t, std::int32_t> surface_of;
  for (std::size_t s = 0; s < surfaces.size(); ++s)
    if (!surface_of.emplace(surface_regions[s], static_cast<std::int32_t>(s)).second)
      throw InputError("stitch: region " + std::to_string(surface_regions[s]) + " has two surfaces");
  const std::size_t n = positions.size();
  std::vector<std::int32_t> segment_of(n, -1);
  std::vector<Segment> segments(surfaces.size());
  for (std::size_t i = 0; i < n; ++i) {
    const auto found = surface_of.find(regions[i]);
    if (found == surface_of.end()) continue;
    segment_of[i] = found->second;
    segments[found->second].members.push_back(static_cast<std::uint32_t>(i));
  }

  StitchResult result;
  result.surfaces.assign(surfaces.begin(), surfaces.end());
  result.taken_by.assign(n, -1);
  result.points_added.assign(surfaces.size(), 0);

  // Own supports: the segment's points less its outliers (robust sigma of the residuals).
  parallel_for(
      segments.size(),
      [&](std::size_t s) {
        Segment& seg = segments[s];
        std::vector<Eigen::Vector3d> points;
        std::vector<double> residual;
        for (const std::uint32_t i : seg.members) {
          points.push_back(at(positions, i));
          residual.push_back(result.surfaces[s].distance(points.back()));
        }
        seg.frame = surface_frame(points);
        if (!(seg.frame.scale > 0.0)) seg.frame.scale = 1.0;
        std::vector<double> sorted = residual;
        double limit = std::numeric_limits<double>::infinity();
        if (!sorted.empty() && params.trim > 0.0) {
          std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
          if (sorted[sorted.size() / 2] > 0.0) limit = params.trim * 1.4826 * sorted[sorted.size() / 2];
        }
        double sum = 0.0;
        std::size_t count = 0;
        seg.inlier.resize(seg.members.size());
        for (std::size_t m = 0; m < residual.size(); ++m)
          if ((seg.inlier[m] = residual[m] <= limit)) sum += residual[m] * residual[m], ++count;
        seg.noise = count > 0 ? std::sqrt(sum / static_cast<double>(count)) : 0.0;
      },
      1);

  // Adjacency and shared boundaries from the graph's edges between segments.
  // Each boundary point searches for the gap within twice its longest edge into the other segment
  // (the boundary lies between them), and at least `radius`.
  std::map<std::pair<std::size_t, std::size_t>, std::vector<std::pair<std::uint32_t, double>>> boundaries;
  for (std::uint32_t i = 0; i < n; ++i) {
    if (segment_of[i] < 0) continue;
    for (const std::uint32_t j : graph.neighbors(i)) {
      if (segment_of[j] < 0 || segment_of[j] == segment_of[i]) continue;
      const auto a = static_cast<std::size_t>(segment_of[i]), b = static_cast<std::size_t>(segment_of[j]);
      boundaries[{std::min(a, b), std::max(a, b)}].emplace_back(i, 2.0 * (positions[i] - positions[j]).cast<double>().norm());
    }
  }
  std::vector<Pair> pairs;
  for (auto& [key, entries] : boundaries) {
    std::sort(entries.begin(), entries.end());
    Pair pair{key.first, key.second, {}, {}, {}, 0, false, false};
    for (const auto& [i, reach] : entries) {
      if (!pair.boundary.empty() && pair.boundary.back() == i) {
        pair.reach.back() = std::max(pair.reach.back(), reach);
        continue;
      }
      pair.boundary.push_back(i);
      pair.reach.push_back(std::max(radius, reach));
    }
    segments[key.first].pairs.push_back(pairs.size());
    segments[key.second].pairs.push_back(pairs.size());
    pairs.push_back(std::move(pair));
  }
  std::vector<Continuity> before(pairs.size());
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    Pair& pair = pairs[p];
    pair.current = measure_continuity(result.surfaces[pair.a], result.surfaces[pair.b], positions, pair.boundary, pair.reach);
    before[p] = pair.current;
  }
  // The floor: float coordinates carry about 1e-7 of the part's size, so smaller gaps are rounding.
  const auto tolerance = [&](const Pair& pair) {
    if (params.gap_tolerance > 0.0) return params.gap_tolerance;
    const Segment &a = segments[pair.a], &b = segments[pair.b];
    return std::max(0.1 * std::max(a.noise, b.noise), 1e-6 * std::max(a.frame.scale, b.frame.scale));
  };
  const auto apart = [&](const Pair& pair) { return !pair.stalled && pair.current.gap_max > tolerance(pair); };

  std::vector<std::uint8_t> mark(n, 0);  // the current surface's accepted points
  std::vector<float> distance(n, 0.0f);
  for (int round = 1; round <= params.max_rounds; ++round) {
    bool changed = false;
    for (std::size_t s = 0; s < segments.size(); ++s) {
      Segment& seg = segments[s];
      const Surface& surface = result.surfaces[s];
      // Algorithm 1: from each adjacent segment still apart, its points within their mean distance.
      // Points S took in an earlier round count neither in the mean nor as candidates, so every round
      // offers the nearer part of what is left, and two segments of one surface end in one support.
      for (const std::uint32_t i : seg.accepted) mark[i] = 1;
      std::vector<std::pair<float, std::uint32_t>> candidates;
      for (const std::size_t p : seg.pairs) {
        if (!apart(pairs[p])) continue;
        pairs[p].stitched = true;
        const Segment& other = segments[pairs[p].a == s ? pairs[p].b : pairs[p].a];
        parallel_for(other.members.size(), [&](std::size_t m) {
          const std::uint32_t i = other.members[m];
          distance[m] = other.inlier[m] && !mark[i] ? static_cast<float>(surface.distance(at(positions, i))) : -1.0f;
        });
        double sum = 0.0;
        std::size_t count = 0;
        for (std::size_t m = 0; m < other.members.size(); ++m)
          if (distance[m] >= 0.0f) sum += distance[m], ++count;
        const double delta = count > 0 ? sum / static_cast<double>(count) : 0.0;
        for (std::size_t m = 0; m < other.members.size(); ++m)
          if (distance[m] >= 0.0f && distance[m] <= delta)
            candidates.emplace_back(distance[m], other.members[m]);
      }
      for (const std::uint32_t i : seg.accepted) mark[i] = 0;
      if (candidates.empty()) continue;
      // Algorithm 2: one array, nearest first.
      std::sort(candidates.begin(), candidates.end());
      // Algorithm 3: add nearest first while the surface stays within xi of where this refit began.
      std::vector<Eigen::Vector3d> support;
      support.reserve(seg.members.size() + seg.accepted.size());
      for (std::size_t m = 0; m < seg.members.size(); ++m)
        if (seg.inlier[m]) support.push_back(at(positions, seg.members[m]));
      for (const std::uint32_t i : seg.accepted) support.push_back(at(positions, i));
      IncrementalFit fit(surface, seg.frame, support);
      const Eigen::Vector3d direction = surface.direction();
      const Eigen::VectorXd start = surface.normalized_parameters(seg.frame, direction);
      std::vector<std::uint32_t> taken;
      for (const auto& [d, i] : candidates) {
        const Surface trial = fit.try_add(at(positions, i));
        if ((trial.normalized_parameters(seg.frame, direction) - start).norm() >= params.xi) break;
        fit.commit();
        taken.push_back(i);
      }
      if (taken.empty()) continue;
      // Keep the refit only if it brings an apart pair closer and opens no pair beyond its tolerance
      // or its gap before; otherwise the pairs it was for cannot be collected and are not offered again.
      const Surface refit = fit.current();
      std::vector<Continuity> after(seg.pairs.size());
      bool closer = false, worse = false;
      for (std::size_t k = 0; k < seg.pairs.size(); ++k) {
        const Pair& pair = pairs[seg.pairs[k]];
        after[k] = measure_continuity(pair.a == s ? refit : result.surfaces[pair.a], pair.b == s ? refit : result.surfaces[pair.b],
                                      positions, pair.boundary, pair.reach);
        closer |= apart(pair) && after[k].gap_max < pair.current.gap_max;
        worse |= after[k].gap_max > std::max(pair.current.gap_max, tolerance(pair));
      }
      if (!closer || worse) {
        for (const std::size_t p : seg.pairs)
          if (apart(pairs[p])) pairs[p].stalled = true;
        continue;
      }
      changed = true;
      result.surfaces[s] = refit;
      for (std::size_t k = 0; k < seg.pairs.size(); ++k) pairs[seg.pairs[k]].current = after[k];
      for (const std::uint32_t i : taken) {
        seg.accepted.push_back(i);
        result.taken_by[i] = static_cast<std::int32_t>(s);
        ++result.points_added[s];
        for (const std::size_t p : seg.pairs)
          if (pairs[p].a == static_cast<std::size_t>(segment_of[i]) || pairs[p].b == static_cast<std::size_t>(segment_of[i]))
            ++pairs[p].added;
      }
    }
    result.rounds = round;
    if (params.progress) params.progress(static_cast<double>(round) / params.max_rounds);
    if (!changed) {
      result.converged = true;
      break;
    }
  }

  for (std::size_t p = 0; p < pairs.size(); ++p)
    result.pairs.push_back({pairs[p].a, pairs[p].b, before[p], pairs[p].current, pairs[p].added, pairs[p].stitched});
  result.rms.resize(segments.size());
  result.max_error.resize(segments.size());
  parallel_for(
      segments.size(),
      [&](std::size_t s) {
        double sum = 0.0, worst = 0.0;
        for (const std::uint32_t i : segments[s].members) {
          const double d = result.surfaces[s].distance(at(positions, i));
          sum += d * d;
          worst = std::max(worst, d);
        }
        const std::size_t count = segments[s].members.size();
        result.rms[s] = count > 0 ? std::sqrt(sum / static_cast<double>(count)) : 0.0;
        result.max_error[s] = worst;
      },
      1);
  return result;
}

}  // namespace scanfit
