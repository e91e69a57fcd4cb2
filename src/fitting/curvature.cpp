#include "scanfit/fitting/curvature.h"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace scanfit {

Curvature curvature_at(const HeightField& field, double u, double v) {
  const Eigen::Vector2d g = field.gradient(u, v);
  const Eigen::Matrix2d h = field.hessian(u, v);
  const double w = std::sqrt(1.0 + g.squaredNorm());
  Eigen::Matrix2d first;
  first << 1.0 + g.x() * g.x(), g.x() * g.y(), g.x() * g.y(), 1.0 + g.y() * g.y();
  const Eigen::Matrix2d second = h / w;

  // The first form is positive definite, so the generalised symmetric solver applies; eigenvalues
  // come out ascending and eigenvectors are in (u, v) parameter coordinates.
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix2d> solver(second, first);
  const Eigen::Vector3d xu(1.0, 0.0, g.x());
  const Eigen::Vector3d xv(0.0, 1.0, g.y());
  Curvature c;
  c.k1 = solver.eigenvalues()[1];
  c.k2 = solver.eigenvalues()[0];
  c.normal = xu.cross(xv).normalized();
  const Eigen::Vector2d a1 = solver.eigenvectors().col(1);
  c.d1 = (a1.x() * xu + a1.y() * xv).normalized();
  // d2 completes a right-handed tangent frame (d1, d2, n); it is the other eigenvector up to sign.
  c.d2 = c.normal.cross(c.d1);
  return c;
}

}  // namespace scanfit
