#include "scanfit/smoothing/smooth.h"

#include "scanfit/neighbors/scan_context.h"

#include <algorithm>
#include <cmath>
#include <deque>

#include <tbb/enumerable_thread_specific.h>

#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/fitting/height_field.h"
#include "scanfit/neighbors/grid_sample.h"
#include "scanfit/neighbors/growth.h"
#include "scanfit/neighbors/normals.h"

namespace scanfit {
namespace {

constexpr double k_degree = M_PI / 180.0;
constexpr double k_default_width_spacings = 6.0;
constexpr double k_angle_per_normal_noise = 4.0;
// Not below 10 degrees: on a fillet the normals turn by width/radius across one neighbourhood (19
// degrees on the panel's 30 mm fillet), and a tighter limit leaves a strip too thin to fit. Edges
// sharper than the limit are still kept by the choice of fits in step 2.
constexpr double k_min_default_angle = 10.0 * k_degree;
constexpr double k_max_default_angle = 30.0 * k_degree;
// Fits passing farther than this many sigma from a vertex are penalised when it chooses one.
constexpr double k_gap_sigmas = 3.0;
// A vertex never moves farther than this many sigma in one iteration (noise moves it about one).
constexpr double k_move_sigmas = 6.0;

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

// Fits are made around a grid sample of the vertices, cells this many widths wide: every vertex
// still blends several fits (about five within width/2 on a surface) and a quarter of the fits do.
constexpr double k_centre_cell_widths = 0.4;

// A vertex takes the fits of the centres within this many widths of it.
constexpr double k_reach_widths = 0.5;

// A vertex whose centres all fit worse than this many times the scan's median residual fits its own.
constexpr double k_own_fit_sigmas = 2.0;

// A fit whose residual exceeds this many times the scan's median is refitted over a neighbourhood
// this fraction of the width.
constexpr double k_biased_fit_sigmas = 3.0;
constexpr double k_narrow_width = 0.6;

// A fit around one centre: the height field in the frame of (position, normal) of that iteration.
struct CentreFit {
  HeightField field;
  Eigen::Matrix3f axes;  // float: unit vectors, and they are many
  float sigma = 0.0f;    // weighted residual RMS, model units
  bool valid = false;
};

class Smoother {
 public:
  static constexpr std::uint32_t k_no_fit = ~std::uint32_t{0};

  Smoother(const NeighborGraph& graph, std::span<const Eigen::Vector3f> input, double width, int order)
      : graph_(graph), width_(width), order_(order),
        centres_(grid_sample(input, k_centre_cell_widths * width)), fit_of_(input.size(), k_no_fit) {
    for (std::size_t c = 0; c < centres_.size(); ++c) fit_of_[centres_[c]] = static_cast<std::uint32_t>(c);
  }

  // Step 1: a fit around every centre over its angle-limited neighbourhood.
  void fit_all(std::span<const Eigen::Vector3f> positions, std::span<const Eigen::Vector3f> normals, double angle) {
    fits_.assign(centres_.size(), {});
    parallel_for_chunks(centres_.size(), [&](std::size_t begin, std::size_t end) {
      Scratch& scratch = scratch_.local();
      for (std::size_t c = begin; c < end; ++c)
        fits_[c] = fit_vertex(centres_[c], positions, normals, angle, width_, scratch);
    }, 64);
    // A residual well above the scan's typical one is the model's error, not noise: the
    // neighbourhood reaches across an edge the angle test let through, or across a change of
    // curvature too abrupt for the polynomial, and its slope is off by degrees. A smaller
    // neighbourhood there (the seeds' erosion) trades a little noise for the bias.
    const double typical = typical_sigma();
    parallel_for_chunks(centres_.size(), [&](std::size_t begin, std::size_t end) {
      Scratch& scratch = scratch_.local();
      for (std::size_t c = begin; c < end; ++c) {
        if (!fits_[c].valid || !(fits_[c].sigma > k_biased_fit_sigmas * typical)) continue;
        const CentreFit narrow =
            fit_vertex(centres_[c], positions, normals, angle, k_narrow_width * width_, scratch);
        if (narrow.valid) fits_[c] = narrow;
      }
    }, 64);
  }

  struct Scratch {
    GrowthWorkspace workspace;
    std::vector<std::uint32_t> neighborhood;
    std::vector<Eigen::Vector3d> local;
    std::vector<double> weights;
  };

  CentreFit fit_vertex(std::uint32_t v, std::span<const Eigen::Vector3f> positions,
                       std::span<const Eigen::Vector3f> normals, double angle, double width, Scratch& scratch) const {
    CentreFit fit;
    if (normals[v].isZero()) return fit;
    grow_neighborhood(graph_, positions, normals, v, {.max_distance = width, .max_angle = angle}, scratch.workspace,
                      scratch.neighborhood);
    const LocalFrame frame = LocalFrame::from_normal(positions[v].cast<double>(), normals[v].cast<double>());
    fit.axes = frame.axes.cast<float>();
    scratch.local.clear();
    scratch.weights.clear();
    const double width2 = width * width;
    const Eigen::Matrix3d axes = fit.axes.cast<double>();
    for (std::uint32_t k : scratch.neighborhood) {
      const Eigen::Vector3d d = positions[k].cast<double>() - frame.origin;
      scratch.local.push_back(axes.transpose() * d);
      scratch.weights.push_back(neighbor_weight(d.squaredNorm(), width2));
    }
    HeightFitStats stats;
    const int used = fit_height_field_adaptive(scratch.local, scratch.weights, order_, width, fit.field, &stats);
    const double n = static_cast<double>(scratch.local.size());
    const double terms = used < 1 ? 0.0 : height_coefficient_count(used);
    // A fit through as many points as coefficients interpolates them: its residual says nothing
    // about the noise, and it would win every choice with a cost of zero.
    if (used < 1 || n < terms + 1) return fit;
    // Residuals of a least-squares fit underestimate the noise by the fitted degrees of freedom.
    const double dof = n > terms ? n / (n - terms) : 1.0;
    fit.sigma = static_cast<float>(std::sqrt(stats.residual / stats.weight * dof));
    fit.valid = true;
    return fit;
  }

  // Median residual of this iteration's fits (0 when none).
  double typical_sigma() const {
    std::vector<double> sigmas;
    for (const CentreFit& f : fits_)
      if (f.valid) sigmas.push_back(f.sigma);
    return median(std::move(sigmas));
  }

  // Per vertex, the centres within width/2 with a fit it may take (sorted, so that the blend's sum
  // does not depend on the threads). Found from the centres, each growing once over its reach, and
  // not from every vertex: the centres are a sixth of the vertices.
  void find_candidates(std::span<const Eigen::Vector3f> positions) {
    const std::size_t n = positions.size();
    const GrowthLimits reach{.max_distance = k_reach_widths * width_};
    // Per thread, the vertices each centre reached, one run per centre: (centre, run length), held
    // until they are sorted into the lists (4 bytes a pair at the peak, 21 MB at 1M points, where
    // a second growth stored nothing). A deque grows without a vector's doubling.
    struct Reached {
      std::deque<std::uint32_t> vertices;
      std::vector<std::pair<std::uint32_t, std::uint32_t>> runs;
    };
    tbb::enumerable_thread_specific<Reached> reached;
    parallel_for_chunks(
        centres_.size(),
        [&](std::size_t begin, std::size_t end) {
          Scratch& scratch = scratch_.local();
          Reached& mine = reached.local();
          for (std::size_t c = begin; c < end; ++c) {
            if (!fits_[c].valid) continue;
            grow_neighborhood(graph_, positions, {}, centres_[c], reach, scratch.workspace, scratch.neighborhood);
            mine.vertices.insert(mine.vertices.end(), scratch.neighborhood.begin(), scratch.neighborhood.end());
            mine.runs.emplace_back(static_cast<std::uint32_t>(c), static_cast<std::uint32_t>(scratch.neighborhood.size()));
          }
        },
        64);
    const auto for_each_pair = [&](auto&& visit) {
      for (const Reached& mine : reached) {
        auto vertex = mine.vertices.begin();
        for (const auto& [c, count] : mine.runs)
          for (std::uint32_t k = 0; k < count; ++k) visit(c, *vertex++);
      }
    };
    // Counted into offsets[v + 1], summed, then filled through offsets[v], which so moves to where
    // v + 1 begins: shifted back by one, it is the start of every list again.
    std::vector<std::size_t>& offsets = candidate_offsets_;
    offsets.assign(n + 1, 0);
    for_each_pair([&](std::uint32_t, std::uint32_t v) { ++offsets[v + 1]; });
    for (std::size_t v = 0; v < n; ++v) offsets[v + 1] += offsets[v];
    candidates_.resize(offsets[n]);
    for_each_pair([&](std::uint32_t c, std::uint32_t v) { candidates_[offsets[v]++] = c; });
    std::copy_backward(offsets.begin(), offsets.end() - 1, offsets.end());
    offsets[0] = 0;
    parallel_for_chunks(n, [&](std::size_t begin, std::size_t end) {
      for (std::size_t v = begin; v < end; ++v)
        std::sort(candidates_.begin() + static_cast<std::ptrdiff_t>(offsets[v]),
                  candidates_.begin() + static_cast<std::ptrdiff_t>(offsets[v + 1]));
    });
  }

  // Step 2: every vertex moves onto a blend of the best fits around it. The noise scale of the
  // choice is local (the smallest residual among its candidates), so clean and noisy parts of one
  // scan each get their own; the move limit also allows the scan's typical (median) residual, so
  // that a vertex whose candidates happen to fit unusually well is not held back. A vertex with no
  // centre's fit within reach (sparse or ragged parts) fits its own.
  void project_all(std::span<const Eigen::Vector3f> positions, std::span<const Eigen::Vector3f> normals, double angle,
                   double typical_sigma, PositionVector& new_positions, std::vector<Eigen::Vector3f>& new_normals,
                   std::vector<std::uint8_t>& moved) {
    new_positions.assign(positions.begin(), positions.end());
    new_normals.assign(normals.begin(), normals.end());
    moved.assign(positions.size(), 0);
    find_candidates(positions);
    // Below this a fit is exact for our purposes (float positions): relative to the width.
    const double sigma_floor = 1e-6 * width_;
    const double reach = k_reach_widths * width_;
    parallel_for_chunks(positions.size(), [&](std::size_t begin, std::size_t end) {
      Scratch& scratch = scratch_.local();
      struct Choice {
        Eigen::Vector3d position;
        Eigen::Vector3d normal;
        double gap;
        double sigma;
        double cost;
        Eigen::Vector3d origin;
      };
      std::vector<Choice> choices;
      auto add_choice = [&](std::uint32_t u, const CentreFit& fit, const Eigen::Vector3d& p) {
        const Eigen::Matrix3d axes = fit.axes.cast<double>();
        const Eigen::Vector3d origin = positions[u].cast<double>();
        const Eigen::Vector3d q = axes.transpose() * (p - origin);
        const double h = fit.field.value(q.x(), q.y());
        choices.push_back({origin + axes * Eigen::Vector3d(q.x(), q.y(), h), axes * fit.field.normal(q.x(), q.y()),
                           std::abs(q.z() - h), double(fit.sigma), 0.0, origin});
      };
      for (std::size_t i = begin; i < end; ++i) {
        const auto v = static_cast<std::uint32_t>(i);
        if (normals[v].isZero()) continue;
        const Eigen::Vector3d p = positions[v].cast<double>();
        choices.clear();
        for (std::size_t k = candidate_offsets_[v]; k < candidate_offsets_[v + 1]; ++k)
          add_choice(centres_[candidates_[k]], fits_[candidates_[k]], p);
        auto local_sigma = [&] {
          double sigma = std::numeric_limits<double>::infinity();
          for (const Choice& c : choices) sigma = std::min(sigma, c.sigma);
          return std::max(sigma, sigma_floor);
        };
        // Near an edge every centre around may straddle it; the vertex's own angle-limited fit
        // then is the one that describes it.
        if (fit_of_[v] == k_no_fit && (choices.empty() || local_sigma() > k_own_fit_sigmas * typical_sigma)) {
          const CentreFit own = fit_vertex(v, positions, normals, angle, width_, scratch);
          if (own.valid) add_choice(v, own, p);
        }
        if (choices.empty()) continue;
        const double sigma = local_sigma();
        double best = std::numeric_limits<double>::infinity();
        for (Choice& c : choices) {
          const double excess = std::max(0.0, c.gap - k_gap_sigmas * sigma);
          c.cost = c.sigma * c.sigma + excess * excess;
          best = std::min(best, c.cost);
        }
        // Soft choice: fits within about sigma^2 of the best share the vertex; fits from across an
        // edge (large gap) or straddling it (large residual) get no weight.
        Eigen::Vector3d position = Eigen::Vector3d::Zero();
        Eigen::Vector3d normal = Eigen::Vector3d::Zero();
        double total = 0.0;
        for (const Choice& c : choices) {
          const double w = std::exp(-(c.cost - best) / (sigma * sigma));
          position += w * c.position;
          // A fit's slope is best known at its centre: the normal leans on the nearer ones.
          normal += w * neighbor_weight((c.origin - p).squaredNorm(), reach * reach) * c.normal;
          total += w;
        }
        position /= total;
        // No fit around it describes a vertex this far off (a corner where every neighbourhood
        // straddles an edge): it stays rather than jump onto a surface it does not lie on. Written
        // so that a NaN stays too.
        const double move_limit = k_move_sigmas * std::max(sigma, typical_sigma);
        if (!((position - p).norm() <= move_limit)) continue;
        new_positions[v] = position.cast<float>();
        new_normals[v] = normal.normalized().cast<float>();
        moved[v] = 1;
      }
    });
  }

  Scratch& scratch() const { return scratch_.local(); }
  double width() const { return width_; }

 private:
  const NeighborGraph& graph_;
  double width_;
  int order_;
  std::vector<std::uint32_t> centres_;
  std::vector<std::uint32_t> fit_of_;  // per vertex: its index in centres_, or k_no_fit
  std::vector<CentreFit> fits_;        // per centre, this iteration
  // Per vertex v, the centres candidates_[candidate_offsets_[v] .. candidate_offsets_[v + 1]), this iteration.
  std::vector<std::size_t> candidate_offsets_;
  std::vector<std::uint32_t> candidates_;
  // Scratch per thread: the growth workspace holds a stamp per vertex, so it must not be made per
  // chunk of work.
  mutable tbb::enumerable_thread_specific<Scratch> scratch_;
};


// The angle limit from the data: fits on a fixed sample of vertices with a loose limit, then the
// median angle between the input normals and the fitted ones.
double default_angle(Smoother& smoother, std::span<const Eigen::Vector3f> positions,
                     std::span<const Eigen::Vector3f> normals) {
  const std::size_t samples = std::min<std::size_t>(positions.size(), 4000);
  if (samples == 0) return k_max_default_angle;
  const std::size_t stride = positions.size() / samples;
  std::vector<double> angles(samples, -1.0);
  parallel_for_chunks(samples, [&](std::size_t begin, std::size_t end) {
    Smoother::Scratch& scratch = smoother.scratch();
    for (std::size_t s = begin; s < end; ++s) {
      const auto v = static_cast<std::uint32_t>(s * stride);
      const CentreFit fit = smoother.fit_vertex(v, positions, normals, k_max_default_angle, smoother.width(), scratch);
      if (fit.valid) angles[s] = std::acos(std::clamp(fit.field.normal(0.0, 0.0).z(), -1.0, 1.0));
    }
  });
  std::erase_if(angles, [](double a) { return a < 0.0; });
  return std::clamp(k_angle_per_normal_noise * median(angles), k_min_default_angle, k_max_default_angle);
}

// Holds every position within `tolerance` of its input; returns how many it held back. Shrinking
// in double can still round to a float just outside, so it steps back until the float is inside.
std::size_t hold_within(std::span<const Eigen::Vector3f> input, double tolerance, std::span<Eigen::Vector3f> positions) {
  std::vector<std::uint8_t> held(positions.size(), 0);
  parallel_for(positions.size(), [&](std::size_t i) {
    const Eigen::Vector3d origin = input[i].cast<double>();
    const Eigen::Vector3d step = positions[i].cast<double>() - origin;
    const double length = step.norm();
    if (length <= tolerance) return;
    held[i] = 1;
    double scale = length > 0.0 && std::isfinite(length) ? tolerance / length : 0.0;
    Eigen::Vector3f inside = (origin + scale * step).cast<float>();
    while (!((inside.cast<double>() - origin).norm() <= tolerance) && scale > 0.0) {
      scale = std::nextafter(scale, 0.0) * (1.0 - 1e-7);
      inside = (origin + scale * step).cast<float>();
    }
    positions[i] = scale > 0.0 ? inside : input[i];
  });
  return static_cast<std::size_t>(std::count(held.begin(), held.end(), 1));
}

}  // namespace

// The steps of smooth(); each iteration, from the previous positions:
// 1. Fits are made around centres: one vertex per occupied cell of a grid 0.4 x width wide (about
//    a sixth of the vertices at the default width). Each grows a neighbourhood by breadth-first
//    search over `graph` (mesh edges, or the k-NN graph of a cloud) within `width` of it and within
//    `angle` of its normal, and fits a height field of `order` in its local frame by weighted least
//    squares (weights (1 - d^2/w^2)^2). A fit whose residual is over 3 times the median of all fits
//    (its neighbourhood spans an edge the angle test let through, or an abrupt change of curvature)
//    is refitted within 0.6 x width. The normals of the angle test are the input's (angle-weighted
//    for meshes, PCA for clouds) in the first iteration and the fitted normals after it.
// 2. Each vertex then blends the fits of the centres within width/2 of it (no angle limit here)
//    with weights exp(-(cost - best cost) / sigma^2), cost being a fit's residual variance plus the
//    square of how much farther than 3 sigma it passes from the vertex, and moves onto the blend;
//    sigma is the smallest residual among those fits, so clean and noisy parts of a scan each get
//    their own scale. The normal is blended likewise, leaning on the nearer centres. A vertex with
//    no centre in reach, or whose centres all fit worse than twice the median residual, adds a fit
//    of its own. A vertex the blend would move farther than 6 sigma (or 6 times the median
//    residual, if larger) stays: no fit around it describes it. A vertex near a sharp edge so takes
//    a fit from its own side whose neighbourhood does not reach the edge (the seeds' neighbourhood
//    erosion, done by choice and by the narrower refit), and the edge stays sharp.
SmoothResult smooth(ScanContext& context, const SmoothParams& params) {
  if (params.order < 1 || params.order > k_max_height_order)
    throw InputError::parameter("smooth", "order", "1 to 4", params.order);
  if (params.iterations < 0) throw InputError::parameter("smooth", "iterations", ">= 0", params.iterations);
  if (!(params.width >= 0.0)) throw InputError::parameter("smooth", "width", ">= 0", params.width);
  if (!(params.tolerance >= 0.0)) throw InputError::parameter("smooth", "tolerance", ">= 0", params.tolerance);

  SmoothResult result;
  const Shape& shape = context.shape();
  const std::size_t n = shape.size();
  const NeighborGraph& graph = context.graph();
  result.positions = shape.positions;
  // Normals the angle test can trust on noisy data: a scan's stored normals may come from elsewhere.
  const std::span<const Eigen::Vector3f> start = context.geometric_normals();
  result.normals.assign(start.begin(), start.end());
  result.displacement.assign(n, 0.0f);
  result.width = params.width > 0.0 ? params.width : k_default_width_spacings * context.spacing();
  // The graph, the normals and the spacing were all a cloud's kd-tree was for here.
  context.done_with_kd_tree();
  if (n == 0 || !(result.width > 0.0)) return result;

  Smoother smoother(graph, shape.positions, result.width, params.order);
  result.angle = params.angle > 0.0 ? params.angle : default_angle(smoother, result.positions, result.normals);

  PositionVector next_positions;
  std::vector<Eigen::Vector3f> next_normals;
  std::vector<std::uint8_t> moved;
  for (int iteration = 0; iteration < params.iterations; ++iteration) {
    smoother.fit_all(result.positions, result.normals, result.angle);
    const double typical_sigma = smoother.typical_sigma();
    if (iteration == 0) result.noise = typical_sigma;
    smoother.project_all(result.positions, result.normals, result.angle, typical_sigma, next_positions, next_normals,
                         moved);
    result.positions.swap(next_positions);
    result.normals.swap(next_normals);
    result.unfitted = static_cast<std::size_t>(std::count(moved.begin(), moved.end(), 0));
    // Every iteration starts from positions within the tolerance.
    result.clamped = hold_within(shape.positions, params.tolerance, result.positions);
    if (params.progress) params.progress(double(iteration + 1) / double(params.iterations));
  }
  result.iterations = params.iterations;

  double sum2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d step = result.positions[i].cast<double>() - shape.positions[i].cast<double>();
    result.displacement[i] = static_cast<float>(step.dot(result.normals[i].cast<double>()));
    result.max_displacement = std::max(result.max_displacement, step.norm());
    sum2 += step.squaredNorm();
  }
  result.rms_displacement = std::sqrt(sum2 / static_cast<double>(n));
  return result;
}

}  // namespace scanfit
