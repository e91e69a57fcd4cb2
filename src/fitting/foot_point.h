#pragma once
// The Newton iteration behind every freeform projection (bezier.cpp, spline.cpp): one loop, any
// evaluator of the point and derivatives at (u, v).

#include <Eigen/Cholesky>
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
    // A step below k_converged (parameter units: 1e-7 of the domain, 1e-4 mm along a 1 m patch,
    // and the distance changes by its square) is Newton's last: halving would spend up to 14
    // evaluations confirming what rounding-level steps change.
    const bool last = delta.norm() < k_converged;
    bool improved = false;
    for (double scale = 1.0; scale > (last ? 0.75 : 1e-4); scale *= 0.5) {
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
    if (!improved || last) break;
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
