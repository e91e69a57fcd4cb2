#include "scanfit/fitting/bezier.h"

#include <algorithm>

#include "fitting/bernstein.h"
#include "fitting/foot_point.h"
#include "scanfit/fitting/spline.h"

namespace scanfit {
namespace {

using detail::Bernstein;
using Basis = Eigen::Matrix<double, 16, 1>;

Basis tensor_basis(double u, double v) {
  const Bernstein bu(u), bv(v);
  Basis basis;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) basis[4 * i + j] = bu.b[i] * bv.b[j];
  return basis;
}

// A fitted 1 x 1 spline is the patch with the same control net.
BezierFit as_bezier(SplineFit spline) {
  BezierFit fit;
  if (!spline.ok) return fit;
  std::copy(spline.surface.control().begin(), spline.surface.control().end(), fit.patch.control.begin());
  fit.parameters = std::move(spline.parameters);
  fit.rms = spline.rms;
  fit.max = spline.max;
  fit.rms_history = std::move(spline.rms_history);
  fit.ok = true;
  return fit;
}

// The patch keeps a fixed tangential weight of 1e-2: the segmentation's thresholds were set with it.
SplineFitParams one_span(const BezierFitParams& params) {
  return {.max_spans = 1, .fairness = params.fairness, .min_tangent_weight = 1e-2,
          .max_corrections = params.max_corrections, .min_improvement = params.min_improvement};
}

}  // namespace

Eigen::Vector3d BezierPatch::point(double u, double v) const {
  const Basis basis = tensor_basis(u, v);
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int c = 0; c < 16; ++c) p += basis[c] * control[c];
  return p;
}

BezierPatch::Derivatives BezierPatch::derivatives(double u, double v) const {
  // Contract along v first (the rows' values and v-derivatives), then along u: 72 vector
  // multiply-adds instead of 96, in the hot loop of every projection.
  const Bernstein bu(u), bv(v);
  Derivatives d{};
  d.point = d.du = d.dv = d.duu = d.duv = d.dvv = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) {
    Eigen::Vector3d row = Eigen::Vector3d::Zero(), row_v = Eigen::Vector3d::Zero(), row_vv = Eigen::Vector3d::Zero();
    for (int j = 0; j < 4; ++j) {
      const Eigen::Vector3d& p = control[4 * i + j];
      row += bv.b[j] * p;
      row_v += bv.d1[j] * p;
      row_vv += bv.d2[j] * p;
    }
    d.point += bu.b[i] * row;
    d.du += bu.d1[i] * row;
    d.duu += bu.d2[i] * row;
    d.dv += bu.b[i] * row_v;
    d.duv += bu.d1[i] * row_v;
    d.dvv += bu.b[i] * row_vv;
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
  return detail::newton_foot_point([&](double u, double v) { return patch.derivatives(u, v); }, x, start,
                                   Eigen::Vector2d::Constant(-1.0), Eigen::Vector2d::Constant(2.0));
}

BezierFit fit_bezier(std::span<const Eigen::Vector3d> points, const BezierFitParams& params) {
  return as_bezier(fit_spline(points, one_span(params)));
}

BezierFit fit_bezier_from(std::span<const Eigen::Vector3d> points, std::vector<Eigen::Vector2d> parameters,
                          const BezierFitParams& params) {
  return as_bezier(fit_spline_from(points, std::move(parameters), 1, 1, one_span(params)));
}

}  // namespace scanfit
