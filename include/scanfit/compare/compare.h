#pragma once
//! \file
//! \brief `scanfit compare`: signed deviation of one scan or mesh from another, and Hausdorff
//! distances both ways.

#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "scanfit/geometry/shape.h"

namespace scanfit {

class ScanContext;

struct CompareParams {
  std::size_t cloud_k = 12;  //!< neighbours of the local plane fit when the reference is a cloud, 3 or more
};

//! \brief Signed distance to one reference shape, set up once and queried many times (thread-safe).
//! A mesh: the exact distance to its triangles through an AabbTree, signed by the reference normal
//! interpolated at the closest point. A cloud: the distance to the least-squares plane of the
//! k nearest reference points (kd-tree), signed by their normals; accurate for points over the
//! cloud within a few spacings of it. Normals are the reference's own, else estimated
//! (angle-weighted on a mesh, PCA on a cloud). Positive on the side the normals point to.
class ReferenceSurface {
 public:
  //! \throw InputError for an empty reference or cloud_k < 3.
  explicit ReferenceSurface(const Shape& reference, const CompareParams& params = {});
  //! \brief The context's scan as it is now, with `normals`, on the context's kd-tree (a cloud; a
  //! mesh builds its triangles' tree). The context must outlive it and keep its points meanwhile.
  ReferenceSurface(ScanContext& context, std::span<const Eigen::Vector3f> normals, const CompareParams& params = {});
  ~ReferenceSurface();
  ReferenceSurface(ReferenceSurface&&) noexcept;
  ReferenceSurface& operator=(ReferenceSurface&&) noexcept;

  double signed_distance(const Eigen::Vector3d& p) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct CompareResult {
  std::vector<float> deviation;  //!< signed distance of every vertex of A to B, A's order, model units
  double rms = 0.0;              //!< RMS of deviation
  double mean = 0.0;             //!< mean signed deviation
  double max = 0.0;              //!< max |deviation| (the directed Hausdorff distance A -> B)
  double hausdorff_ab = 0.0;     //!< max over A's vertices of the distance to B
  double hausdorff_ba = 0.0;     //!< max over B's vertices of the distance to A
  double hausdorff = 0.0;        //!< max of both: the symmetric Hausdorff distance (at the vertices)
};

//! \brief Deviation of `a` (measured) from `b` (reference) at a's vertices, and the Hausdorff
//! distance both ways (b's vertices against a as well). Parallel over vertices; every vertex
//! writes its own slot and the sums run in index order, so results do not depend on the thread
//! count. O((n_a + n_b) log n).
//! \throw InputError when either shape is empty.
CompareResult compare(const Shape& a, const Shape& b, const CompareParams& params = {});

//! \brief Signed distances of `from` to `to`, in parallel, `from`'s order.
std::vector<float> signed_distances(std::span<const Eigen::Vector3f> from, const ReferenceSurface& to);
//! \brief The figures of compare() from the distances of A's vertices to B (`deviation`) and of
//! B's vertices to A (`back`).
CompareResult compare_distances(std::vector<float> deviation, std::span<const float> back);

}  // namespace scanfit
