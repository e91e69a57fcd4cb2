#include "reconstruction/local_implicit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <Eigen/Eigenvalues>

#include "scanfit/fitting/height_field.h"

namespace scanfit::reconstruction {
namespace {

constexpr double k_degree = 3.14159265358979323846 / 180.0;
// Supports of at most this many points also try groups of points on planes (plane_groups).
constexpr std::size_t k_max_plane_support = 64;

// Points of one piece's group, as indices into the support.
using Group = std::vector<std::uint32_t>;

Eigen::Vector3d mean_normal(const SupportPoints& support, const Group& group) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::uint32_t i : group) sum += support.normals[i];
  return sum.norm() > 0.0 ? Eigen::Vector3d(sum.normalized()) : Eigen::Vector3d::UnitZ();
}

// A quadric over the frame of the group's centroid and mean normal, fitted to `positions` (the
// support's points, or their feet on their surfaces); a plane when the group is too small to hold
// six coefficients against the noise. False when even a plane is undetermined.
bool fit_piece(const SupportPoints& support, std::span<const Eigen::Vector3d> positions, const Group& group,
               QuadricPiece& piece) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (std::uint32_t i : group) centroid += positions[i];
  centroid /= static_cast<double>(group.size());
  const LocalFrame frame = LocalFrame::from_normal(centroid, mean_normal(support, group));
  std::vector<Eigen::Vector3d> local;
  local.reserve(group.size());
  double radius2 = 0.0;
  for (std::uint32_t i : group) {
    local.push_back(frame.to_local(positions[i]));
    radius2 += local.back().head<2>().squaredNorm();
  }
  const double scale = std::sqrt(radius2 / static_cast<double>(group.size()));
  if (!(scale > 0.0)) return false;
  HeightField field;
  const int order = group.size() >= 15 ? 2 : 1;
  if (fit_height_field_adaptive(local, {}, order, scale, field) < 1) return false;
  piece.origin = frame.origin;
  piece.axes = frame.axes;
  piece.a.fill(0.0);
  const int terms = height_coefficient_count(field.order);
  for (int t = 0; t < std::min(terms, 6); ++t) piece.a[static_cast<std::size_t>(t)] = field.a[static_cast<std::size_t>(t)];
  return true;
}

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

// Splits the support by its normals into `k` groups (k-means on the sphere, started from the
// normals farthest apart, so it is deterministic).
std::vector<Group> cluster_normals(const SupportPoints& support, int k, std::vector<std::int32_t>& label) {
  const std::size_t n = support.normals.size();
  // The normal least like the mean starts the first cluster, the one least like every start so far
  // the next (the mean left out after the first: between two opposite faces it is the third's).
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& normal : support.normals) mean += normal;
  std::vector<Eigen::Vector3d> centre{mean.normalized()};
  for (int c = 0; c < k; ++c) {
    std::size_t best = 0;
    double best_dot = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i) {
      double closest = -1.0;
      for (const auto& z : centre) closest = std::max(closest, z.dot(support.normals[i]));
      if (closest < best_dot) best_dot = closest, best = i;
    }
    if (c == 0) centre.clear();
    centre.push_back(support.normals[best]);
  }
  label.assign(n, 0);
  for (int round = 0; round < 6; ++round) {
    std::vector<Eigen::Vector3d> sum(static_cast<std::size_t>(k), Eigen::Vector3d::Zero());
    for (std::size_t i = 0; i < n; ++i) {
      int best = 0;
      for (int c = 1; c < k; ++c)
        if (centre[static_cast<std::size_t>(c)].dot(support.normals[i]) >
            centre[static_cast<std::size_t>(best)].dot(support.normals[i]))
          best = c;
      label[i] = best;
      sum[static_cast<std::size_t>(best)] += support.normals[i];
    }
    for (int c = 0; c < k; ++c)
      if (sum[static_cast<std::size_t>(c)].norm() > 0.0)
        centre[static_cast<std::size_t>(c)] = sum[static_cast<std::size_t>(c)].normalized();
  }
  std::vector<Group> groups(static_cast<std::size_t>(k));
  for (std::size_t i = 0; i < n; ++i) groups[static_cast<std::size_t>(label[i])].push_back(static_cast<std::uint32_t>(i));
  return groups;
}

// The regions of a model with enough of the support to carry a piece; the points of no region are left out.
std::vector<Group> region_groups(const SupportPoints& support, std::size_t min_points) {
  std::vector<std::pair<std::int32_t, std::uint32_t>> by_region;
  for (std::size_t i = 0; i < support.regions.size(); ++i)
    if (support.regions[i] >= 0) by_region.emplace_back(support.regions[i], static_cast<std::uint32_t>(i));
  std::sort(by_region.begin(), by_region.end());
  std::vector<Group> groups;
  for (std::size_t i = 0; i < by_region.size();) {
    Group group;
    const std::int32_t region = by_region[i].first;
    for (; i < by_region.size() && by_region[i].first == region; ++i) group.push_back(by_region[i].second);
    if (group.size() >= min_points) groups.push_back(std::move(group));
  }
  // The largest three: a cell sees at most a corner.
  std::stable_sort(groups.begin(), groups.end(), [](const Group& a, const Group& b) { return a.size() > b.size(); });
  if (groups.size() > 3) groups.resize(3);
  return groups;
}

// The angle at which two pieces meet: their normals at the middle of the closest pair of their
// points (a sample of each), where a tangent join has equal normals and a crease does not.
double meeting_angle(const SupportPoints& support, const Group& a, const Group& b, const QuadricPiece& pa,
                     const QuadricPiece& pb) {
  const std::size_t step_a = std::max<std::size_t>(1, a.size() / 48), step_b = std::max<std::size_t>(1, b.size() / 48);
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d middle = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < a.size(); i += step_a)
    for (std::size_t j = 0; j < b.size(); j += step_b) {
      const double d = (support.positions[a[i]] - support.positions[b[j]]).squaredNorm();
      if (d < best) best = d, middle = 0.5 * (support.positions[a[i]] + support.positions[b[j]]);
    }
  return angle_between(pa.normal(middle), pb.normal(middle));
}

// Whether two pieces meet at a convex edge: each one's points lie on the inner side of the other.
bool convex_pair(const SupportPoints& support, const Group& a, const Group& b, const QuadricPiece& pa,
                 const QuadricPiece& pb) {
  double side = 0.0;
  for (std::uint32_t i : b) side += pa.evaluate(support.positions[i]).value;
  for (std::uint32_t i : a) side += pb.evaluate(support.positions[i]).value;
  return side < 0.0;
}

// How the pieces combine: max at a convex edge or corner (the solid is the intersection of their
// inner sides), min at a concave one (the union). A corner of two convex edges and one concave
// one is max(x, min(y, z)) with y, z the concave pair, and the other way round; `pieces` and
// `groups` are reordered so x comes first. Four pieces (the end of a narrow strip) combine only
// all convex or all concave; nullopt otherwise.
std::optional<Combine> convexity(const SupportPoints& support, std::vector<Group>& groups,
                                 std::vector<QuadricPiece>& pieces) {
  if (pieces.size() == 2)
    return convex_pair(support, groups[0], groups[1], pieces[0], pieces[1]) ? Combine::Max : Combine::Min;
  if (pieces.size() == 4) {
    std::size_t convex = 0;
    for (std::size_t a = 0; a < 4; ++a)
      for (std::size_t b = a + 1; b < 4; ++b) convex += convex_pair(support, groups[a], groups[b], pieces[a], pieces[b]);
    if (convex == 6) return Combine::Max;
    if (convex == 0) return Combine::Min;
    return std::nullopt;
  }
  // Pair k is the pair without piece k.
  std::array<bool, 3> convex{};
  for (std::size_t k = 0; k < 3; ++k) {
    const std::size_t y = (k + 1) % 3, z = (k + 2) % 3;
    convex[k] = convex_pair(support, groups[y], groups[z], pieces[y], pieces[z]);
  }
  const auto count = std::count(convex.begin(), convex.end(), true);
  if (count == 3) return Combine::Max;
  if (count == 0) return Combine::Min;
  // The odd pair is the one of the minority kind; the piece outside it goes first.
  const std::size_t odd = static_cast<std::size_t>(std::find(convex.begin(), convex.end(), count == 1) - convex.begin());
  std::swap(pieces[0], pieces[odd]);
  std::swap(groups[0], groups[odd]);
  return count == 2 ? Combine::MaxOfMin : Combine::MinOfMax;
}

struct Residuals {
  std::size_t outside = 0;  // points beyond the tolerance
  double rms = 0.0;
  double normal_rms = 0.0;  // radians
  bool holds = false;
};

Residuals residuals(const SupportPoints& support, std::span<const QuadricPiece> pieces, Combine combine,
                    const CellFitParams& params) {
  const CellImplicit cell{0, static_cast<std::uint8_t>(pieces.size()), combine};
  double sum2 = 0.0, angle2 = 0.0;
  std::size_t outside = 0;
  const std::size_t n = support.positions.size();
  for (std::size_t i = 0; i < n; ++i) {
    const FieldSample s = cell.evaluate(pieces, support.positions[i]);
    sum2 += s.value * s.value;
    if (std::abs(s.value) > params.tolerance) ++outside;
    const double angle = angle_between(s.gradient, support.normals[i]);
    angle2 += angle * angle;
  }
  Residuals r;
  r.rms = std::sqrt(sum2 / static_cast<double>(n));
  r.normal_rms = std::sqrt(angle2 / static_cast<double>(n));
  r.outside = outside;
  r.holds = static_cast<double>(outside) <= params.outside_share * static_cast<double>(n);
  return r;
}

double rms_over(const SupportPoints& support, const Group& group, const QuadricPiece& piece) {
  double sum = 0.0;
  for (std::uint32_t i : group) sum += std::pow(piece.evaluate(support.positions[i]).value, 2);
  return std::sqrt(sum / static_cast<double>(group.size()));
}

// With a model, the piece is the region's extracted surface (fitted to the points' feet on it)
// wherever that surface holds the points as well as a fit of their own: a surface fitted to a
// whole region may miss a part of it by more than the noise, and then the points' own fit is kept.
void prefer_surface(const SupportPoints& support, const Group& group, QuadricPiece& piece) {
  QuadricPiece on_surface;
  if (!fit_piece(support, support.feet, group, on_surface)) return;
  // 1.1 in RMS: 1.21 in mean square, about two standard errors of a mean square over 100 points.
  if (rms_over(support, group, on_surface) <= 1.1 * rms_over(support, group, piece)) piece = on_surface;
}

struct Candidate {
  std::vector<QuadricPiece> pieces;
  Combine combine = Combine::Single;
  Residuals fit;
};

// Pieces for `groups` (each its own quadric) combined by their convexity; nullopt when a group
// cannot be fitted.
std::optional<Candidate> combined(const SupportPoints& support, std::vector<Group> groups, const CellFitParams& params) {
  Candidate candidate;
  for (const Group& group : groups) {
    if (group.size() < params.min_piece_points) return std::nullopt;
    QuadricPiece piece;
    if (!fit_piece(support, support.positions, group, piece)) return std::nullopt;
    if (!support.feet.empty()) prefer_surface(support, group, piece);
    candidate.pieces.push_back(piece);
  }
  if (candidate.pieces.size() > 1) {
    const std::optional<Combine> combine = convexity(support, groups, candidate.pieces);
    if (!combine) return std::nullopt;
    candidate.combine = *combine;
  }
  candidate.fit = residuals(support, candidate.pieces, candidate.combine, params);
  return candidate;
}

// Normal clusters misplace the points whose normals are smeared over a crease (PCA normals of
// noise-free data): each point moves to the piece it lies closest to, and the pieces are refitted.
std::optional<Candidate> refined(const SupportPoints& support, std::vector<Group> groups, const CellFitParams& params) {
  auto candidate = combined(support, groups, params);
  for (int round = 0; round < 2 && candidate; ++round) {
    for (Group& group : groups) group.clear();
    for (std::uint32_t i = 0; i < support.positions.size(); ++i) {
      std::size_t closest = 0;
      double distance = std::numeric_limits<double>::infinity();
      for (std::size_t p = 0; p < candidate->pieces.size(); ++p) {
        const double d = std::abs(candidate->pieces[p].evaluate(support.positions[i]).value);
        if (d < distance) distance = d, closest = p;
      }
      groups[closest].push_back(i);
    }
    auto better = combined(support, groups, params);
    if (!better || better->fit.rms >= candidate->fit.rms) break;
    candidate = std::move(better);
  }
  return candidate;
}

bool better_fit(const Candidate& a, const Candidate& b) {
  return a.fit.holds != b.fit.holds ? a.fit.holds : a.fit.rms < b.fit.rms;
}

// Up to `k` groups of points that lie on planes, found greedily: each point's plane through its
// nearest few, the plane holding most points within the tolerance first. Near a corner of sparse
// data the normals are smeared over all three faces and their clusters miss the narrowest face;
// the points themselves still lie on it. Quadratic in the support: for small ones only.
std::vector<Group> plane_groups(const SupportPoints& support, int k, double tolerance) {
  constexpr std::size_t k_plane_points = 4;  // the point and its three nearest: few enough to stay on one face
  const std::size_t n = support.positions.size();
  std::vector<Eigen::Hyperplane<double, 3>> planes;
  std::vector<std::pair<double, std::uint32_t>> by_distance(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j)
      by_distance[j] = {(support.positions[j] - support.positions[i]).squaredNorm(), static_cast<std::uint32_t>(j)};
    std::partial_sort(by_distance.begin(), by_distance.begin() + k_plane_points, by_distance.end());
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t m = 0; m < k_plane_points; ++m) mean += support.positions[by_distance[m].second];
    mean /= static_cast<double>(k_plane_points);
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    for (std::size_t m = 0; m < k_plane_points; ++m) {
      const Eigen::Vector3d d = support.positions[by_distance[m].second] - mean;
      covariance += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(covariance);
    planes.emplace_back(eigen.eigenvectors().col(0), mean);
  }
  std::vector<std::uint8_t> claimed(n, 0);
  std::vector<Group> groups;
  for (int g = 0; g < k; ++g) {
    std::size_t best = n, best_count = 0;
    for (std::size_t p = 0; p < planes.size(); ++p) {
      std::size_t count = 0;
      for (std::size_t i = 0; i < n; ++i)
        if (!claimed[i] && std::abs(planes[p].signedDistance(support.positions[i])) <= tolerance) ++count;
      if (count > best_count) best_count = count, best = p;
    }
    if (best == n) break;
    // A group holds every point on its plane, also those of a plane before: an edge's row of
    // points lies on both faces, and a narrow face may have no other row.
    Group group;
    for (std::size_t i = 0; i < n; ++i)
      if (std::abs(planes[best].signedDistance(support.positions[i])) <= tolerance) {
        claimed[i] = 1;
        group.push_back(static_cast<std::uint32_t>(i));
      }
    groups.push_back(std::move(group));
  }
  return groups;
}

CellFit to_fit(Candidate c) {
  CellFit fit;
  fit.pieces = std::move(c.pieces);
  fit.combine = c.combine;
  fit.holds = c.fit.holds;
  fit.rms = c.fit.rms;
  fit.outside = c.fit.outside;
  return fit;
}

// Groups whose pieces meet at less than the crease angle are one smooth surface here (a tangent
// fillet and its face): they are fitted as one, since min or max would drop one of them.
std::vector<Group> merge_smooth_joins(const SupportPoints& support, std::vector<Group> groups,
                                      const CellFitParams& params) {
  for (bool merged = true; merged && groups.size() > 1;) {
    merged = false;
    std::vector<QuadricPiece> pieces(groups.size());
    for (std::size_t g = 0; g < groups.size(); ++g)
      if (!fit_piece(support, support.positions, groups[g], pieces[g])) return {};
    for (std::size_t a = 0; a < groups.size() && !merged; ++a)
      for (std::size_t b = a + 1; b < groups.size() && !merged; ++b)
        if (meeting_angle(support, groups[a], groups[b], pieces[a], pieces[b]) < params.crease_angle) {
          groups[a].insert(groups[a].end(), groups[b].begin(), groups[b].end());
          groups.erase(groups.begin() + static_cast<std::ptrdiff_t>(b));
          merged = true;
        }
  }
  return groups;
}

}  // namespace

FieldSample QuadricPiece::evaluate(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d q = axes.transpose() * (x - origin);
  const double u = q.x(), v = q.y();
  const double h = a[0] + a[1] * u + a[2] * v + a[3] * u * u + a[4] * u * v + a[5] * v * v;
  const double hu = a[1] + 2.0 * a[3] * u + a[4] * v;
  const double hv = a[2] + a[4] * u + 2.0 * a[5] * v;
  const double inverse_length = 1.0 / std::sqrt(1.0 + hu * hu + hv * hv);
  return {(q.z() - h) * inverse_length, axes * (Eigen::Vector3d(-hu, -hv, 1.0) * inverse_length)};
}

Eigen::Vector3d QuadricPiece::normal(const Eigen::Vector3d& x) const { return evaluate(x).gradient; }

FieldSample CellImplicit::evaluate(std::span<const QuadricPiece> pieces, const Eigen::Vector3d& x) const {
  const auto larger = [](const FieldSample& a, const FieldSample& b) { return a.value >= b.value ? a : b; };
  const auto smaller = [](const FieldSample& a, const FieldSample& b) { return a.value <= b.value ? a : b; };
  FieldSample f = pieces[first].evaluate(x);
  if (count == 1) return f;
  FieldSample g = pieces[first + 1].evaluate(x);
  if (count == 2) return combine == Combine::Max ? larger(f, g) : smaller(f, g);
  FieldSample h = pieces[first + 2].evaluate(x);
  if (count == 4) {
    const FieldSample last = pieces[first + 3].evaluate(x);
    h = combine == Combine::Max ? larger(h, last) : smaller(h, last);
  }
  switch (combine) {
    case Combine::Max: return larger(f, larger(g, h));
    case Combine::Min: return smaller(f, smaller(g, h));
    case Combine::MaxOfMin: return larger(f, smaller(g, h));
    default: return smaller(f, larger(g, h));
  }
}

CellFit fit_cell(const SupportPoints& support, const CellFitParams& params, std::vector<std::int32_t>& scratch) {
  const std::size_t n = support.positions.size();
  Group all(n);
  for (std::size_t i = 0; i < n; ++i) all[i] = static_cast<std::uint32_t>(i);
  std::vector<Group> regions =
      support.regions.empty() ? std::vector<Group>{} : region_groups(support, params.min_piece_points);
  if (!regions.empty()) regions = merge_smooth_joins(support, std::move(regions), params);
  // With a model, its regions decide the pieces where they hold; a cell of one region is one surface.
  const bool by_regions = regions.size() > 1;
  auto single = combined(support, regions.size() == 1 ? regions : std::vector<Group>{all}, params);
  if (!single) return {};
  Candidate best = std::move(*single);
  if (by_regions) {
    auto pieces = combined(support, regions, params);
    if (pieces && (pieces->fit.holds || !best.fit.holds || pieces->fit.rms < best.fit.rms)) best = std::move(*pieces);
  }
  if (!regions.empty() && best.fit.holds) return to_fit(std::move(best));
  // Without a model, or where its regions do not hold (one spans a crease), the normals tell a
  // crease: the quadric's normals miss the points' normals near it, pieces fitted to the normal
  // clusters do not.
  const auto sharper = [&](const Candidate& c) {
    if (c.fit.holds != best.fit.holds) return c.fit.holds;
    // Both hold or both fail: the crease shows in the normals, or (noise-free data, whose normals
    // are smeared over the crease) in a much better fit, or in a quarter of the points beyond the
    // tolerance (a corner the smooth quadric misses at every point, where nothing holds).
    // (A fifth of the tolerance: a residual the smooth fit leaves below that is no crease's.)
    return c.fit.normal_rms * 1.5 + 0.5 * k_degree < best.fit.normal_rms ||
           (best.fit.rms > 0.2 * params.tolerance && c.fit.rms < 0.5 * best.fit.rms) ||
           (!best.fit.holds && 4 * c.fit.outside <= best.fit.outside);
  };
  // The greedy planes' first k groups are those plane_groups() finds for k: found once, for four.
  std::optional<std::vector<Group>> planes;
  const auto first_planes = [&](std::size_t k) {
    if (!planes) planes = plane_groups(support, 4, params.tolerance);
    return std::vector<Group>(planes->begin(), planes->begin() + static_cast<std::ptrdiff_t>(std::min(k, planes->size())));
  };
  for (int k = 2; k <= 3; ++k) {
    if (best.fit.holds && best.pieces.size() > 1) break;
    std::vector<Group> groups = cluster_normals(support, k, scratch);
    const auto means_apart = [&] {
      for (std::size_t a = 0; a < groups.size(); ++a)
        for (std::size_t b = a + 1; b < groups.size(); ++b)
          if (groups[a].empty() || groups[b].empty() ||
              angle_between(mean_normal(support, groups[a]), mean_normal(support, groups[b])) < params.crease_angle)
            return false;
      return true;
    };
    if (!means_apart()) break;
    auto pieces = refined(support, std::move(groups), params);
    if (n <= k_max_plane_support) {
      auto planar = refined(support, first_planes(static_cast<std::size_t>(k)), params);
      if (planar && planar->pieces.size() == static_cast<std::size_t>(k) && (!pieces || better_fit(*planar, *pieces)))
        pieces = std::move(planar);
    }
    if (pieces && sharper(*pieces)) best = std::move(*pieces);
    // The end of a strip narrower than the support: four faces.
    if (k == 3 && !best.fit.holds && n <= k_max_plane_support) {
      auto four = refined(support, first_planes(4), params);
      if (four && four->pieces.size() == 4 && sharper(*four)) best = std::move(*four);
    }
  }
  return to_fit(std::move(best));
}

std::array<double, 2> partition_weight(double t) {
  if (t >= 1.0) return {0.0, 0.0};
  if (t < 1.0 / 3.0) return {0.75 - 2.25 * t * t, -4.5 * t};
  return {1.125 * (1.0 - t) * (1.0 - t), -2.25 * (1.0 - t)};
}

}  // namespace scanfit::reconstruction
