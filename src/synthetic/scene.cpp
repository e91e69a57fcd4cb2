// scene: a multi-part scan, as a fixture table holds it: the panel (labels 0-3) and three machined
// blocks (primitives, labels 4-13, 14-23 and 24-33) standing in a row beside the panel's upper
// edge, each turned about z by its own angle, so that the scan has separate parts, 90-degree edges
// at several orientations and surfaces of every kind. The points are spread by area over all parts
// (default 400,000); mm.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Geometry>

#include "scanfit/geometry/property_names.h"
#include "synthetic/kinds.h"
#include "synthetic/panel.h"
#include "synthetic/sampling.h"

namespace scanfit::synthetic {
namespace {

constexpr int k_blocks = 3;
constexpr std::int32_t k_block_labels = 10;

void place(Shape& shape, const Eigen::Isometry3d& pose) {
  for (auto& p : shape.positions) p = (pose * p.cast<double>()).cast<float>();
  for (auto& n : shape.normals) n = (pose.linear() * n.cast<double>()).cast<float>();
}

}  // namespace

GenerateResult generate_scene(const GenerateParams& params) {
  const double panel_area = 2.0 * panel::k_half_length * (panel::k_s_max - panel::k_s_min);
  const double block_area = primitives_area();
  const auto total = static_cast<double>(points_or(params, 400000));
  GenerateParams part = params;
  part.shuffle = false;
  // At least a point a part: 0 would ask a part for its own default count.
  const auto share = [&](double area) {
    return std::max<std::size_t>(
        1, static_cast<std::size_t>(std::llround(total * area / (panel_area + k_blocks * block_area))));
  };
  part.points = share(panel_area);
  GenerateResult scene = generate_panel(part);
  const BoundingBox box = bounding_box(scene.truth.positions);
  for (int k = 0; k < k_blocks; ++k) {
    part.points = share(block_area);
    part.seed = params.seed + 1 + static_cast<std::uint64_t>(k);
    GenerateResult block = generate_primitives(part);
    // 150 mm from the panel's edge: more than a block's half diagonal (72 mm) at any angle.
    const Eigen::Isometry3d pose =
        Eigen::Translation3d(300.0 * (k - 1), box.max.y() + 150.0, box.min.z()) *
        Eigen::AngleAxisd((10.0 + 35.0 * k) * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ());
    place(block.scan, pose);
    place(block.truth, pose);
    const std::int32_t offset = 4 + k_block_labels * k;
    append_shape(scene.scan, block.scan, offset);
    append_shape(scene.truth, block.truth, offset);
    for (const std::string& name : block.surface_names)
      scene.surface_names.push_back("block " + std::to_string(k + 1) + ": " + name);
  }
  return scene;
}

}  // namespace scanfit::synthetic
