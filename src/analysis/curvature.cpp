#include "scanfit/analysis/curvature.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "scanfit/core/parallel.h"
#include "scanfit/fitting/curvature.h"
#include "scanfit/fitting/height_field.h"
#include "scanfit/neighbors/kdtree.h"
#include "scanfit/neighbors/normals.h"

namespace scanfit {
namespace {

constexpr double k_default_radius_spacings = 3.0;

// Fits in the frame of `normal` at `origin`; false when the ball does not determine the fit.
bool fit_in_frame(const std::vector<Eigen::Vector3f>& positions, const std::vector<Neighbor>& ball,
                  const Eigen::Vector3d& origin, const Eigen::Vector3d& normal, double radius, int order,
                  std::vector<Eigen::Vector3d>& local, std::vector<double>& weights, LocalFrame& frame,
                  HeightField& field, HeightFitStats& stats) {
  frame = LocalFrame::from_normal(origin, normal);
  local.clear();
  weights.clear();
  const double radius2 = radius * radius;
  for (const Neighbor& n : ball) {
    local.push_back(frame.to_local(positions[n.index].cast<double>()));
    weights.push_back(neighbor_weight(double(n.distance2), radius2));
  }
  return fit_height_field_adaptive(local, weights, order, radius, field, &stats) == order;
}

}  // namespace

CurvatureResult estimate_curvature(const Shape& shape, const CurvatureParams& params) {
  if (params.order < 2 || params.order > k_max_height_order)
    throw std::invalid_argument("curvature: order must be 2 to 4, not " + std::to_string(params.order));
  if (!(params.radius >= 0.0)) throw std::invalid_argument("curvature: radius must be >= 0");

  const std::size_t n = shape.size();
  CurvatureResult result;
  result.k1.assign(n, 0.0f);
  result.k2.assign(n, 0.0f);
  result.d1.assign(n, Eigen::Vector3f::Zero());
  result.d2.assign(n, Eigen::Vector3f::Zero());
  result.normals.assign(n, Eigen::Vector3f::Zero());
  result.noise_g0.assign(n, 0.0f);
  result.noise_g1.assign(n, 0.0f);
  result.fitted.assign(n, 0);
  result.radius = params.radius > 0.0 ? params.radius : k_default_radius_spacings * mean_spacing(shape);
  if (n == 0 || !(result.radius > 0.0)) {
    result.unfitted = n;
    return result;
  }

  const KdTree tree(shape.positions);
  std::vector<Eigen::Vector3f> start = shape.normals;
  if (start.empty())
    start = shape.is_mesh() ? angle_weighted_normals(shape.positions, shape.triangles) : pca_normals(shape.positions, tree);

  const float radius = static_cast<float>(result.radius);
  std::vector<double> residual_sigma(n, 0.0);
  const std::span<const std::uint32_t> order = tree.order();
  parallel_for_chunks(n, [&](std::size_t begin, std::size_t end) {
    std::vector<Neighbor> ball;
    std::vector<Eigen::Vector3d> local;
    std::vector<double> weights;
    LocalFrame frame;
    HeightField field;
    HeightFitStats stats;
    for (std::size_t r = begin; r < end; ++r) {
      const std::uint32_t i = order[r];  // Morton order: neighbouring queries share cache lines
      if (start[i].isZero()) continue;
      tree.radius(shape.positions[i], radius, ball);
      const Eigen::Vector3d origin = shape.positions[i].cast<double>();
      const Eigen::Vector3d input_normal = start[i].cast<double>().normalized();
      if (!fit_in_frame(shape.positions, ball, origin, input_normal, result.radius, params.order, local, weights,
                        frame, field, stats))
        continue;
      // Refit in the frame of the fitted normal: the height field is then nearly level at the
      // vertex, where a truncated polynomial represents the surface best.
      const Eigen::Vector3d fitted_normal = frame.axes * field.normal(0.0, 0.0);
      if (!fit_in_frame(shape.positions, ball, origin, fitted_normal, result.radius, params.order, local, weights,
                        frame, field, stats))
        continue;
      const Curvature c = curvature_at(field, 0.0, 0.0);
      const Eigen::Vector3d normal = frame.axes * c.normal;
      result.k1[i] = static_cast<float>(c.k1);
      result.k2[i] = static_cast<float>(c.k2);
      result.d1[i] = (frame.axes * c.d1).cast<float>();
      result.d2[i] = (frame.axes * c.d2).cast<float>();
      result.normals[i] = normal.cast<float>();
      result.noise_g0[i] = static_cast<float>(std::abs(field.a[0]));
      result.noise_g1[i] = static_cast<float>(std::acos(std::clamp(normal.dot(input_normal), -1.0, 1.0)));
      result.fitted[i] = 1;
      // Residual RMS of the fit, corrected for the fitted degrees of freedom.
      const double points = double(local.size()), terms = height_coefficient_count(params.order);
      residual_sigma[i] = points > terms ? std::sqrt(stats.residual / stats.weight * points / (points - terms)) : 0.0;
    }
  });
  result.unfitted = static_cast<std::size_t>(std::count(result.fitted.begin(), result.fitted.end(), 0));
  // The noise figure is the median residual RMS of the fits (|a00| itself is shrunk by the pull
  // of the vertex on its own fit, to about 0.8 sigma on a 30-point ball).
  std::vector<double> sigmas;
  sigmas.reserve(n - result.unfitted);
  for (std::size_t i = 0; i < n; ++i)
    if (result.fitted[i]) sigmas.push_back(residual_sigma[i]);
  if (!sigmas.empty()) {
    const auto middle = sigmas.begin() + static_cast<std::ptrdiff_t>(sigmas.size() / 2);
    std::nth_element(sigmas.begin(), middle, sigmas.end());
    result.noise_sigma = *middle;
  }
  return result;
}

}  // namespace scanfit
