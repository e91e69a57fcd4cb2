#include "scanfit/fitting/spline.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include "fitting/bernstein.h"
#include "fitting/foot_point.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"

namespace scanfit {
namespace {

using detail::Bernstein;

// One direction's clamped uniform knot vector (0, 0, 0, 0, 1/n, ..., 1, 1, 1, 1) in Bezier form:
// on span a, B-spline a + r (r = 0..3) is sum_i extraction[a](r, i) B_i(t), t = n u - a.
struct Knots {
  int spans = 1;
  std::vector<Eigen::Matrix4d> extraction;

  explicit Knots(int n) : spans(n), extraction(n) {
    std::vector<double> knots(n + 7);
    for (int k = 0; k < n + 7; ++k) knots[k] = std::clamp(k - 3, 0, n) / static_cast<double>(n);
    // Cox-de Boor (The NURBS Book, A2.2) evaluates span a's polynomial pieces; four samples and the
    // Bernstein collocation matrix give their Bezier coefficients.
    Eigen::Matrix4d collocation, values;
    for (int q = 0; q < 4; ++q) {
      const Bernstein b(q / 3.0);
      for (int i = 0; i < 4; ++i) collocation(i, q) = b.b[i];
    }
    const Eigen::Matrix4d inverse = collocation.inverse();
    for (int a = 0; a < n; ++a) {
      const int s = a + 3;
      for (int q = 0; q < 4; ++q) {
        const double u = (a + q / 3.0) / n;
        std::array<double, 4> N{1.0, 0.0, 0.0, 0.0}, left{}, right{};
        for (int j = 1; j <= 3; ++j) {
          left[j] = u - knots[s + 1 - j];
          right[j] = knots[s + j] - u;
          double saved = 0.0;
          for (int r = 0; r < j; ++r) {
            const double temp = N[r] / (right[r + 1] + left[j - r]);
            N[r] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
          }
          N[j] = saved;
        }
        for (int r = 0; r < 4; ++r) values(r, q) = N[r];
      }
      extraction[a] = values * inverse;
    }
  }

  int span(double u) const { return std::clamp(static_cast<int>(std::floor(u * spans)), 0, spans - 1); }

  // The four B-splines nonzero on span a, at u.
  Eigen::Vector4d values(int a, double u) const {
    const Bernstein b(u * spans - a);
    return extraction[a] * Eigen::Map<const Eigen::Vector4d>(b.b.data());
  }

  // int_0^1 of the products of the o-th derivatives of span a's four B-splines, in its own
  // parameter t = n u - a: 4 x 4.
  Eigen::Matrix4d gram(int a, int order) const {
    return extraction[a] * detail::bernstein_integrals()[order] * extraction[a].transpose();
  }
};

// Points a span needs for its fairness to be weighed in its own parameters (a bicubic patch's controls).
constexpr std::size_t k_span_held = 16;

// Third-derivative fairness energy, int |s_uuu|^2 + 3 |s_uuv|^2 + 3 |s_uvv|^2 + |s_vvv|^2 (the
// rotation-invariant sum; zero on every surface of total degree 2), as a quadratic form in one
// coordinate of the control points: span by span, a 16 x 16 block of one-dimensional Gram matrices.
// For 1 x 1 it is the Bezier patch's. A span its points hold (k_span_held) weighs it in its own
// parameters (t = n u - a); an emptier one over [0, 1]^2, n^(2o - 1) times more per direction and
// derivative order o. Over [0, 1]^2 everywhere, the energy grows as the 4th power of the span count
// against the points: refined splines, and large regions, were held far off their points (a lobed
// sheet 1200 mm long, 16 x 9 spans: 0.065 mm RMS from its true surface; 0.009 weighed per span).
// In its own parameters everywhere, it no longer holds the spans no point reaches (the corners of
// a region's parameter box), and they fold.
Eigen::MatrixXd fairness_matrix(const Knots& ku, const Knots& kv, std::span<const std::size_t> span_points) {
  const int columns = kv.spans + 3, unknowns = (ku.spans + 3) * columns;
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(unknowns, unknowns);
  constexpr std::array<double, 4> k_binomial{1.0, 3.0, 3.0, 1.0};
  for (int a = 0; a < ku.spans; ++a)
    for (int b = 0; b < kv.spans; ++b) {
      const bool held = span_points[a * kv.spans + b] >= k_span_held;
      Eigen::Matrix<double, 16, 16> block = Eigen::Matrix<double, 16, 16>::Zero();
      for (int o = 0; o < 4; ++o) {
        const double chain = held ? 1.0 : std::pow(ku.spans, 2 * o - 1) * std::pow(kv.spans, 2 * (3 - o) - 1);
        const Eigen::Matrix4d gu = ku.gram(a, o), gv = kv.gram(b, 3 - o);
        for (int l = 0; l < 16; ++l)
          for (int c = 0; c < 16; ++c) block(l, c) += k_binomial[o] * chain * gu(l / 4, c / 4) * gv(l % 4, c % 4);
      }
      for (int l = 0; l < 16; ++l)
        for (int c = 0; c < 16; ++c)
          out((a + l / 4) * columns + b + l % 4, (a + c / 4) * columns + b + c % 4) += block(l, c);
    }
  return out;
}

}  // namespace

SplineSurface::SplineSurface() : control_(16, Eigen::Vector3d::Zero()) { build(); }

SplineSurface::SplineSurface(int spans_u, int spans_v, std::vector<Eigen::Vector3d> control)
    : spans_u_(spans_u), spans_v_(spans_v), control_(std::move(control)) {
  if (spans_u < 1 || spans_v < 1) throw InputError("spline: spans must be at least 1");
  if (control_.size() != static_cast<std::size_t>(spans_u + 3) * static_cast<std::size_t>(spans_v + 3))
    throw InputError("spline: " + std::to_string(spans_u) + " x " + std::to_string(spans_v) + " spans need " +
                     std::to_string((spans_u + 3) * (spans_v + 3)) + " control points, not " + std::to_string(control_.size()));
  build();
}

SplineSurface::SplineSurface(const BezierPatch& patch) : control_(patch.control.begin(), patch.control.end()) { build(); }

void SplineSurface::build() {
  const Knots ku(spans_u_), kv(spans_v_);
  const int columns = spans_v_ + 3;
  patches_.assign(static_cast<std::size_t>(spans_u_ * spans_v_), BezierPatch{});
  for (int a = 0; a < spans_u_; ++a)
    for (int b = 0; b < spans_v_; ++b) {
      BezierPatch& patch = patches_[a * spans_v_ + b];
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
          Eigen::Vector3d p = Eigen::Vector3d::Zero();
          for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c)
              p += ku.extraction[a](r, i) * kv.extraction[b](c, j) * control_[(a + r) * columns + (b + c)];
          patch.control[4 * i + j] = p;
        }
    }
  const int grid_u = 2 * std::max(spans_u_, 4) + 1, grid_v = 2 * std::max(spans_v_, 4) + 1;
  grid_points_.clear();
  grid_parameters_.clear();
  for (int a = 0; a < grid_u; ++a)
    for (int b = 0; b < grid_v; ++b) {
      const Eigen::Vector2d uv(a / double(grid_u - 1), b / double(grid_v - 1));
      grid_parameters_.push_back(uv);
      grid_points_.push_back(point(uv.x(), uv.y()));
    }
}

SplineSurface::Derivatives SplineSurface::derivatives(double u, double v) const {
  const double nu = spans_u_, nv = spans_v_;
  const int a = std::clamp(static_cast<int>(std::floor(u * nu)), 0, spans_u_ - 1);
  const int b = std::clamp(static_cast<int>(std::floor(v * nv)), 0, spans_v_ - 1);
  Derivatives d = patches_[a * spans_v_ + b].derivatives(u * nu - a, v * nv - b);
  d.du *= nu;
  d.dv *= nv;
  d.duu *= nu * nu;
  d.duv *= nu * nv;
  d.dvv *= nv * nv;
  return d;
}

Eigen::Vector3d SplineSurface::point(double u, double v) const {
  const int a = std::clamp(static_cast<int>(std::floor(u * spans_u_)), 0, spans_u_ - 1);
  const int b = std::clamp(static_cast<int>(std::floor(v * spans_v_)), 0, spans_v_ - 1);
  return patches_[a * spans_v_ + b].point(u * spans_u_ - a, v * spans_v_ - b);
}

Eigen::Vector3d SplineSurface::normal(double u, double v) const {
  const Derivatives d = derivatives(u, v);
  const Eigen::Vector3d n = d.du.cross(d.dv);
  const double length = n.norm();
  return length > 0.0 ? Eigen::Vector3d(n / length) : Eigen::Vector3d::Zero();
}

Eigen::Vector2d SplineSurface::min_parameter() const { return {-1.0 / spans_u_, -1.0 / spans_v_}; }
Eigen::Vector2d SplineSurface::max_parameter() const { return {1.0 + 1.0 / spans_u_, 1.0 + 1.0 / spans_v_}; }

Eigen::Vector2d SplineSurface::coarse_start(const Eigen::Vector3d& x) const {
  std::size_t best = 0;
  double best_distance = std::numeric_limits<double>::infinity();
  for (std::size_t g = 0; g < grid_points_.size(); ++g) {
    const double d = (grid_points_[g] - x).squaredNorm();
    if (d < best_distance) best_distance = d, best = g;
  }
  return grid_parameters_[best];
}

FootPoint project(const SplineSurface& surface, const Eigen::Vector3d& x, const Eigen::Vector2d& start) {
  return detail::newton_foot_point([&](double u, double v) { return surface.derivatives(u, v); }, x, start,
                                   surface.min_parameter(), surface.max_parameter());
}

namespace {

// The tangent-distance step (squared distance minimization of Wang, Pottmann and Liu): with the
// foot points' normals n_k fixed, minimizes sum (n_k . r_k)^2 + w |r_k - (n_k . r_k) n_k|^2
// + fairness * N * E(s), r_k = s(u_k) - x_k. The normal part is the distance to second order, so
// the points may slide along the surface, which plain refitting at fixed parameters forbids and
// which makes it converge slowly; the tangential part keeps the step from drifting. Its weight w
// is adapted like a Levenberg-Marquardt damping: near the points (distances small against the
// curvature radius) the tangent plane is a good model and w = 1e-4 (min_tangent_weight) converges in a few rounds;
// far from them (a first fit of one span to a large panel) a small w overshoots, so a round that
// does not lower the RMS is retried with 10 w, and w = 1 is the plain refit.
constexpr double k_first_tangent_weight = 0.01;
// Points per unit of assembly work: a fixed size, so the sums do not depend on the thread count.
constexpr std::size_t k_chunk = 2048;

// Sums of one chunk of the points of one span: b b' and b x' over the 16 B-splines nonzero there
// and, for the tangent step, g g' and g (n . x) with g = b (x) n.
struct SpanSums {
  int a = 0, b = 0;
  Eigen::Matrix<double, 16, 16> bb = Eigen::Matrix<double, 16, 16>::Zero();
  Eigen::Matrix<double, 16, 3> bx = Eigen::Matrix<double, 16, 3>::Zero();
  Eigen::Matrix<double, 48, 48> gg = Eigen::Matrix<double, 48, 48>::Zero();
  Eigen::Matrix<double, 48, 1> gx = Eigen::Matrix<double, 48, 1>::Zero();
};

// Least squares for the control points of a spans_u x spans_v spline at fixed parameters, in
// coordinates centred on the points' mean: sum |s(u_k) - x_k|^2 + fairness * N * E(s) (x, y, z share
// one system), or the tangent-distance objective above (one system of three times the size).
// assemble() once per set of parameters, then solve with any weight. A solve returns false when its
// system is singular to rounding.
class ControlSolver {
 public:
  ControlSolver(std::span<const Eigen::Vector3d> points, int spans_u, int spans_v, double fairness)
      : points_(points), ku_(spans_u), kv_(spans_v), columns_(spans_v + 3), unknowns_((spans_u + 3) * (spans_v + 3)) {
    centre_.setZero();
    for (const Eigen::Vector3d& p : points) centre_ += p;
    centre_ /= static_cast<double>(points.size());
    fairness_weight_ = fairness * static_cast<double>(points.size());
  }

  // With `feet` (one per point, at `parameters`), also the sums of the tangent-distance step.
  void assemble(std::span<const Eigen::Vector2d> parameters, std::span<const FootPoint> feet) {
    std::vector<std::size_t> span_points;
    const std::vector<SpanSums> sums = accumulate(parameters, feet, span_points);
    fairness_ = fairness_weight_ * fairness_matrix(ku_, kv_, span_points);
    const int m = unknowns_;
    // setZero() keeps the storage of a system of the same size: each correction round assembles one.
    points_normal_.setZero(m, m);
    points_rhs_.setZero(m, 3);
    normal_normal_.setZero(feet.empty() ? 0 : 3 * m, feet.empty() ? 0 : 3 * m);
    normal_rhs_.setZero(feet.empty() ? 0 : 3 * m);
    for (const SpanSums& s : sums) {
      const Eigen::Matrix<double, 16, 16> bb = s.bb.selfadjointView<Eigen::Lower>();
      for (int l = 0; l < 16; ++l) {
        points_rhs_.row(index(s, l)) += s.bx.row(l);
        for (int c = 0; c < 16; ++c) points_normal_(index(s, l), index(s, c)) += bb(l, c);
      }
      if (feet.empty()) continue;
      const Eigen::Matrix<double, 48, 48> gg = s.gg.selfadjointView<Eigen::Lower>();
      for (int l = 0; l < 48; ++l) {
        const int row = 3 * index(s, l / 3) + l % 3;
        normal_rhs_[row] += s.gx[l];
        for (int c = 0; c < 48; ++c) normal_normal_(row, 3 * index(s, c / 3) + c % 3) += gg(l, c);
      }
    }
  }

  bool solve_points(SplineSurface& out) const {
    Eigen::MatrixXd normal = points_normal_ + fairness_;
    Eigen::MatrixXd solution;
    if (!factor_and_solve(normal, points_rhs_, solution)) return false;
    out = surface_from(solution);
    return true;
  }

  // Needs assemble() with feet. Factors in the solver's own buffer (3 unknowns a control point: a
  // fresh copy per solve cost more than the factorization).
  bool solve_tangent(double weight, SplineSurface& out) {
    const int m = unknowns_;
    tangent_.noalias() = (1.0 - weight) * normal_normal_;
    Eigen::MatrixXd rhs = (1.0 - weight) * normal_rhs_;
    for (int r = 0; r < m; ++r)
      for (int d = 0; d < 3; ++d) {
        rhs(3 * r + d, 0) += weight * points_rhs_(r, d);
        // The fairness term acts on each coordinate alone and is not weighted.
        for (int c = 0; c < m; ++c) tangent_(3 * r + d, 3 * c + d) += weight * points_normal_(r, c) + fairness_(r, c);
      }
    const Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(tangent_);
    Eigen::MatrixXd solution;
    if (!solved(llt, rhs, solution)) return false;
    out = surface_from(solution.reshaped(3, m).transpose());
    return true;
  }

  // sum_k |a(u_k) - b(u_k)|^2 over the assembled points: trace(D' G D), D the control differences.
  double squared_difference(const SplineSurface& a, const SplineSurface& b) const {
    Eigen::MatrixXd d(unknowns_, 3);
    for (int c = 0; c < unknowns_; ++c) d.row(c) = (a.control()[c] - b.control()[c]).transpose();
    return (d.transpose() * points_normal_ * d).trace();
  }

  // The plain refit with SplineTargetFit::refit()'s weighted target points added, the fairness term
  // on the change from `start`.
  bool solve_targets(std::span<const SeamTarget> targets, double weight, const SplineSurface& start,
                     SplineSurface& out) const {
    Eigen::MatrixXd normal = points_normal_ + fairness_;
    Eigen::MatrixXd held(unknowns_, 3);
    for (int c = 0; c < unknowns_; ++c) held.row(c) = (start.control()[c] - centre_).transpose();
    Eigen::MatrixXd rhs = points_rhs_ + fairness_ * held;
    for (const SeamTarget& t : targets) {
      const SpanSums at{.a = ku_.span(t.parameters.x()), .b = kv_.span(t.parameters.y())};
      const Eigen::Vector4d nu = ku_.values(at.a, t.parameters.x()), nv = kv_.values(at.b, t.parameters.y());
      const Eigen::RowVector3d y = (t.point - centre_).transpose();
      for (int l = 0; l < 16; ++l) {
        const double bl = weight * nu[l / 4] * nv[l % 4];
        rhs.row(index(at, l)) += bl * y;
        for (int c = 0; c < 16; ++c) normal(index(at, l), index(at, c)) += bl * nu[c / 4] * nv[c % 4];
      }
    }
    Eigen::MatrixXd solution;
    if (!factor_and_solve(normal, rhs, solution)) return false;
    out = surface_from(solution);
    return true;
  }

 private:
  int index(const SpanSums& s, int l) const { return (s.a + l / 4) * columns_ + (s.b + l % 4); }

  // The points grouped by span (counting sort, so in index order within a span), cut into chunks.
  std::vector<SpanSums> accumulate(std::span<const Eigen::Vector2d> parameters, std::span<const FootPoint> feet,
                                   std::vector<std::size_t>& span_points) const {
    const int spans = ku_.spans * kv_.spans;
    std::vector<std::uint32_t> span_of(points_.size());
    std::vector<std::size_t> first(spans + 1, 0);
    for (std::size_t k = 0; k < points_.size(); ++k) {
      span_of[k] = static_cast<std::uint32_t>(ku_.span(parameters[k].x()) * kv_.spans + kv_.span(parameters[k].y()));
      ++first[span_of[k] + 1];
    }
    span_points.assign(first.begin() + 1, first.end());
    for (int s = 0; s < spans; ++s) first[s + 1] += first[s];
    std::vector<std::uint32_t> order(points_.size());
    std::vector<std::size_t> next(first.begin(), first.end() - 1);
    for (std::size_t k = 0; k < points_.size(); ++k) order[next[span_of[k]]++] = static_cast<std::uint32_t>(k);
    // Reserved: a SpanSums is 21 kB, and a growing vector of them would copy each several times.
    std::size_t chunks = 0;
    for (int s = 0; s < spans; ++s) chunks += (first[s + 1] - first[s] + k_chunk - 1) / k_chunk;
    std::vector<SpanSums> sums;
    sums.reserve(chunks);
    std::vector<std::pair<std::size_t, std::size_t>> ranges;
    ranges.reserve(chunks);
    for (int s = 0; s < spans; ++s)
      for (std::size_t begin = first[s]; begin < first[s + 1]; begin += k_chunk) {
        sums.push_back({.a = s / kv_.spans, .b = s % kv_.spans});
        ranges.emplace_back(begin, std::min(begin + k_chunk, first[s + 1]));
      }
    parallel_for(
        sums.size(),
        [&](std::size_t c) {
          // Blocks of points make the sums matrix products (rank-k updates), several times faster
          // than one rank-one update per point.
          constexpr int k_block = 64;
          SpanSums& out = sums[c];
          Eigen::Matrix<double, 16, k_block> basis;
          Eigen::Matrix<double, k_block, 3> centred;
          Eigen::Matrix<double, 48, k_block> spread;  // b (x) n per point
          Eigen::Matrix<double, k_block, 1> height;   // n . x per point
          for (std::size_t begin = ranges[c].first; begin < ranges[c].second; begin += k_block) {
            const int count = static_cast<int>(std::min<std::size_t>(k_block, ranges[c].second - begin));
            for (int q = 0; q < count; ++q) {
              const std::size_t k = order[begin + q];
              const Eigen::Vector4d nu = ku_.values(out.a, parameters[k].x()), nv = kv_.values(out.b, parameters[k].y());
              for (int i = 0; i < 4; ++i) basis.col(q).segment<4>(4 * i) = nu[i] * nv;
              centred.row(q) = (points_[k] - centre_).transpose();
              if (feet.empty()) continue;
              const Eigen::Vector3d& n = feet[k].normal;
              for (int l = 0; l < 16; ++l) spread.col(q).segment<3>(3 * l) = basis(l, q) * n;
              height[q] = n.dot(centred.row(q).transpose());
            }
            out.bb.selfadjointView<Eigen::Lower>().rankUpdate(basis.leftCols(count));
            out.bx.noalias() += basis.leftCols(count) * centred.topRows(count);
            if (feet.empty()) continue;
            out.gg.selfadjointView<Eigen::Lower>().rankUpdate(spread.leftCols(count));
            out.gx.noalias() += spread.leftCols(count) * height.head(count);
          }
        },
        1);
    return sums;
  }

  // Cholesky, refused when a pivot is below 1e-12 of the largest (a span without points and
  // without fairness, or points that do not determine the surface).
  static bool factor_and_solve(Eigen::MatrixXd& normal, const Eigen::MatrixXd& rhs, Eigen::MatrixXd& solution) {
    return solved(Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower>(normal), rhs, solution);
  }

  static bool solved(const Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower>& llt, const Eigen::MatrixXd& rhs,
                     Eigen::MatrixXd& solution) {
    if (llt.info() != Eigen::Success) return false;
    const Eigen::VectorXd pivots = llt.matrixLLT().diagonal().cwiseAbs2();
    if (!(pivots.minCoeff() > 1e-12 * pivots.maxCoeff())) return false;
    solution = llt.solve(rhs);
    return solution.allFinite();
  }

  // `solution` holds one control point (minus the centre) per row.
  SplineSurface surface_from(const Eigen::MatrixXd& solution) const {
    std::vector<Eigen::Vector3d> control(unknowns_);
    for (int c = 0; c < unknowns_; ++c) control[c] = centre_ + solution.row(c).transpose();
    return {ku_.spans, kv_.spans, std::move(control)};
  }

  std::span<const Eigen::Vector3d> points_;
  Knots ku_, kv_;
  int columns_ = 0, unknowns_ = 0;
  Eigen::Vector3d centre_;
  double fairness_weight_ = 0.0;
  Eigen::MatrixXd fairness_;                    // of the assembled parameters' spans
  Eigen::MatrixXd points_normal_, points_rhs_;  // sum b b', sum b x'
  Eigen::MatrixXd normal_normal_;               // sum g g', g = b (x) n
  Eigen::VectorXd normal_rhs_;                  // sum g (n . x)
  Eigen::MatrixXd tangent_;                     // solve_tangent()'s system, factored in place
};

// Maps parameters affinely onto [0, 1]^2 by their extent; false when they span no area.
bool normalize(std::vector<Eigen::Vector2d>& parameters) {
  Eigen::Vector2d low = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d high = -low;
  for (const Eigen::Vector2d& t : parameters) {
    low = low.cwiseMin(t);
    high = high.cwiseMax(t);
  }
  const Eigen::Vector2d extent = high - low;
  if (!(extent.minCoeff() > 0.0) || !extent.allFinite()) return false;
  for (Eigen::Vector2d& t : parameters) t = (t - low).cwiseQuotient(extent);
  return true;
}

// Projects every point from its parameter; returns the RMS distance and fills `feet`.
double project_all(const SplineSurface& surface, std::span<const Eigen::Vector3d> points,
                   std::span<const Eigen::Vector2d> parameters, std::vector<FootPoint>& feet) {
  feet.resize(points.size());
  parallel_for(points.size(), [&](std::size_t k) { feet[k] = project(surface, points[k], parameters[k]); });
  double sum2 = 0.0;
  for (const FootPoint& f : feet) sum2 += f.distance * f.distance;
  return std::sqrt(sum2 / static_cast<double>(points.size()));
}

}  // namespace

SplineFit fit_spline_from(std::span<const Eigen::Vector3d> points, std::vector<Eigen::Vector2d> parameters, int spans_u,
                          int spans_v, const SplineFitParams& params) {
  SplineFit fit;
  if (points.size() < 16 || parameters.size() != points.size() || spans_u < 1 || spans_v < 1 || !normalize(parameters))
    return fit;
  ControlSolver solver(points, spans_u, spans_v, params.fairness);
  solver.assemble(parameters, {});
  if (!solver.solve_points(fit.surface)) return fit;
  std::vector<FootPoint> feet;
  fit.rms = project_all(fit.surface, points, parameters, feet);
  fit.rms_history.push_back(fit.rms);
  // Each round tries the tangent-distance step at the current weight, then at larger ones, and last
  // the plain refit at the corrected parameters (which cannot raise the residual, but crawls).
  std::vector<Eigen::Vector2d> corrected(points.size());
  std::vector<FootPoint> trial_feet;
  double weight = k_first_tangent_weight;
  for (int round = 0; round < params.max_corrections; ++round) {
    for (std::size_t k = 0; k < points.size(); ++k) corrected[k] = feet[k].uv;
    solver.assemble(corrected, feet);
    SplineSurface surface;
    double rms = std::numeric_limits<double>::infinity();
    for (; weight < 1.0; weight *= 10.0)
      if (solver.solve_tangent(weight, surface) && (rms = project_all(surface, points, corrected, trial_feet)) < fit.rms) break;
    if (rms < fit.rms) {
      weight = std::max(weight / 10.0, params.min_tangent_weight);
    } else {
      weight = k_first_tangent_weight;
      if (!normalize(corrected)) break;
      solver.assemble(corrected, {});
      if (!solver.solve_points(surface)) break;
      rms = project_all(surface, points, corrected, trial_feet);
    }
    if (!(rms < fit.rms)) break;  // a round that would not lower the residual is not kept
    const bool small = rms > fit.rms * (1.0 - params.min_improvement);
    fit.surface = std::move(surface);
    fit.rms = rms;
    fit.rms_history.push_back(rms);
    feet.swap(trial_feet);
    if (small) break;
  }
  fit.parameters.resize(points.size());
  fit.max = 0.0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    fit.parameters[k] = feet[k].uv;
    fit.max = std::max(fit.max, feet[k].distance);
  }
  fit.ok = true;
  return fit;
}

namespace {

// The points' parameters for a fit from scratch: their least-squares plane, its two largest
// principal directions, turned; `extent` the box's sides.
std::vector<Eigen::Vector2d> plane_parameters(std::span<const Eigen::Vector3d> points, Eigen::Vector2d& extent) {
  // The least-squares plane: its two largest principal directions parametrize the points.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) centre += p;
  centre /= static_cast<double>(points.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) covariance += (p - centre) * (p - centre).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(covariance);
  const Eigen::Vector3d a = eigen.eigenvectors().col(2), b = eigen.eigenvectors().col(1);
  std::vector<Eigen::Vector2d> plane(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) plane[k] = {(points[k] - centre).dot(a), (points[k] - centre).dot(b)};
  // Turned in the plane to the smallest box (3 degree steps): the spans cover the points' box, and
  // the principal axes' box of a region that is not a rectangle along them (a sheet's diagonal
  // half) holds empty corners, so the spans are longer on the points than their count says (0.065
  // mm RMS where the turned box gives 0.051 at about the same span length, a merged piece of
  // `generate hood`; its sheet stayed in two to six pieces on three of five scans without it).
  const auto sides = [&](const Eigen::Matrix2d& turn) {
    Eigen::Vector2d low = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), high = -low;
    for (const Eigen::Vector2d& t : plane) {
      const Eigen::Vector2d r = turn * t;
      low = low.cwiseMin(r), high = high.cwiseMax(r);
    }
    return (high - low).eval();
  };
  Eigen::Matrix2d best_turn = Eigen::Matrix2d::Identity();
  extent = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  for (int step = 0; step < 30; ++step) {
    const Eigen::Matrix2d turn = Eigen::Rotation2Dd(step * 3.0 * std::numbers::pi / 180.0).toRotationMatrix().transpose();
    const Eigen::Vector2d e = sides(turn);
    if (e.prod() < extent.prod()) extent = e, best_turn = turn;
  }
  for (Eigen::Vector2d& t : plane) t = best_turn * t;
  return plane;
}

}  // namespace

bool refinement_pays(double rms_before, double rms_after, double added_controls, std::size_t points) {
  const double kept = std::max(0.0, 1.0 - 4.0 * added_controls / static_cast<double>(points));
  return rms_after < rms_before * std::sqrt(kept);
}

SplineFit fit_spline(std::span<const Eigen::Vector3d> points, const SplineFitParams& params) {
  if (points.size() < 16) return {};
  Eigen::Vector2d extent;
  std::vector<Eigen::Vector2d> plane = plane_parameters(points, extent);
  const std::size_t most_controls = points.size() / std::max<std::size_t>(params.points_per_control, 1);
  auto allowed = [&](int su, int sv) {
    return su <= params.max_spans && sv <= params.max_spans &&
           static_cast<std::size_t>((su + 3) * (sv + 3)) <= most_controls;
  };
  if (params.span_length > 0.0) {
    // Spans about that long; longer where the points would not hold that many.
    for (double length = params.span_length;; length *= 1.1) {
      const auto spans = [&](double e) {
        const double most = std::max(params.max_spans, 1);
        return static_cast<int>(std::clamp(std::ceil(e / length - 0.25), 1.0, most));
      };
      const int su = spans(extent.x()), sv = spans(extent.y());
      if (allowed(su, sv) || (su == 1 && sv == 1)) return fit_spline_from(points, std::move(plane), su, sv, params);
    }
  }
  SplineFit fit = fit_spline_from(points, plane, 1, 1, params);
  // Parameter correction from the plane can end in a poorer minimum at one span count than at the
  // one before (on the panel's upper piece 4 x 1 and 4 x 2 are worse than 3 x 1, 6 x 2 far better),
  // so the search goes on past refinements that do not pay and ends at the fourth in a row.
  constexpr int k_patience = 4;
  int su = 1, sv = 1, misses = 0;
  const auto controls = [](int u, int v) { return static_cast<double>((u + 3) * (v + 3)); };
  while (fit.ok && !(params.target_rms > 0.0 && fit.rms <= params.target_rms)) {
    // One more span where the spans are longer (or where the other direction is at its cap).
    const bool along_u = extent.x() / su >= extent.y() / sv;
    std::pair<int, int> next_spans = along_u ? std::pair{su + 1, sv} : std::pair{su, sv + 1};
    if (!allowed(next_spans.first, next_spans.second))
      next_spans = along_u ? std::pair{su, sv + 1} : std::pair{su + 1, sv};
    if (!allowed(next_spans.first, next_spans.second)) break;
    std::tie(su, sv) = next_spans;
    // From the plane's parameters again, not the coarser fit's feet: corrections bend those to
    // make up for the missing spans, and a finer fit started there stays near them (on the panel,
    // 2 x 1 from the feet of 1 x 1 ends at 0.079 mm RMS, from the plane at 0.032).
    SplineFit next = fit_spline_from(points, plane, su, sv, params);
    // A refinement pays when it lowers the RMS; without a target, significantly (refinement_pays()).
    const double added = controls(su, sv) - controls(fit.surface.spans_u(), fit.surface.spans_v());
    const bool pays =
        params.target_rms > 0.0 ? next.rms < fit.rms : refinement_pays(fit.rms, next.rms, added, points.size());
    if (next.ok && pays) {
      fit = std::move(next);
      misses = 0;
    } else if (++misses == k_patience) {
      break;
    }
  }
  return fit;
}

// The solver's sums only: it reads the points (a span it keeps) in its constructor and assemble().
struct SplineTargetFit::Solver {
  Solver(const SplineSurface& start, std::span<const Eigen::Vector3d> points, double fairness)
      : solver(points, start.spans_u(), start.spans_v(), fairness), start(start), points(points.size()) {}
  ControlSolver solver;
  SplineSurface start;
  std::size_t points;
};

SplineTargetFit::SplineTargetFit(const SplineSurface& start, std::span<const Eigen::Vector3d> points,
                                 std::span<const Eigen::Vector2d> parameters, double fairness) {
  if (points.empty() || parameters.size() != points.size())
    throw InputError("spline: a target fit needs points, one parameter pair each");
  solver_ = std::make_unique<Solver>(start, points, fairness);
  solver_->solver.assemble(parameters, {});
}

SplineTargetFit::~SplineTargetFit() = default;
SplineTargetFit::SplineTargetFit(SplineTargetFit&&) noexcept = default;
SplineTargetFit& SplineTargetFit::operator=(SplineTargetFit&&) noexcept = default;

std::optional<SplineSurface> SplineTargetFit::refit(std::span<const SeamTarget> targets, double weight) const {
  SplineSurface out;
  if (!solver_->solver.solve_targets(targets, weight, solver_->start, out)) return std::nullopt;
  return out;
}

double SplineTargetFit::rms_difference(const SplineSurface& a, const SplineSurface& b) const {
  const SplineSurface& own = solver_->start;
  if (a.spans_u() != own.spans_u() || a.spans_v() != own.spans_v() || b.spans_u() != a.spans_u() ||
      b.spans_v() != a.spans_v())
    throw InputError("spline: rms_difference needs splines of the fit's spans");
  return std::sqrt(std::max(0.0, solver_->solver.squared_difference(a, b)) / static_cast<double>(solver_->points));
}

}  // namespace scanfit
