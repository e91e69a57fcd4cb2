#include "scanfit/fitting/bezier.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "scanfit/core/parallel.h"

namespace scanfit {
namespace {

using Basis = Eigen::Matrix<double, 16, 1>;
using Matrix16 = Eigen::Matrix<double, 16, 16>;

constexpr double k_min_parameter = -1.0;
constexpr double k_max_parameter = 2.0;
constexpr int k_projection_steps = 30;

// Cubic Bernstein values and their first and second derivatives at t.
struct Bernstein {
  std::array<double, 4> b, d1, d2;
  explicit Bernstein(double t) {
    const double s = 1.0 - t;
    b = {s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t};
    d1 = {-3.0 * s * s, 3.0 * s * s - 6.0 * t * s, 6.0 * t * s - 3.0 * t * t, 3.0 * t * t};
    d2 = {6.0 * s, -12.0 * s + 6.0 * t, 6.0 * s - 12.0 * t, 6.0 * t};
  }
  static constexpr std::array<double, 4> d3 = {-6.0, 18.0, -18.0, 6.0};
};

Basis tensor_basis(double u, double v) {
  const Bernstein bu(u), bv(v);
  Basis basis;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) basis[4 * i + j] = bu.b[i] * bv.b[j];
  return basis;
}

// Fairness energy over [0, 1]^2 as a quadratic form in one coordinate of the control points: the
// third derivatives, int |b_uuu|^2 + 3 |b_uuv|^2 + 3 |b_uvv|^2 + |b_vvv|^2 (the rotation-invariant
// sum). It vanishes on every quadric-like patch (total degree 2 in u, v), so planes, cylinders and
// spheres pay (nearly) nothing, while a cubic wiggle the points do not ask for does. Exact by
// 4-point Gauss-Legendre quadrature (integrands of degree 6 in each variable at most).
const Matrix16& fairness_matrix() {
  static const Matrix16 matrix = [] {
    const double a = std::sqrt(3.0 / 7.0 - 2.0 / 7.0 * std::sqrt(6.0 / 5.0));
    const double b = std::sqrt(3.0 / 7.0 + 2.0 / 7.0 * std::sqrt(6.0 / 5.0));
    const double wa = (18.0 + std::sqrt(30.0)) / 36.0, wb = (18.0 - std::sqrt(30.0)) / 36.0;
    const std::array<double, 4> nodes = {-b, -a, a, b}, weights = {wb, wa, wa, wb};
    // One-dimensional integrals over [0, 1] of products of Bernstein derivatives of order 0..3.
    std::array<Eigen::Matrix4d, 4> integral;
    for (Eigen::Matrix4d& m : integral) m.setZero();
    for (int q = 0; q < 4; ++q) {
      const Bernstein f(0.5 * (nodes[q] + 1.0));
      const std::array<const std::array<double, 4>*, 4> order = {&f.b, &f.d1, &f.d2, &Bernstein::d3};
      const double w = 0.5 * weights[q];
      for (int o = 0; o < 4; ++o)
        for (int i = 0; i < 4; ++i)
          for (int k = 0; k < 4; ++k) integral[o](i, k) += w * (*order[o])[i] * (*order[o])[k];
    }
    Matrix16 m;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        for (int k = 0; k < 4; ++k)
          for (int l = 0; l < 4; ++l)
            m(4 * i + j, 4 * k + l) = integral[3](i, k) * integral[0](j, l) + 3.0 * integral[2](i, k) * integral[1](j, l) +
                                      3.0 * integral[1](i, k) * integral[2](j, l) + integral[0](i, k) * integral[3](j, l);
    return m;
  }();
  return matrix;
}

// Least-squares control points for fixed parameters: sum |b(u_k) - x_k|^2 + fairness * N * E(b),
// in coordinates centred on the points' mean (so the solve does not see their distance from the
// origin). The three coordinates share one 16 x 16 system.
bool solve_control(std::span<const Eigen::Vector3d> points, std::span<const Eigen::Vector2d> parameters,
                   double fairness, BezierPatch& patch) {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) centre += p;
  centre /= static_cast<double>(points.size());
  Matrix16 normal = Matrix16::Zero();
  Eigen::Matrix<double, 16, 3> rhs = Eigen::Matrix<double, 16, 3>::Zero();
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Basis basis = tensor_basis(parameters[k].x(), parameters[k].y());
    normal.selfadjointView<Eigen::Lower>().rankUpdate(basis);
    rhs.noalias() += basis * (points[k] - centre).transpose();
  }
  normal = normal.selfadjointView<Eigen::Lower>();
  normal += fairness * static_cast<double>(points.size()) * fairness_matrix();
  const Eigen::LDLT<Matrix16> ldlt(normal);
  if (ldlt.info() != Eigen::Success) return false;
  const Basis pivots = ldlt.vectorD().cwiseAbs();
  if (!(pivots.minCoeff() > 1e-12 * pivots.maxCoeff())) return false;
  const Eigen::Matrix<double, 16, 3> solution = ldlt.solve(rhs);
  if (!solution.allFinite()) return false;
  for (int c = 0; c < 16; ++c) patch.control[c] = centre + solution.row(c).transpose();
  return true;
}

// The tangent-distance step (squared distance minimization of Wang, Pottmann and Liu): with the
// foot points' normals n_k fixed, minimizes sum (n_k . r_k)^2 + k_tangent_weight |r_k - (n_k . r_k) n_k|^2
// + fairness * N * E(b), r_k = b(u_k) - x_k. The normal part is the distance to second order, so
// the points may slide along the surface, which plain refitting at fixed parameters forbids and
// which makes it converge slowly; the small tangential part keeps the step from drifting.
constexpr double k_tangent_weight = 0.01;

bool solve_control_tangent(std::span<const Eigen::Vector3d> points, std::span<const FootPoint> feet,
                           double fairness, BezierPatch& patch) {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) centre += p;
  centre /= static_cast<double>(points.size());
  using Matrix48 = Eigen::Matrix<double, 48, 48>;
  using Vector48 = Eigen::Matrix<double, 48, 1>;
  Matrix48 normal = Matrix48::Zero();
  Vector48 rhs = Vector48::Zero();
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Basis basis = tensor_basis(feet[k].uv.x(), feet[k].uv.y());
    const Eigen::Vector3d& n = feet[k].normal;
    const Eigen::Matrix3d metric =
        (1.0 - k_tangent_weight) * n * n.transpose() + k_tangent_weight * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d target = metric * (points[k] - centre);
    for (int a = 0; a < 16; ++a) {
      if (basis[a] == 0.0) continue;
      rhs.segment<3>(3 * a) += basis[a] * target;
      for (int c = 0; c <= a; ++c) normal.block<3, 3>(3 * a, 3 * c) += (basis[a] * basis[c]) * metric;
    }
  }
  const Matrix16& fair = fairness_matrix();
  const double weight = fairness * static_cast<double>(points.size());
  for (int a = 0; a < 16; ++a)
    for (int c = 0; c <= a; ++c) normal.block<3, 3>(3 * a, 3 * c) += weight * fair(a, c) * Eigen::Matrix3d::Identity();
  const Eigen::LDLT<Matrix48> ldlt(normal.selfadjointView<Eigen::Lower>());
  if (ldlt.info() != Eigen::Success) return false;
  const Vector48 pivots = ldlt.vectorD().cwiseAbs();
  if (!(pivots.minCoeff() > 1e-12 * pivots.maxCoeff())) return false;
  const Vector48 solution = ldlt.solve(rhs);
  if (!solution.allFinite()) return false;
  for (int c = 0; c < 16; ++c) patch.control[c] = centre + solution.segment<3>(3 * c);
  return true;
}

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
double project_all(const BezierPatch& patch, std::span<const Eigen::Vector3d> points,
                   std::span<const Eigen::Vector2d> parameters, std::vector<FootPoint>& feet) {
  feet.resize(points.size());
  parallel_for(points.size(), [&](std::size_t k) { feet[k] = project(patch, points[k], parameters[k]); });
  double sum2 = 0.0;
  for (const FootPoint& f : feet) sum2 += f.distance * f.distance;
  return std::sqrt(sum2 / static_cast<double>(points.size()));
}

}  // namespace

Eigen::Vector3d BezierPatch::point(double u, double v) const {
  const Basis basis = tensor_basis(u, v);
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int c = 0; c < 16; ++c) p += basis[c] * control[c];
  return p;
}

BezierPatch::Derivatives BezierPatch::derivatives(double u, double v) const {
  const Bernstein bu(u), bv(v);
  Derivatives d{};
  d.point = d.du = d.dv = d.duu = d.duv = d.dvv = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      const Eigen::Vector3d& p = control[4 * i + j];
      d.point += bu.b[i] * bv.b[j] * p;
      d.du += bu.d1[i] * bv.b[j] * p;
      d.dv += bu.b[i] * bv.d1[j] * p;
      d.duu += bu.d2[i] * bv.b[j] * p;
      d.duv += bu.d1[i] * bv.d1[j] * p;
      d.dvv += bu.b[i] * bv.d2[j] * p;
    }
  return d;
}

Eigen::Vector3d BezierPatch::normal(double u, double v) const {
  const Derivatives d = derivatives(u, v);
  const Eigen::Vector3d n = d.du.cross(d.dv);
  const double length = n.norm();
  return length > 0.0 ? Eigen::Vector3d(n / length) : Eigen::Vector3d::Zero();
}

FootPoint project(const BezierPatch& patch, const Eigen::Vector3d& x, const Eigen::Vector2d& start) {
  Eigen::Vector2d uv = start.cwiseMax(k_min_parameter).cwiseMin(k_max_parameter);
  BezierPatch::Derivatives d = patch.derivatives(uv.x(), uv.y());
  double f = (d.point - x).squaredNorm();
  for (int step = 0; step < k_projection_steps; ++step) {
    const Eigen::Vector3d r = d.point - x;
    const Eigen::Vector2d gradient(r.dot(d.du), r.dot(d.dv));
    // Newton on half the squared distance; Gauss-Newton (the first fundamental form) where the
    // full Hessian is not positive, as it may be far from the surface on its concave side.
    Eigen::Matrix2d hessian;
    hessian << d.du.dot(d.du) + r.dot(d.duu), d.du.dot(d.dv) + r.dot(d.duv), d.du.dot(d.dv) + r.dot(d.duv),
        d.dv.dot(d.dv) + r.dot(d.dvv);
    Eigen::LLT<Eigen::Matrix2d> llt(hessian);
    if (llt.info() != Eigen::Success) {
      hessian << d.du.dot(d.du), d.du.dot(d.dv), d.du.dot(d.dv), d.dv.dot(d.dv);
      llt.compute(hessian);
      if (llt.info() != Eigen::Success) break;
    }
    const Eigen::Vector2d delta = -llt.solve(gradient);
    if (!delta.allFinite()) break;
    // Halve the step until the distance falls: the projection never ends farther than it began.
    bool improved = false;
    for (double scale = 1.0; scale > 1e-4; scale *= 0.5) {
      const Eigen::Vector2d trial = (uv + scale * delta).cwiseMax(k_min_parameter).cwiseMin(k_max_parameter);
      const BezierPatch::Derivatives dt = patch.derivatives(trial.x(), trial.y());
      const double ft = (dt.point - x).squaredNorm();
      if (ft < f) {
        const double moved = (trial - uv).norm();
        uv = trial;
        d = dt;
        f = ft;
        improved = true;
        if (moved < 1e-12) step = k_projection_steps;  // converged to rounding
        break;
      }
    }
    if (!improved) break;
  }
  FootPoint foot;
  foot.uv = uv;
  foot.point = d.point;
  const Eigen::Vector3d n = d.du.cross(d.dv);
  foot.normal = n.norm() > 0.0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::Zero();
  foot.distance = std::sqrt(f);
  return foot;
}

BezierFit fit_bezier(std::span<const Eigen::Vector3d> points, const BezierFitParams& params) {
  if (points.size() < 3) return {};
  // The least-squares plane: its two largest principal directions parametrize the points.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) centre += p;
  centre /= static_cast<double>(points.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) covariance += (p - centre) * (p - centre).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  const Eigen::Vector3d a = solver.eigenvectors().col(2), b = solver.eigenvectors().col(1);
  std::vector<Eigen::Vector2d> parameters(points.size());
  for (std::size_t k = 0; k < points.size(); ++k)
    parameters[k] = {(points[k] - centre).dot(a), (points[k] - centre).dot(b)};
  return fit_bezier_from(points, std::move(parameters), params);
}

BezierFit fit_bezier_from(std::span<const Eigen::Vector3d> points, std::vector<Eigen::Vector2d> parameters,
                          const BezierFitParams& params) {
  BezierFit fit;
  if (points.size() < 3 || parameters.size() != points.size() || !normalize(parameters)) return fit;
  if (!solve_control(points, parameters, params.fairness, fit.patch)) return fit;
  std::vector<FootPoint> feet;
  fit.rms = project_all(fit.patch, points, parameters, feet);
  fit.rms_history.push_back(fit.rms);
  // Each round tries the tangent-distance step first and falls back to refitting at the corrected
  // parameters (which cannot raise the residual, but crawls).
  std::vector<Eigen::Vector2d> corrected(points.size());
  std::vector<FootPoint> trial_feet;
  for (int round = 0; round < params.max_corrections; ++round) {
    for (std::size_t k = 0; k < points.size(); ++k) corrected[k] = feet[k].uv;
    BezierPatch patch;
    double rms = std::numeric_limits<double>::infinity();
    if (solve_control_tangent(points, feet, params.fairness, patch))
      rms = project_all(patch, points, corrected, trial_feet);
    if (!(rms < fit.rms)) {
      if (!normalize(corrected) || !solve_control(points, corrected, params.fairness, patch)) break;
      rms = project_all(patch, points, corrected, trial_feet);
    }
    if (!(rms < fit.rms)) break;  // a round that would not lower the residual is not kept
    const bool small = rms > fit.rms * (1.0 - params.min_improvement);
    fit.patch = patch;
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

}  // namespace scanfit
