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

namespace {

using Normal = Eigen::Matrix<double, k_max_terms, k_max_terms>;
using Column = Eigen::Matrix<double, k_max_terms, 1>;

// Normal equations of the scaled problem, for the highest order asked: A = sum w r r', b = sum w h r,
// hh = sum w h^2, with r the monomials of (u/s, v/s) and h = height/s.
struct NormalEquations {
  Normal A = Normal::Zero();
  Column b = Column::Zero();
  double hh = 0.0;
  double weight = 0.0;
};

// Every entry of A is a weighted moment: r_s r_t = u^(i_s + i_t) v^(j_s + j_t), so the sums of
// u^a v^b over a + b <= 2 x order (15 for order 2, against A's 36 entries) and of h u^i v^j over
// i + j <= order make A and b. The order is a template argument so the loops unroll.
template <int Order>
void accumulate(std::span<const Eigen::Vector3d> points, std::span<const double> weights, double inverse_scale,
                NormalEquations& equations) {
  constexpr int degree = 2 * Order;
  double moments[degree + 1][degree + 1] = {};
  double height_moments[Order + 1][Order + 1] = {};
  double hh = 0.0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const double w = weights.empty() ? 1.0 : weights[k];
    const double u = points[k].x() * inverse_scale, v = points[k].y() * inverse_scale;
    const double h = points[k].z() * inverse_scale;
    double pu[degree + 1], pv[degree + 1];
    pu[0] = w;  // weighted powers of u, plain powers of v
    pv[0] = 1.0;
    for (int a = 1; a <= degree; ++a) {
      pu[a] = pu[a - 1] * u;
      pv[a] = pv[a - 1] * v;
    }
    for (int a = 0; a <= degree; ++a)
      for (int b = 0; a + b <= degree; ++b) moments[a][b] += pu[a] * pv[b];
    for (int a = 0; a <= Order; ++a)
      for (int b = 0; a + b <= Order; ++b) height_moments[a][b] += h * pu[a] * pv[b];
    hh += w * h * h;
  }
  for_each_term(Order, [&](int s, int is, int js) {
    for_each_term(Order, [&](int t, int it, int jt) { equations.A(s, t) = moments[is + it][js + jt]; });
    equations.b[s] = height_moments[is][js];
  });
  equations.hh = hh;
  equations.weight = moments[0][0];
}

void accumulate(std::span<const Eigen::Vector3d> points, std::span<const double> weights, int order,
                double inverse_scale, NormalEquations& equations) {
  switch (order) {
    case 0: return accumulate<0>(points, weights, inverse_scale, equations);
    case 1: return accumulate<1>(points, weights, inverse_scale, equations);
    case 2: return accumulate<2>(points, weights, inverse_scale, equations);
    case 3: return accumulate<3>(points, weights, inverse_scale, equations);
    default: return accumulate<4>(points, weights, inverse_scale, equations);
  }
}

// Solves the leading block of `order`; false when it is singular or badly conditioned.
bool solve(const NormalEquations& equations, int order, double scale, HeightField& out, HeightFitStats* stats) {
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, k_max_terms, k_max_terms>;
  using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, k_max_terms, 1>;
  const int terms = height_coefficient_count(order);
  const Matrix A = equations.A.topLeftCorner(terms, terms);
  const Vector b = equations.b.head(terms);
  const Eigen::LDLT<Matrix> ldlt(A);
  if (ldlt.info() != Eigen::Success) return false;
  const Vector pivots = ldlt.vectorD().cwiseAbs();
  if (!(pivots.minCoeff() > 1e-12 * pivots.maxCoeff())) return false;
  const Vector c = ldlt.solve(b);
  if (!c.allFinite()) return false;

  // Undo the scaling: h/s = sum c_ij (u/s)^i (v/s)^j  =>  a_ij = c_ij s^(1 - i - j).
  out.order = order;
  out.a.fill(0.0);
  const double inverse_scale = 1.0 / scale;
  for_each_term(order, [&](int t, int i, int j) {
    double factor = scale;
    for (int d = 0; d < i + j; ++d) factor *= inverse_scale;
    out.a[t] = c[t] * factor;
  });
  if (stats) {
    // Clamped: for exact data the difference of nearly equal sums can round below zero.
    const double residual = equations.hh - 2.0 * c.dot(b) + c.dot(A * c);
    stats->residual = std::max(residual, 0.0) * scale * scale;
    stats->weight = equations.weight;
    stats->order = order;
  }
  return true;
}

}  // namespace

bool fit_height_field(std::span<const Eigen::Vector3d> points, std::span<const double> weights, int order,
                      double scale, HeightField& out, HeightFitStats* stats) {
  if (order < 0 || order > k_max_height_order || !(scale > 0.0)) return false;
  if (static_cast<int>(points.size()) < height_coefficient_count(order)) return false;
  NormalEquations equations;
  accumulate(points, weights, order, 1.0 / scale, equations);
  return solve(equations, order, scale, out, stats);
}

int fit_height_field_adaptive(std::span<const Eigen::Vector3d> points, std::span<const double> weights, int order,
                              double scale, HeightField& out, HeightFitStats* stats) {
  order = std::min(order, k_max_height_order);
  if (order < 1 || !(scale > 0.0)) return -1;
  NormalEquations equations;
  accumulate(points, weights, order, 1.0 / scale, equations);
  for (int o = order; o >= 1; --o) {
    if (static_cast<int>(points.size()) < height_coefficient_count(o)) continue;
    if (solve(equations, o, scale, out, stats)) return o;
  }
  return -1;
}

}  // namespace scanfit
