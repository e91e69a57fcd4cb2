#include "scanfit/fitting/primitive_fit.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/fitting/height_field.h"
#include "scanfit/fitting/spline.h"

namespace scanfit {
namespace {

constexpr int k_max_dof = 6;
using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, k_max_dof, k_max_dof>;
using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, k_max_dof, 1>;
// Fixed chunks make the reductions independent of the thread count.
constexpr std::size_t k_chunk = 4096;

int dof(SurfaceKind kind) {
  switch (kind) {
    case SurfaceKind::Plane: return 3;
    case SurfaceKind::Sphere: return 4;
    case SurfaceKind::Cylinder: return 5;
    case SurfaceKind::Cone: return 6;
    case SurfaceKind::Bezier:  // fitted apart (fit_spline), never by the LM below; 16 points at least
    case SurfaceKind::Spline: return 16;
  }
  return 0;
}

// A primitive in the conditioned frame q = (p - centre) / scale, in the parametrisation LM works in:
// plane n.q = radius; sphere |q - point| = radius; cylinder axis through `point` (the foot of the
// origin) with radius; cone: at `point` (the foot of the origin) the radius is `radius` and it grows
// with tan(angle) along +axis. The cone never goes through its apex here, so small half-angles are
// as well conditioned as the cylinder they tend to.
struct Local {
  SurfaceKind kind = SurfaceKind::Plane;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double radius = 0.0;
  double angle = 0.0;
};

// A local with the tangent basis (u, v) of its axis, fixed for one linearisation.
struct Linearization {
  Local at;
  Eigen::Vector3d u, v;
  double ca = 1.0, sa = 0.0;
  explicit Linearization(const Local& local) : at(local) {
    const LocalFrame frame = LocalFrame::from_normal(Eigen::Vector3d::Zero(), local.axis);
    u = frame.axes.col(0);
    v = frame.axes.col(1);
    ca = std::cos(local.angle);
    sa = std::sin(local.angle);
  }
};

// Signed distance of conditioned point q, and its gradient in the tangent parameters when J is set.
double residual(const Linearization& lin, const Eigen::Vector3d& q, double* J) {
  const Local& x = lin.at;
  switch (x.kind) {
    case SurfaceKind::Plane:
      if (J) J[0] = lin.u.dot(q), J[1] = lin.v.dot(q), J[2] = -1.0;
      return x.axis.dot(q) - x.radius;
    case SurfaceKind::Sphere: {
      const Eigen::Vector3d w = q - x.point;
      const double rho = w.norm();
      if (J) {
        const Eigen::Vector3d e = rho > 0.0 ? Eigen::Vector3d(w / rho) : Eigen::Vector3d::UnitZ();
        J[0] = -e.x(), J[1] = -e.y(), J[2] = -e.z(), J[3] = -1.0;
      }
      return rho - x.radius;
    }
    case SurfaceKind::Cylinder:
    case SurfaceKind::Cone: {
      const Eigen::Vector3d w = q - x.point;
      const double h = w.dot(x.axis);
      const Eigen::Vector3d radial = w - h * x.axis;
      const double rho = radial.norm();
      const Eigen::Vector3d e = rho > 0.0 ? Eigen::Vector3d(radial / rho) : lin.u;
      const double eu = e.dot(lin.u), ev = e.dot(lin.v);
      if (x.kind == SurfaceKind::Cylinder) {
        if (J) J[0] = -h * eu, J[1] = -h * ev, J[2] = -eu, J[3] = -ev, J[4] = -1.0;
        return rho - x.radius;
      }
      // d = (rho - r) cos a - h sin a: the distance to the meridian line.
      if (J) {
        J[0] = -lin.ca * h * eu - lin.sa * w.dot(lin.u);
        J[1] = -lin.ca * h * ev - lin.sa * w.dot(lin.v);
        J[2] = -lin.ca * eu, J[3] = -lin.ca * ev, J[4] = -lin.ca;
        J[5] = -(rho - x.radius) * lin.sa - h * lin.ca;
      }
      return (rho - x.radius) * lin.ca - h * lin.sa;
    }
    case SurfaceKind::Bezier:
    case SurfaceKind::Spline: break;
  }
  return 0.0;
}

Local retract(const Linearization& lin, const Vec& d) {
  Local x = lin.at;
  if (x.kind == SurfaceKind::Sphere) {
    x.point += d.head<3>();
    x.radius += d[3];
    return x;
  }
  x.axis = (x.axis + d[0] * lin.u + d[1] * lin.v).normalized();
  if (x.kind == SurfaceKind::Plane) {
    x.radius += d[2];
    return x;
  }
  x.point += d[2] * lin.u + d[3] * lin.v;
  x.radius += d[4];
  double shift = -x.point.dot(x.axis);  // back to the foot of the origin on the turned axis
  x.point += shift * x.axis;
  if (x.kind == SurfaceKind::Cone) {
    x.angle += d[5];
    x.radius += shift * std::tan(x.angle);
  }
  return x;
}

struct Frame {
  Eigen::Vector3d centre;
  double scale;
  Eigen::Vector3d to_local(const Eigen::Vector3d& p) const { return (p - centre) / scale; }
};

struct Normal {
  Mat H;
  Vec g;
  double cost = 0.0;
};

Normal accumulate(const Linearization& lin, std::span<const Eigen::Vector3d> points, const Frame& frame,
                  std::span<const std::uint8_t> use) {
  const int k = dof(lin.at.kind);
  const std::size_t chunks = (points.size() + k_chunk - 1) / k_chunk;
  std::vector<Normal> partial(chunks);
  parallel_for(
      chunks,
      [&](std::size_t c) {
        Normal& n = partial[c];
        n.H = Mat::Zero(k, k);
        n.g = Vec::Zero(k);
        double J[k_max_dof];
        for (std::size_t i = c * k_chunk; i < std::min(points.size(), (c + 1) * k_chunk); ++i) {
          if (!use.empty() && !use[i]) continue;
          const double r = residual(lin, frame.to_local(points[i]), J);
          const Eigen::Map<const Vec> j(J, k);
          n.H.selfadjointView<Eigen::Lower>().rankUpdate(j);
          n.g += r * j;
          n.cost += r * r;
        }
      },
      1);
  Normal total{Mat::Zero(k, k), Vec::Zero(k), 0.0};
  for (const Normal& n : partial) {
    total.H += n.H;
    total.g += n.g;
    total.cost += n.cost;
  }
  total.H = total.H.selfadjointView<Eigen::Lower>();
  return total;
}

double cost(const Local& x, std::span<const Eigen::Vector3d> points, const Frame& frame,
            std::span<const std::uint8_t> use) {
  const Linearization lin(x);
  const std::size_t chunks = (points.size() + k_chunk - 1) / k_chunk;
  std::vector<double> partial(chunks, 0.0);
  parallel_for(
      chunks,
      [&](std::size_t c) {
        for (std::size_t i = c * k_chunk; i < std::min(points.size(), (c + 1) * k_chunk); ++i) {
          if (!use.empty() && !use[i]) continue;
          const double r = residual(lin, frame.to_local(points[i]), nullptr);
          partial[c] += r * r;
        }
      },
      1);
  double total = 0.0;
  for (const double p : partial) total += p;
  return total;
}

Vec solve(const Mat& H, const Vec& g, double lambda) {
  Mat A = H;
  // Marquardt's scaling, plus a floor so a gauge-free direction (a huge-radius fit) stays solvable.
  const double floor = 1e-15 * std::max(1.0, H.diagonal().maxCoeff());
  for (int i = 0; i < A.rows(); ++i) A(i, i) += lambda * H(i, i) + floor;
  return A.ldlt().solve(-g);
}

Local levenberg_marquardt(Local x, std::span<const Eigen::Vector3d> points, const Frame& frame,
                          std::span<const std::uint8_t> use, int max_iterations, int& iterations) {
  Linearization lin(x);
  Normal n = accumulate(lin, points, frame, use);
  double lambda = 1e-3;
  for (int it = 0; it < max_iterations; ++it) {
    ++iterations;
    const Vec step = solve(n.H, n.g, lambda);
    const Local trial = retract(lin, step);
    const double trial_cost = cost(trial, points, frame, use);
    if (std::isfinite(trial_cost) && trial_cost <= n.cost) {
      // Done at round-off: a tiny step, no relative progress, or residuals of 1e-14 of the scale.
      const bool done = step.norm() < 1e-13 || n.cost - trial_cost <= 1e-12 * n.cost ||
                        trial_cost <= 1e-28 * static_cast<double>(points.size());
      x = trial;
      lin = Linearization(x);
      n = accumulate(lin, points, frame, use);
      lambda = std::max(lambda / 3.0, 1e-12);
      if (done) break;
    } else {
      lambda *= 4.0;
      if (lambda > 1e12) break;
    }
  }
  return x;
}

// Smallest-eigenvalue eigenvector and all eigenvectors of a symmetric 3 x 3 matrix, ascending.
Eigen::Matrix3d eigenvectors(const Eigen::Matrix3d& M) { return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(M).eigenvectors(); }

// Kasa circle through 2D points: minimises sum (x^2 + y^2 + D x + E y + F)^2.
bool circle_fit(const std::vector<Eigen::Vector2d>& xy, Eigen::Vector2d& centre, double& radius) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const Eigen::Vector2d& p : xy) {
    const Eigen::Vector3d row(p.x(), p.y(), 1.0);
    A += row * row.transpose();
    b -= row * p.squaredNorm();
  }
  const Eigen::Vector3d s = A.ldlt().solve(b);
  centre = -0.5 * s.head<2>();
  const double r2 = centre.squaredNorm() - s[2];
  if (!(r2 > 0.0) || !std::isfinite(r2)) return false;
  radius = std::sqrt(r2);
  return true;
}

std::vector<Eigen::Vector3d> sample(std::span<const Eigen::Vector3d> points, const Frame& frame, std::size_t limit) {
  const std::size_t stride = std::max<std::size_t>(1, (points.size() + limit - 1) / std::max<std::size_t>(limit, 1));
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < points.size(); i += stride) out.push_back(frame.to_local(points[i]));
  return out;
}

// Axis candidates: the principal axes, and with normals the direction they are perpendicular to.
std::vector<Eigen::Vector3d> axis_candidates(const std::vector<Eigen::Vector3d>& q, std::span<const Eigen::Vector3d> normals,
                                             std::size_t stride, SurfaceKind kind) {
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : q) scatter += p * p.transpose();
  const Eigen::Matrix3d axes = eigenvectors(scatter);
  std::vector<Eigen::Vector3d> out{axes.col(0), axes.col(1), axes.col(2)};
  if (!normals.empty()) {
    Eigen::Matrix3d nn = Eigen::Matrix3d::Zero();
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    std::size_t count = 0;
    for (std::size_t i = 0; i < normals.size(); i += stride, ++count) {
      nn += normals[i] * normals[i].transpose();
      mean += normals[i];
    }
    // A cone's normals make one angle with the axis: they lie on a circle, centred off the origin.
    if (kind == SurfaceKind::Cone && count > 0) nn -= mean * mean.transpose() / static_cast<double>(count);
    out.push_back(eigenvectors(nn).col(0));
  }
  return out;
}

std::vector<Local> starts(SurfaceKind kind, const std::vector<Eigen::Vector3d>& q, std::span<const Eigen::Vector3d> normals,
                          std::size_t stride) {
  std::vector<Local> out;
  if (kind == SurfaceKind::Plane) {
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const Eigen::Vector3d& p : q) scatter += p * p.transpose();
    out.push_back({kind, eigenvectors(scatter).col(0), Eigen::Vector3d::Zero(), 0.0, 0.0});
    return out;
  }
  if (kind == SurfaceKind::Sphere) {
    Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
    Eigen::Vector4d b = Eigen::Vector4d::Zero();
    for (const Eigen::Vector3d& p : q) {
      const Eigen::Vector4d row(p.x(), p.y(), p.z(), 1.0);
      A += row * row.transpose();
      b -= row * p.squaredNorm();
    }
    const Eigen::Vector4d s = A.ldlt().solve(b);
    const Eigen::Vector3d centre = -0.5 * s.head<3>();
    const double r2 = centre.squaredNorm() - s[3];
    if (r2 > 0.0 && std::isfinite(r2)) out.push_back({kind, Eigen::Vector3d::UnitZ(), centre, std::sqrt(r2), 0.0});
    return out;
  }
  for (const Eigen::Vector3d& axis : axis_candidates(q, normals, stride, kind)) {
    const LocalFrame frame = LocalFrame::from_normal(Eigen::Vector3d::Zero(), axis);
    std::vector<Eigen::Vector2d> xy;
    xy.reserve(q.size());
    for (const Eigen::Vector3d& p : q) xy.push_back(frame.to_local(p).head<2>());
    Eigen::Vector2d centre;
    double radius = 0.0;
    if (!circle_fit(xy, centre, radius)) continue;
    Local x{kind, axis, frame.axes.leftCols<2>() * centre, radius, 0.0};
    if (kind == SurfaceKind::Cone) {
      // Radius against height across the found axis: rho = r0 + h tan(angle).
      Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
      Eigen::Vector2d b = Eigen::Vector2d::Zero();
      for (std::size_t i = 0; i < q.size(); ++i) {
        const Eigen::Vector2d row(1.0, frame.to_local(q[i]).z());
        A += row * row.transpose();
        b += row * (xy[i] - centre).norm();
      }
      const Eigen::Vector2d line = A.ldlt().solve(b);
      x.radius = line[0];
      x.angle = std::atan(line[1]);
    }
    out.push_back(x);
  }
  return out;
}

Surface to_world(const Local& x, const Frame& frame) {
  const double L = frame.scale;
  switch (x.kind) {
    case SurfaceKind::Plane: return Plane{x.axis, x.radius * L + x.axis.dot(frame.centre)};
    case SurfaceKind::Sphere: return Sphere{frame.centre + L * x.point, L * x.radius};
    case SurfaceKind::Cylinder: return Cylinder{frame.centre + L * x.point, x.axis, L * x.radius};
    case SurfaceKind::Cone: {
      // Opening along +axis with a positive half-angle.
      const double sign = x.angle < 0.0 ? -1.0 : 1.0;
      const double angle = std::abs(x.angle);
      const Eigen::Vector3d axis = sign * x.axis;
      return Cone{frame.centre + L * (x.point - (x.radius / std::tan(angle)) * axis), axis, angle};
    }
    case SurfaceKind::Bezier:
    case SurfaceKind::Spline: break;
  }
  return {};
}

Local from_world(const Surface& s, const Frame& frame) {
  const double L = frame.scale;
  Local x;
  x.kind = s.kind();
  switch (x.kind) {
    case SurfaceKind::Plane: {
      const Plane& p = s.as<Plane>();
      x.axis = p.normal;
      x.radius = (p.offset - p.normal.dot(frame.centre)) / L;
      break;
    }
    case SurfaceKind::Sphere:
      x.point = frame.to_local(s.as<Sphere>().center);
      x.radius = s.as<Sphere>().radius / L;
      break;
    case SurfaceKind::Cylinder: {
      const Cylinder& c = s.as<Cylinder>();
      const Eigen::Vector3d p = frame.to_local(c.point);
      x.axis = c.axis;
      x.point = p - p.dot(c.axis) * c.axis;
      x.radius = c.radius / L;
      break;
    }
    case SurfaceKind::Cone: {
      const Cone& c = s.as<Cone>();
      const Eigen::Vector3d apex = frame.to_local(c.apex);
      const double h = -apex.dot(c.axis);
      x.axis = c.axis;
      x.point = apex + h * c.axis;
      x.radius = h * std::tan(c.half_angle);
      x.angle = c.half_angle;
      break;
    }
    case SurfaceKind::Bezier:
    case SurfaceKind::Spline: break;
  }
  return x;
}

bool valid(const Local& x) {
  const bool finite = x.axis.allFinite() && x.point.allFinite() && std::isfinite(x.radius) && std::isfinite(x.angle);
  if (!finite) return false;
  if (x.kind == SurfaceKind::Sphere || x.kind == SurfaceKind::Cylinder) return x.radius > 0.0;
  // A cone within 1e-9 rad of a cylinder or a plane has no finite apex.
  if (x.kind == SurfaceKind::Cone) return std::abs(x.angle) > 1e-9 && std::abs(x.angle) < std::numbers::pi / 2 - 1e-9;
  return true;
}

// LM on all points from `x`, then the trimmed refits; fills the statistics.
FitResult finish(Local x, std::span<const Eigen::Vector3d> points, const Frame& frame, const FitParams& params, int iterations) {
  FitResult result;
  result.points = points.size();
  result.frame = {frame.centre, frame.scale};
  std::vector<std::uint8_t> use;
  x = levenberg_marquardt(x, points, frame, use, params.max_iterations, iterations);
  std::vector<double> r(points.size());
  for (int pass = 0; pass <= params.trim_passes; ++pass) {
    const Linearization lin(x);
    for (std::size_t i = 0; i < points.size(); ++i) r[i] = std::abs(residual(lin, frame.to_local(points[i]), nullptr));
    if (params.trim <= 0.0 || pass == params.trim_passes) break;
    std::vector<double> sorted = r;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double limit = params.trim * 1.4826 * sorted[sorted.size() / 2];
    std::vector<std::uint8_t> next(points.size());
    std::size_t kept = 0;
    for (std::size_t i = 0; i < points.size(); ++i) kept += next[i] = r[i] <= limit;
    if (next == use || kept < static_cast<std::size_t>(dof(x.kind)) + 1) break;
    use = std::move(next);
    x = levenberg_marquardt(x, points, frame, use, params.max_iterations, iterations);
  }
  double sum = 0.0, inlier_sum = 0.0;
  std::size_t inliers = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double d = r[i] * frame.scale;
    sum += d * d;
    result.max_error = std::max(result.max_error, d);
    if (use.empty() || use[i]) inlier_sum += d * d, ++inliers;
  }
  result.ok = valid(x);
  if (result.ok) result.surface = to_world(x, frame);
  result.inliers = inliers;
  result.rms = std::sqrt(sum / static_cast<double>(points.size()));
  result.inlier_rms = inliers > 0 ? std::sqrt(inlier_sum / static_cast<double>(inliers)) : 0.0;
  result.iterations = iterations;
  return result;
}

// The freeform fit of `kind` (a Bezier patch: one span).
SplineFitParams freeform_params(SurfaceKind kind, const FitParams& params) {
  SplineFitParams out;
  out.target_rms = params.spline_target_rms;
  out.max_spans = kind == SurfaceKind::Spline ? params.spline_max_spans : 1;
  out.span_length = kind == SurfaceKind::Spline ? params.spline_span_length : 0.0;
  out.points_per_control = params.spline_points_per_control;
  if (kind == SurfaceKind::Bezier) out.fairness = BezierFitParams{}.fairness, out.min_tangent_weight = 1e-2;  // fit_bezier()'s
  return out;
}

// The statistics of a patch or spline fit, after one trimmed refit: points beyond `trim` robust
// sigmas are dropped and the surface refitted (same spans) from the inliers' parameters (it is linear
// in its control points, so one pass already settles the inlier set that the primitives' LM loop
// iterates towards).
FitResult finish_freeform(SurfaceKind kind, std::span<const Eigen::Vector3d> points, const SplineFit& first,
                          const FitParams& params) {
  FitResult result;
  result.points = points.size();
  result.frame = surface_frame(points);
  if (!first.ok) return result;
  const std::size_t n = points.size();
  std::vector<double> r(n);
  for (std::size_t i = 0; i < n; ++i)
    r[i] = (points[i] - first.surface.point(first.parameters[i].x(), first.parameters[i].y())).norm();
  Surface surface = freeform_surface(kind, first.surface);
  std::vector<std::uint8_t> use;
  if (params.trim > 0.0) {
    std::vector<double> sorted = r;
    std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
    const double limit = params.trim * 1.4826 * sorted[n / 2];
    use.assign(n, 0);
    std::vector<Eigen::Vector3d> kept;
    std::vector<Eigen::Vector2d> kept_parameters;
    for (std::size_t i = 0; i < n; ++i)
      if (r[i] <= limit) use[i] = 1, kept.push_back(points[i]), kept_parameters.push_back(first.parameters[i]);
    if (kept.size() >= 16 && kept.size() < n) {
      const SplineFit refit = fit_spline_from(kept, std::move(kept_parameters), first.surface.spans_u(),
                                              first.surface.spans_v(), freeform_params(kind, params));
      if (refit.ok) {
        surface = freeform_surface(kind, refit.surface);
        parallel_for(n, [&](std::size_t i) { r[i] = surface.distance(points[i]); });
      }
    } else {
      use.clear();
    }
  }
  double sum = 0.0, inlier_sum = 0.0;
  std::size_t inliers = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sum += r[i] * r[i];
    result.max_error = std::max(result.max_error, r[i]);
    if (use.empty() || use[i]) inlier_sum += r[i] * r[i], ++inliers;
  }
  result.ok = true;
  result.surface = std::move(surface);
  result.inliers = inliers;
  result.rms = std::sqrt(sum / static_cast<double>(n));
  result.inlier_rms = inliers > 0 ? std::sqrt(inlier_sum / static_cast<double>(inliers)) : 0.0;
  return result;
}

Frame conditioning(std::span<const Eigen::Vector3d> points) {
  const SurfaceFrame f = surface_frame(points);
  return {f.centre, f.scale};
}

}  // namespace

SurfaceFrame surface_frame(std::span<const Eigen::Vector3d> points) {
  SurfaceFrame frame;
  if (points.empty()) return {Eigen::Vector3d::Zero(), 0.0};
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) sum += p;
  frame.centre = sum / static_cast<double>(points.size());
  double r2 = 0.0;
  for (const Eigen::Vector3d& p : points) r2 += (p - frame.centre).squaredNorm();
  frame.scale = std::sqrt(r2 / static_cast<double>(points.size()));
  return frame;
}

// Starts: the plane is the PCA plane (already the geometric optimum); the sphere an algebraic
// (Kasa) fit; cylinder and cone try as axis each principal axis of the points and, with normals,
// the axis the normals are perpendicular to (cylinder) or make one angle with (cone), take an
// algebraic circle fit across the axis (and, for the cone, a line fit of radius against height),
// and keep the start that LM brings lowest on the sample.
FitResult fit_surface(SurfaceKind kind, std::span<const Eigen::Vector3d> points, std::span<const Eigen::Vector3d> normals,
                      const FitParams& params) {
  if (is_freeform(kind)) {
    if (points.size() < 16) return FitResult{.points = points.size()};
    return finish_freeform(kind, points, fit_spline(points, freeform_params(kind, params)), params);
  }
  const Frame frame = conditioning(points);
  if (points.size() < static_cast<std::size_t>(dof(kind)) || !(frame.scale > 0.0)) {
    FitResult none;
    none.points = points.size();
    return none;
  }
  const std::size_t limit = std::max<std::size_t>(params.start_sample, 64);
  const std::size_t stride = std::max<std::size_t>(1, (points.size() + limit - 1) / limit);
  const std::vector<Eigen::Vector3d> q = sample(points, frame, limit);
  const Frame identity{Eigen::Vector3d::Zero(), 1.0};
  int iterations = 0;
  Local best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (const Local& start : starts(kind, q, normals.size() == points.size() ? normals : std::span<const Eigen::Vector3d>{}, stride)) {
    const Local x = levenberg_marquardt(start, q, identity, {}, std::min(params.max_iterations, 50), iterations);
    const double c = cost(x, q, identity, {});
    if (valid(x) && c < best_cost) best = x, best_cost = c;
  }
  if (!std::isfinite(best_cost)) {
    FitResult none;
    none.points = points.size();
    return none;
  }
  return finish(best, points, frame, params, iterations);
}

namespace {

FitResult refit_freeform(SurfaceKind kind, const Surface& start, std::span<const Eigen::Vector3d> points, int spans_u,
                         int spans_v, const FitParams& params) {
  if (points.size() < 16) return FitResult{.points = points.size()};
  std::vector<Eigen::Vector2d> parameters(points.size());
  parallel_for(points.size(), [&](std::size_t i) { parameters[i] = start.project(points[i]).parameters; });
  return finish_freeform(kind, points,
                         fit_spline_from(points, std::move(parameters), spans_u, spans_v, freeform_params(kind, params)),
                         params);
}

}  // namespace

FitResult refit_with_spans(const Surface& start, std::span<const Eigen::Vector3d> points, int spans_u, int spans_v,
                           const FitParams& params) {
  if (!is_freeform(start.kind())) throw InputError("fit: refit_with_spans needs a spline or a Bezier patch");
  if (spans_u < 1 || spans_v < 1) throw InputError("fit: refit_with_spans needs at least one span each way");
  return refit_freeform(SurfaceKind::Spline, start, points, spans_u, spans_v, params);
}

FitResult refine_surface(const Surface& start, std::span<const Eigen::Vector3d> points, const FitParams& params) {
  if (is_freeform(start.kind())) {
    const SplineSurface spline = as_spline(start);
    return refit_freeform(start.kind(), start, points, spline.spans_u(), spline.spans_v(), params);
  }
  const Frame frame = conditioning(points);
  if (points.size() < static_cast<std::size_t>(dof(start.kind())) || !(frame.scale > 0.0)) {
    FitResult none;
    none.points = points.size();
    return none;
  }
  return finish(from_world(start, frame), points, frame, params, 0);
}

FitResult fit_simplest(std::span<const Eigen::Vector3d> points, std::span<const Eigen::Vector3d> normals,
                       std::span<const SurfaceKind> kinds, double tolerance, const FitParams& params,
                       std::vector<FitResult>* candidates, double noise_floor) {
  // The kinds are compared on every k-th point (at most k_kind_selection_points): an RMS from 20,000
  // points is within 1% of the full one, far inside the 25% margin; only the winner is refitted on all.
  const std::size_t stride = (points.size() + k_kind_selection_points - 1) / k_kind_selection_points;
  std::vector<Eigen::Vector3d> sample_points, sample_normals;
  const bool subsample = stride > 1;
  if (subsample)
    for (std::size_t i = 0; i < points.size(); i += stride) {
      sample_points.push_back(points[i]);
      if (normals.size() == points.size()) sample_normals.push_back(normals[i]);
    }
  const std::span<const Eigen::Vector3d> chosen_points = subsample ? std::span<const Eigen::Vector3d>(sample_points) : points;
  const std::span<const Eigen::Vector3d> chosen_normals = subsample ? std::span<const Eigen::Vector3d>(sample_normals) : normals;

  // A spline is refined until it is acceptable, unless told a target of its own.
  FitParams kind_params = params;
  if (kind_params.spline_target_rms <= 0.0) kind_params.spline_target_rms = tolerance > 0.0 ? tolerance : noise_floor;
  // The kinds are fitted side by side (each fit is deterministic on its own; the spline's is the
  // longest, so this saves the primitives' time).
  std::vector<FitResult> fits(kinds.size());
  parallel_for(kinds.size(), [&](std::size_t k) {
    fits[k] = fit_surface(kinds[k], chosen_points, chosen_normals, kind_params);
  }, 1);
  double best = std::numeric_limits<double>::infinity();
  for (const FitResult& fit : fits)
    if (fit.ok) best = std::min(best, fit.inlier_rms);
  FitResult chosen;
  chosen.points = points.size();
  if (std::isfinite(best)) {
    // The floor keeps exact data (rms ~ 1e-16 of the size) from preferring a kind by rounding.
    const double scale = surface_frame(chosen_points).scale;
    const double limit = tolerance > 0.0 ? tolerance : std::max(1.25 * best, noise_floor) + 1e-9 * scale;
    int chosen_kind = 99;
    for (const FitResult& fit : fits)
      if (fit.ok && fit.inlier_rms <= limit && static_cast<int>(fit.surface.kind()) < chosen_kind) {
        chosen = fit;
        chosen_kind = static_cast<int>(fit.surface.kind());
      }
    if (subsample && chosen.ok) chosen = refine_surface(chosen.surface, points, kind_params);
  }
  if (candidates) *candidates = std::move(fits);
  return chosen;
}

namespace {

// The target terms of refit_primitive_to_targets() at `lin` (with H and g: their normal equations
// added), in the frame's units: returns their cost.
double target_terms(const Linearization& lin, const Frame& frame, std::span<const SeamTarget> targets, double weight,
                    Mat* H, Vec* g) {
  const int k = dof(lin.at.kind);
  double cost = 0.0;
  double J[k_max_dof];
  for (const SeamTarget& t : targets) {
    const double r = residual(lin, frame.to_local(t.point), H ? J : nullptr);
    cost += weight * r * r;
    if (!H) continue;
    const Eigen::Map<const Vec> j(J, k);
    H->selfadjointView<Eigen::Lower>().rankUpdate(j, weight);
    *g += weight * r * j;
  }
  return cost;
}

}  // namespace

std::optional<Surface> refit_primitive_to_targets(const Surface& start, const SurfaceFrame& surface_frame,
                                                  std::span<const Eigen::Vector3d> points,
                                                  std::span<const SeamTarget> targets, double weight) {
  if (is_freeform(start.kind())) return std::nullopt;
  const Frame frame{surface_frame.centre, surface_frame.scale};
  const std::span<const std::uint8_t> all;
  const auto total_cost = [&](const Local& x) {
    return cost(x, points, frame, all) + target_terms(Linearization(x), frame, targets, weight, nullptr, nullptr);
  };
  Local x = from_world(start, frame);
  double lambda = 1e-3, at_x = total_cost(x);
  constexpr int k_iterations = 20;
  for (int it = 0; it < k_iterations; ++it) {
    const Linearization lin(x);
    Normal n = accumulate(lin, points, frame, all);
    target_terms(lin, frame, targets, weight, &n.H, &n.g);
    n.H = n.H.selfadjointView<Eigen::Lower>();
    bool stepped = false;
    while (!stepped && lambda <= 1e12) {
      const Local trial = retract(lin, solve(n.H, n.g, lambda));
      const double at_trial = valid(trial) ? total_cost(trial) : std::numeric_limits<double>::infinity();
      if (at_trial <= at_x) {
        const bool done = at_x - at_trial <= 1e-12 * at_x;
        x = trial, at_x = at_trial, stepped = true;
        lambda = std::max(lambda / 3.0, 1e-12);
        if (done) it = k_iterations;
      } else {
        lambda *= 4.0;
      }
    }
    if (!stepped) break;
  }
  if (!valid(x)) return std::nullopt;
  return to_world(x, frame);
}

// A patch is not refitted incrementally: it stays the start (see the header).
struct IncrementalFit::State {
  Surface fixed;
  bool is_fixed = false;
  Frame frame;
  Linearization lin;
  Normal normal;
  Normal trial;
  std::size_t added = 0;
};

IncrementalFit::IncrementalFit(const Surface& start, const SurfaceFrame& frame, std::span<const Eigen::Vector3d> support) {
  const Frame f{frame.centre, frame.scale};
  if (is_freeform(start.kind())) {
    const Linearization none{Local{}};
    state_ = std::make_unique<State>(State{start, true, f, none, Normal{}, Normal{}, 0});
    return;
  }
  const Linearization lin(from_world(start, f));
  Normal n = accumulate(lin, support, f, {});
  state_ = std::make_unique<State>(State{Surface{}, false, f, lin, n, n, 0});
}

IncrementalFit::~IncrementalFit() = default;
IncrementalFit::IncrementalFit(IncrementalFit&&) noexcept = default;
IncrementalFit& IncrementalFit::operator=(IncrementalFit&&) noexcept = default;

Surface IncrementalFit::try_add(const Eigen::Vector3d& p) {
  State& s = *state_;
  if (s.is_fixed) return s.fixed;
  const int k = dof(s.lin.at.kind);
  double J[k_max_dof];
  const double r = residual(s.lin, s.frame.to_local(p), J);
  const Eigen::Map<const Vec> j(J, k);
  s.trial.H = s.normal.H + j * j.transpose();
  s.trial.g = s.normal.g + r * j;
  return to_world(retract(s.lin, solve(s.trial.H, s.trial.g, 0.0)), s.frame);
}

void IncrementalFit::commit() {
  state_->normal = state_->trial;
  ++state_->added;
}

Surface IncrementalFit::current() const {
  const State& s = *state_;
  if (s.is_fixed) return s.fixed;
  return to_world(retract(s.lin, solve(s.normal.H, s.normal.g, 0.0)), s.frame);
}

std::size_t IncrementalFit::added() const { return state_->added; }

}  // namespace scanfit
