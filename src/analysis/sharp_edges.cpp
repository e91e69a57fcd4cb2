#include "scanfit/analysis/sharp_edges.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/Geometry>

#include "core/huge_pages.h"
#include "scanfit/analysis/percentile.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/fitting/height_field.h"
#include "scanfit/neighbors/graph.h"
#include "scanfit/neighbors/grid_sample.h"
#include "scanfit/neighbors/kdtree.h"

namespace scanfit {
namespace {

// Multiple of the median G1 noise above which the fitted normal disagrees with the local one
// more than noise explains (the median G1 of a smooth noisy surface is its noise level).
constexpr double k_g1_candidate = 3.0;
// Rings of the graph that widen the candidates to the crease line between two flanks.
constexpr int k_candidate_rings = 2;
// Fewest points on each side of a split: a plane from fewer is mostly noise.
constexpr std::size_t k_min_side = 5;
// Splits of the coarse pass over a ball (every ball size / this many points).
constexpr std::size_t k_coarse_splits = 32;
// How much better than one quadric two sides must explain a ball, in units of the noise variance:
// on a smooth surface the best of all splits gains a few sigma^2 (chi-square of a couple of degrees
// of freedom, maximised over the splits), on a crease the gain grows with the points in the ball.
constexpr double k_min_improvement = 25.0;
// Two sides must describe the ball to the noise (a crease) rather than approximate a bend (a
// fillet, whose sagitta over the ball leaves a residual): at most this multiple of sigma^2.
constexpr double k_max_plane_variance = 2.0;
// Or, where the data are cleaner than the shape is flat (a CAD mesh, whose sides curve within the
// ball), at most this share of one quadric's residual variance: the crease, not the sides' bend,
// is what the quadric could not follow.
constexpr double k_max_plane_share = 0.1;
// Default test ball: the curvature radius (which follows the noise) within these bounds in local
// spacings (fewer than about 30 points make noisy planes; more than 6 spacings reach the next
// crease of a detailed part).
constexpr double k_min_test_spacings = 3.0;
constexpr double k_max_test_spacings = 6.0;
// Cell of the grid sample of candidates that get the test, in median spacings: about one in
// four of them on a surface.
constexpr double k_test_cell_spacings = 2.0;
// A candidate gets its own test when the crease its nearest tested neighbour located passes
// within the sharp band plus this many local spacings (the line's uncertainty a couple of spacings away).
constexpr double k_test_slack_spacings = 2.0;
// The sampled neighbours a candidate consults (any of them locating a crease near it will do).
constexpr std::size_t k_tested_neighbors = 4;
// ... and where they are crowded (corners), this many: past the crowded ones to the creases' lines.
constexpr std::size_t k_crowded_neighbors = 16;
// Smallest noise scale of those tests, in local spacings.
constexpr double k_min_noise_spacings = 0.02;

// Each side of a crease is h = c0 + c1 a + c2 b + c3 b^2 in the test frame (a across the crease,
// b along it): a plane across, bent along the crease, so a crease round a hole or a boss (a
// circle of a few tens of spacings) is as good a crease as a straight one. Across the crease a
// side stays a plane, so a fillet (bent across) still fits worse than one quadric. The fifth
// term, c4 a^2, bends a side across too; it serves only to measure the angle at the crease line.
using SideTerms = Eigen::Matrix<double, 5, 1>;
constexpr int k_plane_terms = 4;
SideTerms side_terms(const Eigen::Vector3d& p) {
  SideTerms x;
  x << 1.0, p.x(), p.y(), p.y() * p.y(), p.x() * p.x();
  return x;
}

// Moments of the points (a, b, h) for a least-squares side.
struct Moments {
  Eigen::Matrix<double, 5, 5> A = Eigen::Matrix<double, 5, 5>::Zero();
  SideTerms b = SideTerms::Zero();
  double hh = 0.0;
  void add(const Eigen::Vector3d& p) {
    const SideTerms x = side_terms(p);
    A.noalias() += x * x.transpose();
    b += x * p.z();
    hh += p.z() * p.z();
  }
  Moments operator-(const Moments& o) const { return {A - o.A, b - o.b, hh - o.hh}; }
};

// Side of the moments with its first `Terms` terms (the others zero) and its residual; false when
// the points do not determine it. Closed-form inverse for the plane terms: this runs for every
// split of every candidate's ball.
template <int Terms>
bool fit_side(const Moments& m, SideTerms& side, double& residual) {
  const auto A = m.A.topLeftCorner<Terms, Terms>();
  const auto b = m.b.head<Terms>();
  Eigen::Matrix<double, Terms, 1> solution;
  // Coordinates are in units of the ball radius, so the pivots' scale is that of the count.
  const double count = m.A(0, 0);
  if constexpr (Terms <= 4) {
    Eigen::Matrix<double, Terms, Terms> inverse;
    bool invertible = false;
    double scale = 1e-12;
    for (int t = 0; t < Terms; ++t) scale *= count;
    A.computeInverseWithCheck(inverse, invertible, scale);
    if (!invertible) return false;
    solution = inverse * b;
  } else {
    const Eigen::LDLT<Eigen::Matrix<double, Terms, Terms>> ldlt(A);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-9 * count)) return false;
    solution = ldlt.solve(b);
  }
  side = SideTerms::Zero();
  side.head<Terms>() = solution;
  residual = std::max(0.0, m.hh - solution.dot(b));
  return true;
}

// Angle between the sides' normals where they meet across the vertex (b = 0), each side bent
// across: zero where two surfaces join tangentially (a fillet's end), the crease's angle at a
// crease. They meet where (l0 - r0) + (l1 - r1) a + (l4 - r4) a^2 = 0, at the root nearest
// `near`, or where they come closest if they do not meet.
double meeting_angle(const SideTerms& left, const SideTerms& right, double near) {
  const SideTerms d = left - right;
  double a = near;
  if (std::abs(d[4]) > 1e-12 * (std::abs(d[1]) + std::abs(d[0]))) {
    const double discriminant = d[1] * d[1] - 4.0 * d[4] * d[0];
    if (discriminant < 0.0) {
      a = -d[1] / (2.0 * d[4]);
    } else {
      const double root = std::sqrt(discriminant);
      const double first = (-d[1] + root) / (2.0 * d[4]), second = (-d[1] - root) / (2.0 * d[4]);
      a = std::abs(first - near) <= std::abs(second - near) ? first : second;
    }
  } else if (std::abs(d[1]) > 0.0) {
    a = -d[0] / d[1];
  }
  const auto normal = [a](const SideTerms& side) {
    return Eigen::Vector3d(-(side[1] + 2.0 * side[4] * a), -side[2], 1.0).normalized();
  };
  return std::acos(std::clamp(normal(left).dot(normal(right)), -1.0, 1.0));
}

// The crease where two sides meet, as the line of their tangent planes at b = 0 (across the
// vertex): the planes n . x = c with n = (-c1, -c2, 1).
struct CreaseLine {
  Eigen::Vector3d left_normal = Eigen::Vector3d::UnitZ(), right_normal = Eigen::Vector3d::UnitZ();
  double left_offset = 0.0, right_offset = 0.0;

  // Euclidean distance from q to the line, the least |x - q| with both plane equations met:
  // f' G^-1 f for the planes' residuals f at q and their normals' Gram matrix G.
  double distance(const Eigen::Vector3d& q) const {
    const Eigen::Vector2d f(left_normal.dot(q) - left_offset, right_normal.dot(q) - right_offset);
    Eigen::Matrix2d gram;
    gram << left_normal.squaredNorm(), left_normal.dot(right_normal), left_normal.dot(right_normal),
        right_normal.squaredNorm();
    const double det = gram.determinant();
    if (!(det > 1e-12 * gram(0, 0) * gram(1, 1))) return std::numeric_limits<double>::infinity();  // parallel planes
    return std::sqrt(std::max(0.0, f.dot(gram.inverse() * f)));
  }
};

// Area within the unit ball of the plane n . x = c on the side of the plane m . x = d where
// `inside` lies: the disc the ball cuts from the first plane, less the segment beyond their line.
double side_area(const Eigen::Vector3d& n, double c, const Eigen::Vector3d& m, double d, const Eigen::Vector3d& inside) {
  const Eigen::Vector3d unit = n.normalized();
  const double height = c / n.norm();  // of the plane above the ball's centre
  const double disc2 = 1.0 - height * height;
  if (!(disc2 > 0.0)) return 0.0;
  const double disc = std::sqrt(disc2);
  // m . x - d restricted to the plane changes along the projection of m, at the rate |projection|.
  const double rate = (m - m.dot(unit) * unit).norm();
  if (!(rate > 0.0)) return std::numbers::pi * disc2;
  const double keep = m.dot(inside) >= d ? 1.0 : -1.0;
  // Distance from the disc's centre to the line, positive when the centre lies on the other side.
  const double beyond = std::clamp(-keep * (m.dot(height * unit) - d) / rate, -disc, disc);
  return disc2 * std::acos(beyond / disc) - beyond * std::sqrt(disc2 - beyond * beyond);
}

struct Crease {
  double angle = 0.0;        // between the sides' normals at the line, radians
  double improvement = 0.0;  // residual of one quadric over the ball minus that of the two sides
  double variance = 0.0;     // residual variance of the two sides (per degree of freedom)
  double quadric_variance = 0.0;  // that of one quadric
  double area = 0.0;              // of the two sides within the ball, in units of the radius squared
  double meeting_angle = 0.0;     // between the sides bent across where they meet (meeting_angle())
  CreaseLine line;
};

// A candidate's two-sided test, kept for the candidates near it.
struct CreaseTest {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // across, along, normal
  double radius = 0.0;
  double spacing = 0.0;  // sqrt(area per point) of the two sides in the ball, model units
  Crease crease;
  bool passed = false;  // a crease by every criterion but the distance
  // Every criterion but the sides' variance: more than two surfaces in the ball (a corner, a strip
  // between close creases), which two sides cannot describe to the noise.
  bool crowded = false;

  // Distance from p to the located crease line, model units.
  double distance(const Eigen::Vector3d& p) const {
    return crease.line.distance(axes.transpose() * (p - origin) / radius) * radius;
  }
};

// The best split of `local`, sorted along a, into two planar sides: their terms, residual (sum of
// squared heights), perpendicular residual (of distances) and the moments of the left side and of all.
struct Split {
  double residual = std::numeric_limits<double>::infinity();
  double perpendicular = 0.0;
  SideTerms left = SideTerms::Zero(), right = SideTerms::Zero();
  Moments left_moments, total;
};

// Every `stride`-th split first, then every split around the best of those: the residual changes
// slowly from one split to the next, and the fits are the test's main cost. False when no split
// has fits on both sides.
bool best_split(std::span<const Eigen::Vector3d> local, std::vector<Moments>& prefix, Split& split) {
  const std::size_t first = k_min_side, last = local.size() - k_min_side;
  const std::size_t stride = std::max<std::size_t>(1, local.size() / k_coarse_splits);
  // The moments of the first k points are kept only at the coarse splits (prefix[j] at split
  // first + j stride) and at the end; others are summed on from the one before, in the same order.
  const std::size_t coarse_count = (last - first) / stride + 1;
  prefix.resize(coarse_count + 1);
  {
    Moments sum;
    std::size_t k = 0;
    for (std::size_t j = 0; j < coarse_count; ++j) {
      for (; k < first + j * stride; ++k) sum.add(local[k]);
      prefix[j] = sum;
    }
    for (; k < local.size(); ++k) sum.add(local[k]);
    prefix[coarse_count] = sum;
  }
  split.total = prefix[coarse_count];
  // Distances to a side, not heights: a steep side's heights exaggerate its noise.
  const auto slope2 = [](const SideTerms& side) { return 1.0 + side.segment<2>(1).squaredNorm(); };
  const auto try_sides = [&](const Moments& left_moments, const Moments& right_moments) {
    SideTerms left, right;
    double left_residual, right_residual;
    if (!fit_side<k_plane_terms>(left_moments, left, left_residual) ||
        !fit_side<k_plane_terms>(right_moments, right, right_residual) ||
        !(left_residual + right_residual < split.residual))
      return false;
    split.residual = left_residual + right_residual;
    split.perpendicular = left_residual / slope2(left) + right_residual / slope2(right);
    split.left = left;
    split.right = right;
    split.left_moments = left_moments;
    return true;
  };
  std::size_t coarse = 0;
  for (std::size_t j = 0; j < coarse_count; ++j)
    if (try_sides(prefix[j], split.total - prefix[j])) coarse = first + j * stride;
  if (!std::isfinite(split.residual)) return false;
  const std::size_t fine_begin = std::max(first, coarse - std::min(coarse, stride - 1));
  const std::size_t fine_end = std::min(last, coarse + stride - 1);
  // From the coarse split at or before fine_begin (fine_begin >= first).
  const std::size_t from = (fine_begin - first) / stride;
  Moments running = prefix[from];
  std::size_t k = first + from * stride;
  for (; k < fine_begin; ++k) running.add(local[k]);
  for (; k <= fine_end; running.add(local[k++]))
    if (k != coarse) try_sides(running, split.total - running);
  return true;
}

// Best two-sided split of `local` (vertex at the origin, coordinates in units of the ball radius,
// a across the supposed crease); false when no split has enough points on both sides.
bool locate_crease(std::vector<Eigen::Vector3d>& local, std::vector<Moments>& prefix, Crease& crease) {
  if (local.size() < 2 * k_min_side) return false;
  std::sort(local.begin(), local.end(), [](const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
    return p.x() < q.x() || (p.x() == q.x() && (p.y() < q.y() || (p.y() == q.y() && p.z() < q.z())));
  });
  Split split;
  if (!best_split(local, prefix, split)) return false;
  const double best = split.residual;
  const SideTerms& best_left = split.left;
  const SideTerms& best_right = split.right;
  const Moments& best_left_moments = split.left_moments;
  const Moments& total = split.total;
  HeightField quadric;
  HeightFitStats stats;
  if (!fit_height_field(local, {}, 2, 1.0, quadric, &stats)) return false;
  constexpr double k_side_parameters = 2 * 4 + 1;  // two sides and the split
  crease.improvement = stats.residual - best;
  crease.variance = split.perpendicular / (double(local.size()) - k_side_parameters);
  crease.quadric_variance = stats.residual / double(local.size() - 6);
  crease.line.left_normal = Eigen::Vector3d(-best_left[1], -best_left[2], 1.0);
  crease.line.right_normal = Eigen::Vector3d(-best_right[1], -best_right[2], 1.0);
  crease.line.left_offset = best_left[0];
  crease.line.right_offset = best_right[0];
  crease.angle = std::acos(std::clamp(crease.line.left_normal.normalized().dot(crease.line.right_normal.normalized()), -1.0, 1.0));
  const Moments right = total - best_left_moments;
  SideTerms left_bent, right_bent;
  double left_residual, right_residual;
  const double plane_line_a =
      best_left[1] != best_right[1] ? -(best_left[0] - best_right[0]) / (best_left[1] - best_right[1]) : 0.0;
  crease.meeting_angle = fit_side<5>(best_left_moments, left_bent, left_residual) &&
                                 fit_side<5>(right, right_bent, right_residual)
                             ? meeting_angle(left_bent, right_bent, plane_line_a)
                             : 0.0;
  const auto centroid = [](const Moments& m) -> Eigen::Vector3d {
    return Eigen::Vector3d(m.A(0, 1), m.A(0, 2), m.b(0)) / m.A(0, 0);
  };
  crease.area = side_area(crease.line.left_normal, crease.line.left_offset, crease.line.right_normal,
                          crease.line.right_offset, centroid(best_left_moments)) +
                side_area(crease.line.right_normal, crease.line.right_offset, crease.line.left_normal,
                          crease.line.left_offset, centroid(right));
  return true;
}

// Candidates: 1/|k_max| < factor l_avg, or G1 noise above k_g1_candidate x its median; then
// widened by k_candidate_rings rings of the graph.
std::vector<std::uint8_t> nominate_candidates(const NeighborGraph& graph, const CurvatureResult& curvature,
                                              std::span<const float> spacing, double factor) {
  const std::size_t n = spacing.size();
  std::vector<double> g1;
  g1.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (curvature.fitted[i]) g1.push_back(curvature.noise_g1[i]);
  const double g1_limit = k_g1_candidate * percentile(std::move(g1), 50.0);

  std::vector<std::uint8_t> candidate(n, 0);
  parallel_for(n, [&](std::size_t i) {
    if (!curvature.fitted[i]) return;
    const double k_max = std::max(std::abs(curvature.k1[i]), std::abs(curvature.k2[i]));
    candidate[i] = k_max * factor * spacing[i] > 1.0 || curvature.noise_g1[i] > g1_limit;
  });
  for (int ring = 0; ring < k_candidate_rings; ++ring) {
    std::vector<std::uint8_t> wider = candidate;
    parallel_for(n, [&](std::size_t i) {
      if (wider[i] || !curvature.fitted[i]) return;
      for (std::uint32_t j : graph.neighbors(std::uint32_t(i)))
        if (candidate[j]) {
          wider[i] = 1;
          break;
        }
    });
    candidate.swap(wider);
  }
  return candidate;
}

// The candidates with a spacing, and the grid sample of them (cells of k_test_cell_spacings
// median spacings) whose tests run first.
struct TestSample {
  std::vector<std::uint32_t> candidates;
  std::vector<std::uint32_t> tested;  // vertex ids
  std::vector<Eigen::Vector3f> tested_positions;
};

TestSample sample_candidates(const Shape& shape, std::span<const std::uint8_t> candidate, std::span<const float> spacing) {
  TestSample sample;
  std::vector<double> candidate_spacing;
  for (std::size_t i = 0; i < candidate.size(); ++i)
    if (candidate[i] && spacing[i] > 0.0f) {
      sample.candidates.push_back(std::uint32_t(i));
      candidate_spacing.push_back(spacing[i]);
    }
  std::vector<Eigen::Vector3f> candidate_positions(sample.candidates.size());
  for (std::size_t k = 0; k < sample.candidates.size(); ++k) candidate_positions[k] = shape.positions[sample.candidates[k]];
  sample.tested = grid_sample(candidate_positions, k_test_cell_spacings * percentile(std::move(candidate_spacing), 50.0));
  sample.tested_positions.resize(sample.tested.size());
  for (std::size_t t = 0; t < sample.tested.size(); ++t) {
    sample.tested[t] = sample.candidates[sample.tested[t]];
    sample.tested_positions[t] = shape.positions[sample.tested[t]];
  }
  return sample;
}

// The two-sided test at a vertex, over a ball of the test radius in the vertex's curvature frame.
class CreaseTester {
 public:
  struct Scratch {
    std::vector<Neighbor> ball;
    std::vector<Eigen::Vector3d> local;
    std::vector<Moments> prefix;
  };

  CreaseTester(const Shape& shape, const KdTree& tree, const CurvatureResult& curvature, std::span<const float> spacing,
               const SharpEdgeParams& params)
      : shape_(shape),
        tree_(tree),
        curvature_(curvature),
        spacing_(spacing),
        params_(params),
        min_angle_(1.0 / params.factor) {}

  CreaseTest operator()(std::uint32_t i, Scratch& scratch) const {
    CreaseTest test;
    test.radius = params_.test_radius > 0.0 ? params_.test_radius * spacing_[i]
                                            : std::clamp(curvature_.radius, k_min_test_spacings * double(spacing_[i]),
                                                         k_max_test_spacings * double(spacing_[i]));
    tree_.radius_unordered(shape_.positions[i], static_cast<float>(test.radius), scratch.ball);
    // Frame: u across the crease (direction of the larger |k|), v along it, h the fitted normal;
    // coordinates in units of the ball radius so that the moments are conditioned alike.
    const Eigen::Vector3d normal = curvature_.normals[i].cast<double>();
    const bool first = std::abs(curvature_.k1[i]) >= std::abs(curvature_.k2[i]);
    const Eigen::Vector3d across = (first ? curvature_.d1[i] : curvature_.d2[i]).cast<double>();
    test.axes << across, normal.cross(across), normal;
    test.origin = shape_.positions[i].cast<double>();
    scratch.local.clear();
    for (const Neighbor& nb : scratch.ball)
      scratch.local.push_back(test.axes.transpose() * (shape_.positions[nb.index].cast<double>() - test.origin) /
                              test.radius);
    // Clean data (a CAD mesh) has almost no noise; then the planes' own model error over a
    // ball of curved sides sets the scale instead.
    const double sigma = std::max(curvature_.noise_sigma, k_min_noise_spacings * spacing_[i]);
    const double noise2 = sigma * sigma, min_gain = k_min_improvement * noise2;
    const double radius2 = test.radius * test.radius;
    const Crease& crease = test.crease;
    const bool creased = locate_crease(scratch.local, scratch.prefix, test.crease) && crease.angle > min_angle_ &&
                         crease.meeting_angle > min_angle_ && crease.improvement * radius2 > min_gain;
    const bool described =
        crease.variance < std::max(k_max_plane_variance * noise2 / radius2, k_max_plane_share * crease.quadric_variance);
    test.passed = creased && described;
    test.crowded = creased && !described;
    test.spacing = test.radius * std::sqrt(crease.area / double(scratch.ball.size()));
    return test;
  }

 private:
  const Shape& shape_;
  const KdTree& tree_;
  const CurvatureResult& curvature_;
  std::span<const float> spacing_;
  const SharpEdgeParams& params_;
  const double min_angle_;
};

// Every candidate near a crease line that one of its sampled neighbours located decides by its own
// test (the sampled ones by theirs, the others by a new one), which decides as if every candidate
// had had one; `sharp` set where it passed. Returns the new tests made.
std::size_t decide_candidates(const Shape& shape, const TestSample& sample, std::span<const CreaseTest> tests,
                              const CreaseTester& run_test, std::span<const float> spacing, double width,
                              std::vector<std::uint8_t>& sharp) {
  const KdTree tested_tree(sample.tested_positions);
  std::vector<std::uint8_t> tested_own(shape.size(), 0);
  // Crowded balls (three surfaces: a corner, a narrow strip) count on clouds only. A mesh's
  // segmentation never enters a sharp vertex, and strips between close creases flagged across
  // their width (fandisk's) would leave no room for their own regions.
  const bool crowded_count = !shape.is_mesh();
  parallel_for_chunks(sample.candidates.size(), [&](std::size_t begin, std::size_t end) {
    CreaseTester::Scratch scratch;
    std::vector<Neighbor> nearest;
    for (std::size_t k = begin; k < end; ++k) {
      const std::uint32_t i = sample.candidates[k];
      tested_tree.knn(shape.positions[i], k_tested_neighbors, nearest);
      const Eigen::Vector3d p = shape.positions[i].cast<double>();
      const double reach = (width + k_test_slack_spacings) * spacing[i];
      const auto locate = [&] {
        return std::find_if(nearest.begin(), nearest.end(), [&](const Neighbor& nb) {
          return tests[nb.index].passed && tests[nb.index].distance(p) <= reach;
        });
      };
      auto located = locate();
      // Around a corner every nearby ball is crowded: the creases are located farther along them.
      if (located == nearest.end() && crowded_count &&
          std::any_of(nearest.begin(), nearest.end(), [&](const Neighbor& nb) { return tests[nb.index].crowded; })) {
        tested_tree.knn(shape.positions[i], k_crowded_neighbors, nearest);
        located = locate();
      }
      if (located == nearest.end()) continue;
      const bool sampled = nearest[0].distance2 == 0.0f;
      const CreaseTest own = sampled ? tests[nearest[0].index] : run_test(i, scratch);
      tested_own[i] = !sampled;
      // A cloud's l_avg from its curvature ball reads low near a crease (the ball holds both
      // sides, more surface than the disc the estimate assumes); the test's two sides measure it.
      const double band = width * (shape.is_mesh() ? double(spacing[i]) : own.spacing);
      // A crowded ball's own line is the best split of three surfaces: the crease a neighbour
      // located, with two sides only, is where the vertex lies.
      const bool crowded = own.crowded && crowded_count;
      sharp[i] = own.passed ? own.distance(p) <= band : crowded && tests[located->index].distance(p) <= band;
    }
  });
  return static_cast<std::size_t>(std::count(tested_own.begin(), tested_own.end(), 1));
}

}  // namespace

std::vector<float> local_spacing(const Shape& shape, const NeighborGraph& graph, const CurvatureResult& curvature) {
  const std::size_t n = shape.size();
  std::vector<float> spacing = detail::huge_page_vector(n, 0.0f);
  parallel_for(n, [&](std::size_t i) {
    if (shape.is_mesh() && i < graph.size() && !graph.neighbors(std::uint32_t(i)).empty()) {
      double sum = 0.0;
      for (std::uint32_t j : graph.neighbors(std::uint32_t(i))) sum += (shape.positions[j] - shape.positions[i]).norm();
      spacing[i] = static_cast<float>(sum / double(graph.neighbors(std::uint32_t(i)).size()));
    } else if (i < curvature.ball_size.size() && curvature.ball_size[i] > 0) {
      spacing[i] = static_cast<float>(curvature.radius * std::sqrt(std::numbers::pi / curvature.ball_size[i]));
    }
  });
  return spacing;
}

// The test of detect_sharp_edges(), in full. Candidates are widened by two rings of `graph` (the
// crease line itself has a symmetric, quiet G1). The test runs first on a grid sample of the
// candidates (cells of two median spacings), then on the candidates within the band plus two
// spacings of a crease one of their four nearest sampled ones located, so most candidates far from
// a crease cost one lookup. Each tested ball is split by every line across the direction of largest
// curvature; each side is h = c0 + c1 a + c2 b + c3 b^2 (so creases round holes and bosses
// qualify), and the split whose two sides leave the least residual locates the crease where their
// planes meet. The vertex is sharp when the two sides explain the ball better than one quadric by
// more than 25 sigma^2 (sigma the fits' noise; a fillet is a quadric and fails this) and leave at
// most 2 sigma^2 per point (so a rounded edge wider than the noise is not a crease) or, on data
// cleaner than that, a tenth of the quadric's residual variance (sides that bend within the ball);
// when they meet at more than 1/factor radians (the turn a radius of factor l_avg makes over one
// spacing), both as planes and as sides bent across (so a tangent join, such as a fillet's end, is
// not a crease); and when the vertex is within `width` l_avg of the crease line. For a cloud that
// l_avg is the test's own, sqrt(area / points) of the two sides within its ball, because the
// curvature ball's estimate reads low near a crease. A ball that passes every criterion but the
// sides' variance is crowded: it holds more than two surfaces (a corner, a strip between close
// creases), and on a cloud its vertex is sharp when it lies within the band of the crease line a
// neighbour's passed test located (around a corner, among its sixteen nearest sampled tests, past
// the crowded ones).
SharpEdges detect_sharp_edges(const Shape& shape, const KdTree& tree, const NeighborGraph& graph,
                              const CurvatureResult& curvature, std::span<const float> spacing,
                              const SharpEdgeParams& params) {
  if (!(params.factor > 0.0)) throw InputError::parameter("sharp edges", "factor", "> 0", params.factor);
  if (!(params.width > 0.0)) throw InputError::parameter("sharp edges", "width", "> 0", params.width);
  if (!(params.test_radius == 0.0 || params.test_radius > params.width))
    throw InputError::parameter("sharp edges", "test_radius", "0 or > width", params.test_radius);
  const std::size_t n = shape.size();
  if (spacing.size() != n || curvature.k1.size() != n || graph.size() != n)
    throw InputError("sharp edges: sizes of spacing, curvature and graph must match the shape");
  SharpEdges result;
  result.sharp.assign(n, 0);
  if (n == 0) return result;

  const std::vector<std::uint8_t> candidate = nominate_candidates(graph, curvature, spacing, params.factor);
  // The tests run first on a grid sample of the candidates; then only the candidates near a crease
  // line one of those located get their own test.
  const TestSample sample = sample_candidates(shape, candidate, spacing);
  const CreaseTester run_test(shape, tree, curvature, spacing, params);
  std::vector<CreaseTest> tests = detail::huge_page_vector(sample.tested.size(), CreaseTest{});
  parallel_for_chunks(
      sample.tested.size(),
      [&](std::size_t begin, std::size_t end) {
        CreaseTester::Scratch scratch;
        for (std::size_t t = begin; t < end; ++t) tests[t] = run_test(sample.tested[t], scratch);
      },
      16);
  const std::size_t own_tests =
      tests.empty() ? 0 : decide_candidates(shape, sample, tests, run_test, spacing, params.width, result.sharp);
  result.tested = tests.size() + own_tests;
  result.candidates = static_cast<std::size_t>(std::count(candidate.begin(), candidate.end(), 1));
  result.count = static_cast<std::size_t>(std::count(result.sharp.begin(), result.sharp.end(), 1));
  return result;
}

}  // namespace scanfit
