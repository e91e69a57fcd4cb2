#include "scanfit/compare/compare.h"

#include "scanfit/neighbors/scan_context.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <Eigen/Dense>

#include "scanfit/compare/aabb_tree.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/neighbors/kdtree.h"
#include "scanfit/neighbors/normals.h"

namespace scanfit {

struct ReferenceSurface::Impl {
  std::vector<Eigen::Vector3f> normals;
  std::vector<Triangle> triangles;   // mesh
  std::optional<AabbTree> tree;      // mesh
  PositionVector positions;          // cloud, unless borrowed
  std::optional<KdTree> own_kdtree;         // cloud, unless borrowed
  std::span<const Eigen::Vector3f> points;  // cloud: `positions` or a context's
  const KdTree* kdtree = nullptr;           // cloud: `own_kdtree` or a context's
  std::size_t k = 12;

  double mesh_distance(const Eigen::Vector3d& p) const {
    const ClosestPoint closest = tree->closest(p);
    const Triangle& t = triangles[closest.triangle];
    const Eigen::Vector3d normal = closest.barycentric[0] * normals[t[0]].cast<double>() +
                                   closest.barycentric[1] * normals[t[1]].cast<double>() +
                                   closest.barycentric[2] * normals[t[2]].cast<double>();
    const double distance = std::sqrt(closest.distance2);
    return (p - closest.point).dot(normal) < 0 ? -distance : distance;
  }

  double cloud_distance(const Eigen::Vector3d& p) const {
    thread_local std::vector<Neighbor> found;
    kdtree->knn(p.cast<float>(), k, found);
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero(), orientation = Eigen::Vector3d::Zero();
    for (const Neighbor& n : found) {
      centroid += points[n.index].cast<double>();
      orientation += normals[n.index].cast<double>();
    }
    centroid /= static_cast<double>(found.size());
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    for (const Neighbor& n : found) {
      const Eigen::Vector3d d = points[n.index].cast<double>() - centroid;
      covariance += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
    Eigen::Vector3d normal = solver.eigenvectors().col(0);
    // Too few or collinear neighbours fix no plane: fall back to the nearest point and its normal.
    if (found.size() < 3 || !(solver.eigenvalues()[1] > 1e-12 * std::max(solver.eigenvalues()[2], 1e-300))) {
      const Eigen::Vector3d nearest = points[found[0].index].cast<double>();
      const double distance = (p - nearest).norm();
      return (p - nearest).dot(normals[found[0].index].cast<double>()) < 0 ? -distance : distance;
    }
    if (normal.dot(orientation) < 0) normal = -normal;
    return (p - centroid).dot(normal);
  }
};

ReferenceSurface::ReferenceSurface(const Shape& reference, const CompareParams& params) : impl_(std::make_unique<Impl>()) {
  if (reference.size() == 0) throw InputError("compare: the reference has no points");
  if (params.cloud_k < 3) throw InputError::parameter("compare", "cloud_k", ">= 3", params.cloud_k);
  impl_->k = params.cloud_k;
  if (reference.is_mesh()) {
    impl_->normals = reference.has_normals() ? reference.normals
                                             : angle_weighted_normals(reference.positions, reference.triangles);
    impl_->triangles = reference.triangles;
    impl_->tree.emplace(reference.positions, reference.triangles);
  } else {
    impl_->positions = reference.positions;
    impl_->kdtree = &impl_->own_kdtree.emplace(impl_->positions);
    impl_->points = impl_->positions;
    impl_->normals = reference.has_normals() ? reference.normals : pca_normals(impl_->positions, *impl_->kdtree);
  }
}

ReferenceSurface::ReferenceSurface(ScanContext& context, std::span<const Eigen::Vector3f> normals,
                                   const CompareParams& params)
    : impl_(std::make_unique<Impl>()) {
  if (context.size() == 0) throw InputError("compare: the reference has no points");
  if (params.cloud_k < 3) throw InputError::parameter("compare", "cloud_k", ">= 3", params.cloud_k);
  if (normals.size() != context.size()) throw InputError("compare: one normal per reference point");
  impl_->k = params.cloud_k;
  impl_->normals.assign(normals.begin(), normals.end());
  if (context.is_mesh()) {
    impl_->triangles = context.shape().triangles;
    impl_->tree.emplace(context.positions(), impl_->triangles);
  } else {
    impl_->kdtree = &context.kd_tree();
    impl_->points = context.positions();
  }
}

ReferenceSurface::~ReferenceSurface() = default;
ReferenceSurface::ReferenceSurface(ReferenceSurface&&) noexcept = default;
ReferenceSurface& ReferenceSurface::operator=(ReferenceSurface&&) noexcept = default;

double ReferenceSurface::signed_distance(const Eigen::Vector3d& p) const {
  return impl_->tree ? impl_->mesh_distance(p) : impl_->cloud_distance(p);
}

namespace {}  // namespace

std::vector<float> signed_distances(std::span<const Eigen::Vector3f> from, const ReferenceSurface& to) {
  std::vector<float> d(from.size());
  parallel_for(
      from.size(), [&](std::size_t i) { d[i] = static_cast<float>(to.signed_distance(from[i].cast<double>())); }, 1024);
  return d;
}

CompareResult compare(const Shape& a, const Shape& b, const CompareParams& params) {
  if (a.size() == 0) throw InputError("compare: A has no points");
  return compare_distances(signed_distances(a.positions, ReferenceSurface(b, params)),
                           signed_distances(b.positions, ReferenceSurface(a, params)));
}

CompareResult compare_distances(std::vector<float> deviation, std::span<const float> back) {
  CompareResult result;
  result.deviation = std::move(deviation);
  const std::span<const float> a = result.deviation;
  double sum = 0.0, sum2 = 0.0;
  for (const float d : result.deviation) {
    sum += d;
    sum2 += double(d) * d;
    result.max = std::max(result.max, std::abs(double(d)));
  }
  result.mean = a.empty() ? 0.0 : sum / static_cast<double>(a.size());
  result.rms = a.empty() ? 0.0 : std::sqrt(sum2 / static_cast<double>(a.size()));
  result.hausdorff_ab = result.max;
  for (const float d : back) result.hausdorff_ba = std::max(result.hausdorff_ba, std::abs(double(d)));
  result.hausdorff = std::max(result.hausdorff_ab, result.hausdorff_ba);
  return result;
}

}  // namespace scanfit
