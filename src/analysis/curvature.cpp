#include "scanfit/analysis/curvature.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "scanfit/analysis/percentile.h"
#include "scanfit/core/parallel.h"
#include "scanfit/fitting/curvature.h"
#include "scanfit/fitting/height_field.h"
#include "scanfit/neighbors/kdtree.h"
#include "scanfit/neighbors/normals.h"

namespace scanfit {
namespace {

// Default radius: the curvature noise of a quadric fit over a ball of radius r holding N points
// with noise sigma is about 7 sigma / (sqrt(N) r^2), so about sigma l / r^3 at spacing l. The default
// makes the median error 5% of the curvature of a radius of 100 spacings (measured on the
// analytic shapes: r = 25 l (sigma / l)^(1/3), 9.2 spacings at sigma = 0.05 l), but never less than
// 3 spacings (where noise-free fits are exact to 0.2%) nor more than 12 (features would blur).
constexpr double k_min_radius_spacings = 3.0;
constexpr double k_max_radius_spacings = 12.0;
constexpr double k_radius_per_noise = 25.0;
// The pilot fits that measure the noise for the default radius: this many vertices at most.
constexpr std::size_t k_pilot_vertices = 10000;

struct Scratch {
  std::vector<Neighbor> ball;
  std::vector<Eigen::Vector3d> local;
  std::vector<double> weights;
};

struct VertexFit {
  LocalFrame frame;
  HeightField field;
  double residual_sigma = 0.0;  // RMS of the fit's residuals, corrected for its degrees of freedom
};

// Fits in the frame of `normal` at `origin`; false when the ball does not determine the fit.
bool fit_in_frame(const std::vector<Eigen::Vector3f>& positions, const std::vector<Neighbor>& ball,
                  const Eigen::Vector3d& origin, const Eigen::Vector3d& normal, double radius, int order,
                  Scratch& scratch, LocalFrame& frame, HeightField& field, HeightFitStats& stats) {
  frame = LocalFrame::from_normal(origin, normal);
  scratch.local.clear();
  scratch.weights.clear();
  const double radius2 = radius * radius;
  for (const Neighbor& n : ball) {
    scratch.local.push_back(frame.to_local(positions[n.index].cast<double>()));
    scratch.weights.push_back(neighbor_weight(double(n.distance2), radius2));
  }
  return fit_height_field_adaptive(scratch.local, scratch.weights, order, radius, field, &stats) == order;
}

// The fit at vertex i over its ball (left in scratch.ball); false when the ball does not determine it.
bool fit_vertex(const Shape& shape, const KdTree& tree, std::uint32_t i, const Eigen::Vector3d& input_normal,
                double radius, int order, Scratch& scratch, VertexFit& fit) {
  tree.radius(shape.positions[i], static_cast<float>(radius), scratch.ball);
  const Eigen::Vector3d origin = shape.positions[i].cast<double>();
  HeightFitStats stats;
  if (!fit_in_frame(shape.positions, scratch.ball, origin, input_normal, radius, order, scratch, fit.frame, fit.field,
                    stats))
    return false;
  // Refit in the frame of the fitted normal: the height field is then nearly level at the
  // vertex, where a truncated polynomial represents the surface best.
  const Eigen::Vector3d fitted_normal = fit.frame.axes * fit.field.normal(0.0, 0.0);
  if (!fit_in_frame(shape.positions, scratch.ball, origin, fitted_normal, radius, order, scratch, fit.frame, fit.field,
                    stats))
    return false;
  const double points = double(scratch.local.size()), terms = height_coefficient_count(order);
  fit.residual_sigma = points > terms ? std::sqrt(stats.residual / stats.weight * points / (points - terms)) : 0.0;
  return true;
}

// Median residual of fits at the minimum radius on an even sample of the vertices (Morton order).
double pilot_noise(const Shape& shape, const KdTree& tree, std::span<const Eigen::Vector3f> start, double radius,
                   int order) {
  const std::span<const std::uint32_t> ranks = tree.order();
  const std::size_t stride = std::max<std::size_t>(1, ranks.size() / k_pilot_vertices);
  const std::size_t count = ranks.size() / stride;
  std::vector<double> sigmas(count, -1.0);
  parallel_for_chunks(count, [&](std::size_t begin, std::size_t end) {
    Scratch scratch;
    VertexFit fit;
    for (std::size_t k = begin; k < end; ++k) {
      const std::uint32_t i = ranks[k * stride];
      if (!start[i].isZero() &&
          fit_vertex(shape, tree, i, start[i].cast<double>().normalized(), radius, order, scratch, fit))
        sigmas[k] = fit.residual_sigma;
    }
  });
  std::erase_if(sigmas, [](double s) { return s < 0.0; });
  return percentile(std::move(sigmas), 50.0);
}

}  // namespace

CurvatureResult estimate_curvature(const Shape& shape, const CurvatureParams& params) {
  const KdTree tree(shape.positions);
  if (shape.has_normals() || shape.size() == 0) return estimate_curvature(shape, tree, shape.normals, params);
  const std::vector<Eigen::Vector3f> start =
      shape.is_mesh() ? angle_weighted_normals(shape.positions, shape.triangles) : pca_normals(shape.positions, tree);
  return estimate_curvature(shape, tree, start, params);
}

CurvatureResult estimate_curvature(const Shape& shape, const KdTree& tree, std::span<const Eigen::Vector3f> start,
                                   const CurvatureParams& params) {
  if (params.order < 2 || params.order > k_max_height_order)
    throw std::invalid_argument("curvature: order must be 2 to 4, not " + std::to_string(params.order));
  if (!(params.radius >= 0.0)) throw std::invalid_argument("curvature: radius must be >= 0");
  const std::size_t n = shape.size();
  if (start.size() != n) throw std::invalid_argument("curvature: need one starting normal per vertex");

  CurvatureResult result;
  result.k1.assign(n, 0.0f);
  result.k2.assign(n, 0.0f);
  result.d1.assign(n, Eigen::Vector3f::Zero());
  result.d2.assign(n, Eigen::Vector3f::Zero());
  result.normals.assign(n, Eigen::Vector3f::Zero());
  result.noise_g0.assign(n, 0.0f);
  result.noise_g1.assign(n, 0.0f);
  result.fitted.assign(n, 0);
  result.ball_size.assign(n, 0);
  const double spacing = params.radius > 0.0 ? 0.0 : mean_spacing(shape);
  result.radius = params.radius;
  if (n > 0 && !(result.radius > 0.0) && spacing > 0.0) {
    const double noise = pilot_noise(shape, tree, start, k_min_radius_spacings * spacing, params.order);
    result.radius = spacing * std::clamp(k_radius_per_noise * std::cbrt(noise / spacing), k_min_radius_spacings,
                                         k_max_radius_spacings);
  }
  if (n == 0 || !(result.radius > 0.0)) {
    result.unfitted = n;
    return result;
  }

  std::vector<double> residual_sigma(n, 0.0);
  const std::span<const std::uint32_t> order = tree.order();
  parallel_for_chunks(n, [&](std::size_t begin, std::size_t end) {
    Scratch scratch;
    VertexFit fit;
    for (std::size_t r = begin; r < end; ++r) {
      const std::uint32_t i = order[r];  // Morton order: neighbouring queries share cache lines
      if (start[i].isZero()) continue;
      const Eigen::Vector3d input_normal = start[i].cast<double>().normalized();
      const bool fitted = fit_vertex(shape, tree, i, input_normal, result.radius, params.order, scratch, fit);
      result.ball_size[i] = static_cast<std::uint32_t>(scratch.ball.size());
      if (!fitted) continue;
      const Curvature c = curvature_at(fit.field, 0.0, 0.0);
      const Eigen::Matrix3d& axes = fit.frame.axes;
      const Eigen::Vector3d normal = axes * c.normal;
      result.k1[i] = static_cast<float>(c.k1);
      result.k2[i] = static_cast<float>(c.k2);
      result.d1[i] = (axes * c.d1).cast<float>();
      result.d2[i] = (axes * c.d2).cast<float>();
      result.normals[i] = normal.cast<float>();
      result.noise_g0[i] = static_cast<float>(std::abs(fit.field.a[0]));
      result.noise_g1[i] = static_cast<float>(std::acos(std::clamp(normal.dot(input_normal), -1.0, 1.0)));
      result.fitted[i] = 1;
      residual_sigma[i] = fit.residual_sigma;
    }
  });
  result.unfitted = static_cast<std::size_t>(std::count(result.fitted.begin(), result.fitted.end(), 0));
  // The noise figure is the median residual RMS of the fits (|a00| itself is shrunk by the pull
  // of the vertex on its own fit, to about 0.8 sigma on a 30-point ball).
  std::vector<double> sigmas;
  sigmas.reserve(n - result.unfitted);
  for (std::size_t i = 0; i < n; ++i)
    if (result.fitted[i]) sigmas.push_back(residual_sigma[i]);
  result.noise_sigma = percentile(std::move(sigmas), 50.0);
  return result;
}

}  // namespace scanfit
