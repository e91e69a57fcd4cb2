#include "reconstruction/octree.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_sort.h>

#include "scanfit/core/parallel.h"
#include "scanfit/geometry/shape.h"
#include "scanfit/neighbors/kdtree.h"

namespace scanfit::reconstruction {

namespace {

// MPU's support: 0.75 times the cell's diagonal, so neighbouring supports overlap well.
constexpr double k_support_per_diagonal = 0.75;

}  // namespace

// A cell waiting to be fitted or split: its node, level, lattice coordinates at that level and its
// points, a range of the points sorted by their Morton code at the finest level.
struct Task {
  std::uint32_t node = 0;
  int depth = 0;
  Eigen::Vector3i cell = Eigen::Vector3i::Zero();
  std::uint32_t begin = 0, end = 0;
};

struct Outcome {
  std::optional<CellFit> fit;  // a leaf
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.0;
  bool split = false;
};

namespace {

struct Scratch {
  std::vector<Neighbor> found;
  SupportPoints support;
  std::vector<std::int32_t> labels;
};

}  // namespace

PartitionOfUnity::PartitionOfUnity(const OctreeInput& input, const OctreeParams& params) { build(input, params); }

// The points sorted by their Morton code at the finest level: every cell's points are a range.
std::vector<std::pair<std::uint64_t, std::uint32_t>> PartitionOfUnity::sort_points(
    std::span<const Eigen::Vector3f> positions) const {
  const double cells = std::ldexp(1.0, depth_);
  std::vector<std::pair<std::uint64_t, std::uint32_t>> sorted(positions.size());
  parallel_for(positions.size(), [&](std::size_t i) {
    const Eigen::Vector3d q = (positions[i].cast<double>() - origin_) * (cells / side_);
    const auto c = [&](double v) { return static_cast<std::uint32_t>(std::clamp(v, 0.0, cells - 1.0)); };
    sorted[i] = {morton_code(c(q.x()), c(q.y()), c(q.z())), static_cast<std::uint32_t>(i)};
  });
  tbb::parallel_sort(sorted.begin(), sorted.end());
  return sorted;
}

namespace {

// The support's points in `scratch.support`, and its radius: the ball of `radius` about `centre`,
// grown to hold `at_least` points.
double gather_support(const Eigen::Vector3f& centre, double radius, std::size_t at_least, const OctreeInput& input,
                      Scratch& scratch) {
  input.tree->radius_unordered(centre, static_cast<float>(radius), scratch.found);
  if (scratch.found.size() < at_least) {
    input.tree->knn(centre, at_least, scratch.found);
    radius = std::max(radius, 1.0001 * std::sqrt(static_cast<double>(scratch.found.back().distance2)));
  }
  SupportPoints& support = scratch.support;
  support.clear();
  for (const Neighbor& nb : scratch.found) {
    support.positions.emplace_back(input.positions[nb.index].cast<double>());
    support.normals.emplace_back(input.normals[nb.index].cast<double>());
    if (!input.regions.empty()) support.regions.push_back(input.regions[nb.index]);
    if (!input.feet.empty()) support.feet.emplace_back(input.feet[nb.index].cast<double>());
  }
  return radius;
}

// Fits a cell, or says to split it: too many points to fit, or a fit that does not hold above the
// finest level.
Outcome fit_task(const Task& task, const Eigen::Vector3d& origin, double side, int depth, const OctreeInput& input,
                 const OctreeParams& params, Scratch& scratch) {
  Outcome out;
  const double cell_side = side / std::ldexp(1.0, task.depth);
  out.centre = origin + (task.cell.cast<double>() + Eigen::Vector3d::Constant(0.5)) * cell_side;
  if (task.end - task.begin > params.max_fit_points && task.depth < depth) {
    out.split = true;
    return out;
  }
  const Eigen::Vector3f centre = out.centre.cast<float>();
  out.radius =
      gather_support(centre, k_support_per_diagonal * std::sqrt(3.0) * cell_side, params.min_support, input, scratch);
  CellFit fit = fit_cell(scratch.support, params.fit, scratch.labels);
  if (task.depth < depth && (fit.pieces.empty() || !fit.holds)) {
    out.split = true;
    return out;
  }
  // At the finest level a support of few points may hold too few of a face for a piece of its own
  // (near a corner, 2 of 16): once, twice the points, kept if that fit holds. Not where half the
  // points lie beyond: that is noise above the tolerance, which no support would hold (a noisy
  // scan's every finest cell: the PCL table scene 10.8 -> 8.9 s).
  if (!fit.holds && scratch.found.size() < 2 * params.min_support && 2 * fit.outside < scratch.found.size()) {
    const double wider = gather_support(centre, out.radius, 2 * params.min_support, input, scratch);
    CellFit wider_fit = fit_cell(scratch.support, params.fit, scratch.labels);
    if (wider_fit.holds && !wider_fit.pieces.empty()) fit = std::move(wider_fit), out.radius = wider;
  }
  if (!fit.pieces.empty()) out.fit = std::move(fit);
  return out;
}

}  // namespace

void PartitionOfUnity::add_leaf(const Task& task, Outcome& out) {
  if (!out.fit) return;  // nothing fits here: the neighbours' supports cover the cell
  const auto count = static_cast<std::uint8_t>(out.fit->pieces.size());
  leaves_.push_back(Leaf{out.centre, out.radius, out.fit->rms,
                         CellImplicit{static_cast<std::uint32_t>(pieces_.size()), count, out.fit->combine}});
  pieces_.insert(pieces_.end(), out.fit->pieces.begin(), out.fit->pieces.end());
  sharp_leaves_ += count > 1 ? 1 : 0;
  nodes_[task.node].leaf = static_cast<std::int32_t>(leaves_.size() - 1);
}

void PartitionOfUnity::add_children(const Task& task, std::span<const std::pair<std::uint64_t, std::uint32_t>> sorted,
                                    std::vector<Task>& next) {
  // The children's points are consecutive: the next three code bits name the octant.
  const int shift = 3 * (depth_ - task.depth - 1);
  nodes_[task.node].first_child = static_cast<std::uint32_t>(nodes_.size());
  std::uint32_t begin = task.begin;
  for (std::uint32_t octant = 0; octant < 8; ++octant) {
    const auto stop = std::partition_point(sorted.begin() + begin, sorted.begin() + task.end,
                                           [&](const auto& key) { return ((key.first >> shift) & 7u) <= octant; });
    const auto end = static_cast<std::uint32_t>(stop - sorted.begin());
    if (end == begin) continue;
    const Eigen::Vector3i cell = 2 * task.cell + Eigen::Vector3i(octant & 1u, (octant >> 1) & 1u, (octant >> 2) & 1u);
    next.push_back(Task{static_cast<std::uint32_t>(nodes_.size()), task.depth + 1, cell, begin, end});
    nodes_.emplace_back();
    ++nodes_[task.node].child_count;
    begin = end;
  }
}

void PartitionOfUnity::build(const OctreeInput& input, const OctreeParams& params) {
  const std::size_t n = input.positions.size();
  const BoundingBox box = bounding_box(input.positions);
  depth_ = params.depth;
  // A little margin, so no point lies on the cube's faces.
  side_ = std::max(box.extent().maxCoeff(), 1e-30) * 1.02;
  origin_ = 0.5 * (box.min + box.max) - Eigen::Vector3d::Constant(0.5 * side_);
  const auto sorted = sort_points(input.positions);
  nodes_.assign(1, Node{});
  std::vector<Task> level{Task{0, 0, Eigen::Vector3i::Zero(), 0, static_cast<std::uint32_t>(n)}};
  std::size_t settled = 0;  // points of cells that became leaves, for progress
  while (!level.empty()) {
    std::vector<Outcome> outcomes(level.size());
    parallel_for_chunks(
        level.size(),
        [&](std::size_t first, std::size_t last) {
          Scratch scratch;
          for (std::size_t t = first; t < last; ++t)
            outcomes[t] = fit_task(level[t], origin_, side_, depth_, input, params, scratch);
        },
        8);
    std::vector<Task> next;
    for (std::size_t t = 0; t < level.size(); ++t) {
      if (outcomes[t].split) {
        add_children(level[t], sorted, next);
      } else {
        settled += level[t].end - level[t].begin;
        add_leaf(level[t], outcomes[t]);
      }
    }
    level = std::move(next);
    if (params.progress && n > 0) params.progress(static_cast<double>(settled) / static_cast<double>(n));
  }
  set_reach();
}

// Reach boxes bottom-up: children always come after their parent.
void PartitionOfUnity::set_reach() {
  for (std::size_t i = nodes_.size(); i-- > 0;) {
    Node& node = nodes_[i];
    node.reach_low.setConstant(std::numeric_limits<float>::infinity());
    node.reach_high.setConstant(-std::numeric_limits<float>::infinity());
    if (node.leaf >= 0) {
      const Leaf& leaf = leaves_[static_cast<std::size_t>(node.leaf)];
      node.reach_low = (leaf.centre - Eigen::Vector3d::Constant(leaf.radius)).cast<float>();
      node.reach_high = (leaf.centre + Eigen::Vector3d::Constant(leaf.radius)).cast<float>();
    }
    for (std::uint32_t c = node.first_child; c < node.first_child + node.child_count; ++c) {
      node.reach_low = node.reach_low.cwiseMin(nodes_[c].reach_low);
      node.reach_high = node.reach_high.cwiseMax(nodes_[c].reach_high);
    }
  }
}

std::optional<FieldSample> PartitionOfUnity::evaluate(const Eigen::Vector3d& x) const {
  double weight = 0.0, weighted = 0.0;
  Eigen::Vector3d weight_gradient = Eigen::Vector3d::Zero(), weighted_gradient = Eigen::Vector3d::Zero();
  const Eigen::Vector3f xf = x.cast<float>();
  std::uint32_t stack[256];
  std::size_t top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if ((xf.array() < node.reach_low.array()).any() || (xf.array() > node.reach_high.array()).any()) continue;
    if (node.leaf >= 0) {
      const Leaf& leaf = leaves_[static_cast<std::size_t>(node.leaf)];
      const Eigen::Vector3d offset = x - leaf.centre;
      const double distance = offset.norm();
      const auto [w, dw] = partition_weight(distance / leaf.radius);
      if (w > 0.0) {
        const FieldSample f = leaf.implicit.evaluate(pieces_, x);
        const Eigen::Vector3d gw =
            distance > 0.0 ? Eigen::Vector3d(offset * (dw / (distance * leaf.radius))) : Eigen::Vector3d::Zero();
        weight += w;
        weighted += w * f.value;
        weight_gradient += gw;
        weighted_gradient += gw * f.value + w * f.gradient;
      }
    }
    for (std::uint32_t c = node.first_child; c < node.first_child + node.child_count; ++c) stack[top++] = c;
  }
  if (!(weight > 0.0)) return std::nullopt;
  const double value = weighted / weight;
  return FieldSample{value, (weighted_gradient - value * weight_gradient) / weight};
}

}  // namespace scanfit::reconstruction
