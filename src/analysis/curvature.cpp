#include "scanfit/analysis/curvature.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "core/huge_pages.h"
#include "scanfit/analysis/percentile.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/fitting/curvature.h"
#include "scanfit/fitting/height_field.h"
#include "scanfit/neighbors/graph.h"
#include "scanfit/neighbors/grid_sample.h"
#include "scanfit/neighbors/kdtree.h"
#include "scanfit/neighbors/normals.h"
#include "scanfit/neighbors/spacing.h"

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
// A vertex blends the fits of this many nearest centres (a continuous field across the centres).
constexpr std::size_t k_blended_centres = 3;
// Neighbours of a centre in the graph that orients the centres' normals (as PcaNormalParams::orient_k).
constexpr std::size_t k_orientation_neighbors = 8;

struct Scratch {
  std::vector<Neighbor> ball;
  std::vector<Eigen::Vector3d> local;
  std::vector<double> weights;
};

struct CentreFit {
  LocalFrame frame;
  HeightField field;
  double residual_sigma = 0.0;  // RMS of the fit's residuals, corrected for its degrees of freedom
  std::uint32_t ball = 0;       // points in the ball, the centre included
  bool valid = false;
};

// A blend of centres' fits evaluated at a vertex, in world coordinates.
struct Evaluation {
  double k1 = 0.0, k2 = 0.0;
  Eigen::Vector3d d1, d2, normal;
  double distance = 0.0;  // signed, from the vertex to the fitted surfaces along their normals
  std::uint32_t ball = 0;
};

// A fit's shape operator at local (u, v) as a tensor in world coordinates: k1 d1 d1' + k2 d2 d2'
// with curvature_at()'s curvatures and directions, without its eigen-solve. For J = [x_u x_v] and
// the first form I = J'J it is J I^-1 (H / w) I^-1 J' in the fit's frame, which is zero on the
// normal and gives the second form H / w on tangent vectors J a; turned to the world by the
// frame's axes A before the outer product, (A K) (H / w) (A K)' with K = J I^-1.
Eigen::Matrix3d shape_tensor(const Eigen::Matrix3d& axes, const Eigen::Vector2d& gradient,
                             const Eigen::Matrix2d& hessian) {
  const double w = std::sqrt(1.0 + gradient.squaredNorm());
  Eigen::Matrix<double, 3, 2> J;
  J << 1.0, 0.0, 0.0, 1.0, gradient.x(), gradient.y();
  const Eigen::Matrix2d first = J.transpose() * J;
  const Eigen::Matrix<double, 3, 2> K = axes * (J * first.inverse());
  return K * (hessian / w) * K.transpose();
}

// Each fit is evaluated at p by the full Monge formulas in its own frame; the normals, signed
// distances and shape operators (world coordinates) are averaged with `weights`, and the averaged
// operator's principal curvatures in the plane of the averaged normal are the result. One fit
// gives exactly its own curvature at p.
Evaluation evaluate(std::span<const CentreFit* const> blend, std::span<const double> weights,
                    const Eigen::Vector3d& p) {
  Eigen::Matrix3d shape_operator = Eigen::Matrix3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double distance = 0.0, total = 0.0, ball = 0.0;
  for (std::size_t k = 0; k < blend.size(); ++k) {
    const CentreFit& fit = *blend[k];
    const Eigen::Vector3d q = fit.frame.to_local(p);
    const Eigen::Vector2d gradient = fit.field.gradient(q.x(), q.y());
    const Eigen::Vector3d local_normal = Eigen::Vector3d(-gradient.x(), -gradient.y(), 1.0).normalized();
    const Eigen::Matrix3d& axes = fit.frame.axes;
    const double w = weights[k];
    shape_operator.noalias() += w * shape_tensor(axes, gradient, fit.field.hessian(q.x(), q.y()));
    normal += w * (axes * local_normal);
    // The height difference times the normal's height component: the distance to first order.
    distance += w * (q.z() - fit.field.value(q.x(), q.y())) * local_normal.z();
    ball += w * fit.ball;
    total += w;
  }
  Evaluation e;
  e.normal = normal.normalized();
  e.distance = distance / total;
  e.ball = static_cast<std::uint32_t>(std::lround(ball / total));
  if (blend.size() == 1) {
    // Exactly the fit's own values (no round trip through the operator).
    const CentreFit& fit = *blend[0];
    const Eigen::Vector3d q = fit.frame.to_local(p);
    const Curvature c = curvature_at(fit.field, q.x(), q.y());
    e.k1 = c.k1;
    e.k2 = c.k2;
    e.d1 = fit.frame.axes * c.d1;
    e.d2 = fit.frame.axes * c.d2;
    return e;
  }
  const Eigen::Matrix3d axes = LocalFrame::from_normal(Eigen::Vector3d::Zero(), e.normal).axes;
  const Eigen::Matrix<double, 3, 2> tangent = axes.leftCols<2>();
  const Eigen::Matrix2d plane_operator = tangent.transpose() * (shape_operator / total) * tangent;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver;
  solver.computeDirect(plane_operator);  // closed form: exact enough for a 2 x 2, and a vertex's main cost otherwise
  e.k1 = solver.eigenvalues()[1];
  e.k2 = solver.eigenvalues()[0];
  e.d1 = (tangent * solver.eigenvectors().col(1)).normalized();
  e.d2 = e.normal.cross(e.d1);  // right-handed (d1, d2, n), as curvature_at()
  return e;
}

// Fits in the frame of `normal` at `origin`; false when the ball does not determine the fit.
bool fit_in_frame(std::span<const Eigen::Vector3f> positions, const std::vector<Neighbor>& ball,
                  const Eigen::Vector3d& origin, const Eigen::Vector3d& normal, double radius, int order, Scratch& scratch,
                  LocalFrame& frame, HeightField& field, HeightFitStats& stats) {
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

// The fit around vertex i over its ball (left in scratch.ball); false when the ball does not determine it.
bool fit_vertex(const Shape& shape, const KdTree& tree, std::uint32_t i, const Eigen::Vector3d& input_normal,
                double radius, int order, Scratch& scratch, CentreFit& fit) {
  tree.radius_unordered(shape.positions[i], static_cast<float>(radius), scratch.ball);
  const Eigen::Vector3d origin = shape.positions[i].cast<double>();
  HeightFitStats stats;
  // A weighted plane first (a third of the cost of a quadric; over a ball round the vertex its
  // normal is the surface's up to the ball's asymmetry), then the height field in the frame of
  // that normal: it is then nearly level at the vertex, where a truncated polynomial represents
  // the surface best, so a poor starting normal costs nothing.
  if (!fit_in_frame(shape.positions, scratch.ball, origin, input_normal, radius, 1, scratch, fit.frame, fit.field,
                    stats))
    return false;
  const Eigen::Vector3d fitted_normal = fit.frame.axes * fit.field.normal(0.0, 0.0);
  if (!fit_in_frame(shape.positions, scratch.ball, origin, fitted_normal, radius, order, scratch, fit.frame, fit.field,
                    stats))
    return false;
  const double points = double(scratch.local.size()), terms = height_coefficient_count(order);
  fit.residual_sigma = points > terms ? std::sqrt(stats.residual / stats.weight * points / (points - terms)) : 0.0;
  return true;
}

// The noise of a shape from its fits' residuals: the median of those within twice the lower
// quartile. On pure noise that is nearly all of them (one fit's residual is within about 15% of
// sigma), so it is the median; where many balls hold model error instead (a CAD mesh refined at its
// creases, where most vertices are near one), only the quiet ones count.
double noise_of(std::vector<double> sigmas) {
  const double limit = 2.0 * percentile(sigmas, 25.0);
  std::erase_if(sigmas, [&](double s) { return s > limit; });
  return percentile(std::move(sigmas), 50.0);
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
    CentreFit fit;
    for (std::size_t k = begin; k < end; ++k) {
      const std::uint32_t i = ranks[k * stride];
      if (!start[i].isZero() &&
          fit_vertex(shape, tree, i, start[i].cast<double>().normalized(), radius, order, scratch, fit))
        sigmas[k] = fit.residual_sigma;
    }
  });
  std::erase_if(sigmas, [](double s) { return s < 0.0; });
  return noise_of(std::move(sigmas));
}

// Vertices consecutive in Morton order, blended in runs of this many: they lie close together.
constexpr std::size_t k_run = 16;
// A run whose candidate centres are more than this many (it straddles a jump of the Morton
// curve) has its vertices query the tree one by one instead.
constexpr std::size_t k_max_run_candidates = 96;

// The k nearest centres of the vertices of a run: one ball query gathers every centre that can
// be among the k nearest of any of them (those within d_k(c) + 2 rho of the run's middle c, for
// its radius rho and the distance d_k of c's k-th nearest centre: each vertex has k centres within
// d_k(c) + rho), and each vertex picks from those. Exact, ties by centre index, so the result
// does not depend on where runs start (which follows the thread count).
class NearestCentres {
 public:
  NearestCentres(const KdTree& tree, std::span<const Eigen::Vector3f> centres, std::size_t k)
      : tree_(tree), centres_(centres), k_(k) {}

  void start_run(std::span<const Eigen::Vector3f> positions, std::span<const std::uint32_t> run) {
    Eigen::AlignedBox3f box;
    for (std::uint32_t i : run) box.extend(positions[i]);
    const Eigen::Vector3f middle = box.center();
    float spread = 0.0f;
    for (std::uint32_t i : run) spread = std::max(spread, (positions[i] - middle).norm());
    tree_.knn(middle, k_, candidates_);
    use_tree_ = candidates_.size() < k_;
    if (use_tree_) return;
    // A little beyond the bound, so float rounding at its rim cannot drop a centre.
    const float reach = (std::sqrt(candidates_.back().distance2) + 2.0f * spread) * 1.001f;
    tree_.radius_unordered(middle, reach, candidates_);
    use_tree_ = candidates_.size() > k_max_run_candidates;
  }

  void find(const Eigen::Vector3f& p, std::vector<Neighbor>& nearest) const {
    if (use_tree_) {
      tree_.knn(p, k_, nearest);
      return;
    }
    nearest.clear();
    for (const Neighbor& c : candidates_) nearest.push_back({c.index, (centres_[c.index] - p).squaredNorm()});
    const auto closer = [](const Neighbor& a, const Neighbor& b) {
      return a.distance2 < b.distance2 || (a.distance2 == b.distance2 && a.index < b.index);
    };
    std::partial_sort(nearest.begin(), nearest.begin() + std::ptrdiff_t(k_), nearest.end(), closer);
    nearest.resize(k_);
  }

 private:
  const KdTree& tree_;
  std::span<const Eigen::Vector3f> centres_;
  std::size_t k_;
  std::vector<Neighbor> candidates_;
  bool use_tree_ = true;
};

// The fits around the centres (a grid sample of the vertices), with the centres' own kd-tree for
// the blend's nearest-centre queries.
struct CentreFits {
  std::vector<std::uint32_t> centres;
  std::vector<CentreFit> fits;
  std::vector<Eigen::Vector3f> positions;
  std::unique_ptr<KdTree> tree;
};

CentreFits fit_centres(const Shape& shape, const KdTree& tree, std::span<const Eigen::Vector3f> start, double radius,
                       const CurvatureParams& params) {
  CentreFits out;
  // Fits around the centres only (Morton order: neighbouring queries share cache lines).
  out.centres = grid_sample(shape.positions, params.centre_cell * radius);
  const std::vector<std::uint32_t>& centres = out.centres;
  out.fits = detail::huge_page_vector(centres.size(), CentreFit{});
  out.positions.resize(centres.size());
  for (std::size_t c = 0; c < centres.size(); ++c) out.positions[c] = shape.positions[centres[c]];
  out.tree = std::make_unique<KdTree>(out.positions);
  std::vector<Eigen::Vector3f> centre_normals(centres.size());
  for (std::size_t c = 0; c < centres.size(); ++c) centre_normals[c] = start[centres[c]];
  if (params.orient_centres) orient_normals(out.positions, knn_graph(*out.tree, k_orientation_neighbors), centre_normals);
  const std::span<const std::uint32_t> centre_order = out.tree->order();
  parallel_for_chunks(centres.size(), [&](std::size_t begin, std::size_t end) {
    Scratch scratch;
    for (std::size_t r = begin; r < end; ++r) {
      const std::uint32_t c = centre_order[r], i = centres[c];
      if (centre_normals[c].isZero()) continue;
      CentreFit& fit = out.fits[c];
      fit.valid = fit_vertex(shape, tree, i, centre_normals[c].cast<double>().normalized(), radius, params.order,
                             scratch, fit);
      fit.ball = static_cast<std::uint32_t>(scratch.ball.size());
    }
  }, 64);
  return out;
}

// What one vertex's blend needs, reused across the vertices of a thread.
struct BlendScratch {
  Scratch scratch;
  std::vector<Neighbor> nearest;
  CentreFit own;
  std::array<const CentreFit*, k_blended_centres> blend{};
  std::array<double, k_blended_centres> weights{};
};

// Vertex i from the fits of its nearest centres (its own fit where none near has one) into `result`.
void blend_vertex(const Shape& shape, const KdTree& tree, std::span<const Eigen::Vector3f> start, std::uint32_t i,
                  const CentreFits& centres, NearestCentres& nearest_centres, const CurvatureParams& params,
                  BlendScratch& s, CurvatureResult& result) {
  std::vector<Neighbor>& nearest = s.nearest;
  CentreFit& own = s.own;
  std::array<const CentreFit*, k_blended_centres>& blend = s.blend;
  std::array<double, k_blended_centres>& weights = s.weights;
  const std::vector<CentreFit>& fits = centres.fits;
  Scratch& scratch = s.scratch;
  if (start[i].isZero()) return;
  Eigen::Vector3d input_normal = start[i].cast<double>().normalized();
  const Eigen::Vector3d p = shape.positions[i].cast<double>();
  // Modified Shepard weights over the nearest valid centres, ((D - d) / (D d))^2 with D the
  // distance of the next centre: continuous as the nearest ones change, and a vertex at a
  // centre takes that centre's fit alone (so with every vertex a centre this is a fit per vertex).
  nearest_centres.find(shape.positions[i], nearest);
  std::size_t count = 0;
  for (std::size_t k = 0; k < nearest.size() && count < k_blended_centres; ++k)
    if (fits[nearest[k].index].valid) blend[count++] = &fits[nearest[k].index];
  const double far = count < nearest.size() ? std::sqrt(double(nearest.back().distance2)) : 0.0;
  if (count > 0 && (nearest[0].distance2 == 0.0f || !(far > 0.0))) count = 1;
  for (std::size_t k = 0; k < count; ++k) {
    const double d = (blend[k]->frame.origin - p).norm();
    const double shepard = std::max(0.0, far - d) / (far * d);
    weights[k] = count == 1 ? 1.0 : d > 0.0 ? shepard * shepard : 1e300;
  }
  if (count == 0) {
    // No centre near has a fit (a sparse or ragged part): the vertex fits its own ball.
    own.valid = fit_vertex(shape, tree, i, input_normal, result.radius, params.order, scratch, own);
    own.ball = static_cast<std::uint32_t>(scratch.ball.size());
    result.ball_size[i] = own.ball;
    if (!own.valid) return;
    blend[0] = &own;
    weights[0] = 1.0;
    count = 1;
  }
  const Evaluation e = evaluate(std::span(blend.data(), count), std::span(weights.data(), count), p);
  if (params.orient_centres && e.normal.dot(input_normal) < 0.0) input_normal = -input_normal;
  result.k1[i] = static_cast<float>(e.k1);
  result.k2[i] = static_cast<float>(e.k2);
  result.d1[i] = e.d1.cast<float>();
  result.d2[i] = e.d2.cast<float>();
  result.normals[i] = e.normal.cast<float>();
  result.noise_g0[i] = static_cast<float>(std::abs(e.distance));
  result.noise_g1[i] = static_cast<float>(std::acos(std::clamp(e.normal.dot(input_normal), -1.0, 1.0)));
  result.ball_size[i] = e.ball;
  result.fitted[i] = 1;
}

}  // namespace

CurvatureResult estimate_curvature(const Shape& shape, const CurvatureParams& params) {
  const KdTree tree(shape.positions);
  const double spacing = params.radius > 0.0 ? 0.0 : mean_spacing(shape, nullptr, &tree);
  if (shape.has_normals() || shape.size() == 0) return estimate_curvature(shape, tree, shape.normals, spacing, params);
  const std::vector<Eigen::Vector3f> start =
      shape.is_mesh() ? angle_weighted_normals(shape.positions, shape.triangles) : pca_normals(shape.positions, tree);
  return estimate_curvature(shape, tree, start, spacing, params);
}

CurvatureResult estimate_curvature(const Shape& shape, const KdTree& tree, std::span<const Eigen::Vector3f> start,
                                   double spacing, const CurvatureParams& params) {
  if (params.order < 2 || params.order > k_max_height_order)
    throw InputError::parameter("curvature", "order", "2 to 4", params.order);
  if (!(params.radius >= 0.0)) throw InputError::parameter("curvature", "radius", ">= 0", params.radius);
  if (!(params.centre_cell >= 0.0 && params.centre_cell <= 1.0))
    throw InputError::parameter("curvature", "centre_cell", "0 to 1", params.centre_cell);
  const std::size_t n = shape.size();
  if (start.size() != n) throw InputError("curvature: need one starting normal per vertex");

  CurvatureResult result;
  result.k1 = detail::huge_page_vector(n, 0.0f);
  result.k2 = detail::huge_page_vector(n, 0.0f);
  result.d1 = detail::huge_page_vector(n, Eigen::Vector3f::Zero().eval());
  result.d2 = detail::huge_page_vector(n, Eigen::Vector3f::Zero().eval());
  result.normals = detail::huge_page_vector(n, Eigen::Vector3f::Zero().eval());
  result.noise_g0 = detail::huge_page_vector(n, 0.0f);
  result.noise_g1 = detail::huge_page_vector(n, 0.0f);
  result.fitted.assign(n, 0);
  result.ball_size = detail::huge_page_vector<std::uint32_t>(n, 0);
  result.radius = params.radius;
  auto lap = std::chrono::steady_clock::now();
  const auto stage = [&](double& seconds) {
    const auto now = std::chrono::steady_clock::now();
    seconds = std::chrono::duration<double>(now - lap).count();
    lap = now;
  };
  if (n > 0 && !(result.radius > 0.0) && spacing > 0.0) {
    const double noise = pilot_noise(shape, tree, start, k_min_radius_spacings * spacing, params.order);
    result.radius = spacing * std::clamp(k_radius_per_noise * std::cbrt(noise / spacing), k_min_radius_spacings,
                                         k_max_radius_spacings);
  }
  stage(result.pilot_seconds);
  if (n == 0 || !(result.radius > 0.0)) {
    result.unfitted = n;
    return result;
  }

  const CentreFits centres = fit_centres(shape, tree, start, result.radius, params);
  stage(result.fit_seconds);

  const std::span<const std::uint32_t> order = tree.order();
  // Runs start at fixed ranks, not where a thread's chunk does: a run's candidates (or the tree)
  // give the same centres but distances that may differ in the last bit, and so would the result.
  const std::size_t runs = (n + k_run - 1) / k_run;
  parallel_for_chunks(runs, [&](std::size_t first_run, std::size_t last_run) {
    BlendScratch scratch;
    NearestCentres nearest_centres(*centres.tree, centres.positions, k_blended_centres + 1);
    for (std::size_t r = first_run * k_run; r < std::min(n, last_run * k_run); ++r) {
      if (r % k_run == 0) nearest_centres.start_run(shape.positions, order.subspan(r, std::min(k_run, n - r)));
      blend_vertex(shape, tree, start, order[r], centres, nearest_centres, params, scratch, result);
    }
  }, 16);
  stage(result.blend_seconds);
  result.unfitted = static_cast<std::size_t>(std::count(result.fitted.begin(), result.fitted.end(), 0));
  result.centres = centres.centres.size();
  // The noise figure comes from the residual RMS of the centres' fits (|a00| itself is shrunk by
  // the pull of the vertex on its own fit, to about 0.8 sigma on a 30-point ball).
  std::vector<double> sigmas;
  sigmas.reserve(centres.fits.size());
  for (const CentreFit& fit : centres.fits)
    if (fit.valid) sigmas.push_back(fit.residual_sigma);
  result.noise_sigma = noise_of(std::move(sigmas));
  return result;
}

}  // namespace scanfit
