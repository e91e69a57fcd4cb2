#include "render/defaults.h"

#include "scanfit/neighbors/kdtree.h"
#include "scanfit/neighbors/normals.h"
#include "scanfit/neighbors/spacing.h"

namespace scanfit::render_detail {

const Shape& with_normals(const Shape& input, Shape& copy) {
  if (input.has_normals()) return input;
  copy.positions = input.positions;
  copy.triangles = input.triangles;
  if (input.is_mesh()) {
    copy.normals = angle_weighted_normals(input.positions, input.triangles);
  } else {
    const KdTree tree(input.positions);
    copy.normals = pca_normals(input.positions, tree);
  }
  return copy;
}

LineLights resolved_lights(const Shape& shape, LineLights lights) {
  if (lights.direction.norm() > 0) return lights;
  const Eigen::Vector3d extent = bounding_box(shape.positions).extent();
  Eigen::Index axis = 0;
  extent.maxCoeff(&axis);
  lights.direction = Eigen::Vector3d::Unit(axis);
  return lights;
}

double splat_radius(const Shape& shape, double radius, double spacing) {
  if (radius > 0) return radius;
  return 0.9 * (spacing > 0 ? spacing : mean_spacing(shape));
}

}  // namespace scanfit::render_detail
