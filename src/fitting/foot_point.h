#pragma once
// The Newton iteration behind every freeform projection (bezier.cpp, spline.cpp): one loop, any
// evaluator of the point and derivatives at (u, v).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "scanfit/fitting/bezier.h"

namespace scanfit::detail {

inline constexpr int k_projection_steps = 30;
inline constexpr double k_converged = 1e-7;

// Damped Newton on half the squared distance from x, parameters clamped to [low, high]; `evaluate`
// maps (u, v) to BezierPatch::Derivatives. Every kept step lowers the distance.
template <class Evaluate>
FootPoint newton_foot_point(const Evaluate& evaluate, const Eigen::Vector3d& x, const Eigen::Vector2d& start,
                            const Eigen::Vector2d& low, const Eigen::Vector2d& high) {
  Eigen::Vector2d uv = start.cwiseMax(low).cwiseMin(high);
  BezierPatch::Derivatives d = evaluate(uv.x(), uv.y());
  double f = (d.point - x).squaredNorm();
  for (int step = 0; step < k_projection_steps; ++step) {
    const Eigen::Vector3d r = d.point - x;
    const Eigen::Vector2d gradient(r.dot(d.du), r.dot(d.dv));
    // Newton on half the squared distance; Gauss-Newton (the first fundamental form) where the
    // full Hessian is not positive, as it may be far from the surface on its concave side. The
    // 2 x 2 systems are solved in closed form (a general factorization cost more than the rest).
    double a = d.du.dot(d.du) + r.dot(d.duu), b = d.du.dot(d.dv) + r.dot(d.duv), c = d.dv.dot(d.dv) + r.dot(d.dvv);
    if (!(a > 0.0 && a * c - b * b > 0.0)) {
      a = d.du.dot(d.du), b = d.du.dot(d.dv), c = d.dv.dot(d.dv);
      if (!(a > 0.0 && a * c - b * b > 0.0)) break;
    }
    const double det = a * c - b * b;
    const Eigen::Vector2d delta =
        -Eigen::Vector2d(c * gradient.x() - b * gradient.y(), a * gradient.y() - b * gradient.x()) / det;
    if (!delta.allFinite()) break;
    // A step below k_converged (parameter units: 1e-7 of the domain) is Newton's last, and it is
    // taken to first order (the point moves along the tangents; its error is of the step's square,
    // 1e-14 of the patch): evaluating the surface there would cost a quarter of a typical projection.
    if (delta.norm() < k_converged) {
      const Eigen::Vector2d last = (uv + delta).cwiseMax(low).cwiseMin(high);
      const Eigen::Vector3d point = d.point + d.du * (last.x() - uv.x()) + d.dv * (last.y() - uv.y());
      if (const double fl = (point - x).squaredNorm(); fl < f) uv = last, d.point = point, f = fl;
      break;
    }
    // Halve the step until the distance falls: the projection never ends farther than it began.
    bool improved = false;
    for (double scale = 1.0; scale > 1e-4; scale *= 0.5) {
      const Eigen::Vector2d trial = (uv + scale * delta).cwiseMax(low).cwiseMin(high);
      const BezierPatch::Derivatives dt = evaluate(trial.x(), trial.y());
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

}  // namespace scanfit::detail
