#include "scanfit/fitting/height_field.h"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

namespace scanfit {
namespace {

constexpr int k_max_terms = height_coefficient_count(k_max_height_order);

// Powers u^0..u^order of one value.
std::array<double, k_max_height_order + 1> powers(double x, int order) {
  std::array<double, k_max_height_order + 1> p{};
  p[0] = 1.0;
  for (int i = 1; i <= order; ++i) p[i] = p[i - 1] * x;
  return p;
}

// Monomials u^i v^j in coefficient order (total degree, u first).
template <class Visit>
void for_each_term(int order, Visit&& visit) {
  int term = 0;
  for (int degree = 0; degree <= order; ++degree)
    for (int i = degree; i >= 0; --i) visit(term++, i, degree - i);
}

}  // namespace

LocalFrame LocalFrame::from_normal(const Eigen::Vector3d& origin, const Eigen::Vector3d& normal) {
  LocalFrame frame;
  frame.origin = origin;
  const Eigen::Vector3d n = normal.normalized();
  // Start u from the world axis least aligned with n, so u is never near-parallel to it.
  Eigen::Index smallest;
  n.cwiseAbs().minCoeff(&smallest);
  const Eigen::Vector3d u = (Eigen::Vector3d::Unit(smallest) - n * n[smallest]).normalized();
  frame.axes.col(0) = u;
  frame.axes.col(1) = n.cross(u);
  frame.axes.col(2) = n;
  return frame;
}

double HeightField::value(double u, double v) const {
  const auto pu = powers(u, order);
  const auto pv = powers(v, order);
  double h = 0.0;
  for_each_term(order, [&](int t, int i, int j) { h += a[t] * pu[i] * pv[j]; });
  return h;
}

Eigen::Vector2d HeightField::gradient(double u, double v) const {
  const auto pu = powers(u, order);
  const auto pv = powers(v, order);
  Eigen::Vector2d g = Eigen::Vector2d::Zero();
  for_each_term(order, [&](int t, int i, int j) {
    if (i > 0) g.x() += a[t] * i * pu[i - 1] * pv[j];
    if (j > 0) g.y() += a[t] * j * pu[i] * pv[j - 1];
  });
  return g;
}

Eigen::Matrix2d HeightField::hessian(double u, double v) const {
  const auto pu = powers(u, order);
  const auto pv = powers(v, order);
  double huu = 0.0, huv = 0.0, hvv = 0.0;
  for_each_term(order, [&](int t, int i, int j) {
    if (i > 1) huu += a[t] * i * (i - 1) * pu[i - 2] * pv[j];
    if (i > 0 && j > 0) huv += a[t] * i * j * pu[i - 1] * pv[j - 1];
    if (j > 1) hvv += a[t] * j * (j - 1) * pu[i] * pv[j - 2];
  });
  Eigen::Matrix2d h;
  h << huu, huv, huv, hvv;
  return h;
}

Eigen::Vector3d HeightField::normal(double u, double v) const {
  const Eigen::Vector2d g = gradient(u, v);
  return Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
}

bool fit_height_field(std::span<const Eigen::Vector3d> points, std::span<const double> weights, int order,
                      double scale, HeightField& out) {
  if (order < 0 || order > k_max_height_order || !(scale > 0.0)) return false;
  const int terms = height_coefficient_count(order);
  if (static_cast<int>(points.size()) < terms) return false;

  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, k_max_terms, k_max_terms>;
  using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, k_max_terms, 1>;
  Matrix normal = Matrix::Zero(terms, terms);
  Vector rhs = Vector::Zero(terms);
  Vector row(terms);
  const double inverse_scale = 1.0 / scale;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const double w = weights.empty() ? 1.0 : weights[k];
    const auto pu = powers(points[k].x() * inverse_scale, order);
    const auto pv = powers(points[k].y() * inverse_scale, order);
    for_each_term(order, [&](int t, int i, int j) { row[t] = pu[i] * pv[j]; });
    normal.selfadjointView<Eigen::Lower>().rankUpdate(row, w);
    rhs += (w * points[k].z() * inverse_scale) * row;
  }
  const Eigen::LDLT<Matrix> ldlt(normal.selfadjointView<Eigen::Lower>());
  if (ldlt.info() != Eigen::Success) return false;
  const Vector pivots = ldlt.vectorD().cwiseAbs();
  if (!(pivots.minCoeff() > 1e-12 * pivots.maxCoeff())) return false;
  const Vector solution = ldlt.solve(rhs);
  if (!solution.allFinite()) return false;

  // Undo the scaling: h/s = sum c_ij (u/s)^i (v/s)^j  =>  a_ij = c_ij s^(1 - i - j).
  out.order = order;
  out.a.fill(0.0);
  for_each_term(order, [&](int t, int i, int j) { out.a[t] = solution[t] * std::pow(scale, 1 - i - j); });
  return true;
}

int fit_height_field_adaptive(std::span<const Eigen::Vector3d> points, std::span<const double> weights, int order,
                              double scale, HeightField& out) {
  for (int o = std::min(order, k_max_height_order); o >= 1; --o)
    if (fit_height_field(points, weights, o, scale, out)) return o;
  return -1;
}

}  // namespace scanfit
