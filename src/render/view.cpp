#include "scanfit/render/view.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <string>

#include "scanfit/core/errors.h"

namespace scanfit {

Eigen::Vector3d view_direction(std::string_view text) {
  struct Preset {
    std::string_view name;
    Eigen::Vector3d eye;
  };
  static const Preset presets[] = {{"iso", {1, -1, 1}},   {"top", {0, 0, 1}},   {"bottom", {0, 0, -1}},
                                   {"front", {0, -1, 0}}, {"back", {0, 1, 0}},  {"left", {-1, 0, 0}},
                                   {"right", {1, 0, 0}}};
  for (const Preset& preset : presets)
    if (text == preset.name) return preset.eye.normalized();
  Eigen::Vector3d eye;
  std::string_view rest = text;
  for (int c = 0; c < 3; ++c) {
    const std::size_t comma = rest.find(',');
    const std::string_view part = rest.substr(0, comma);
    const auto [end, error] = std::from_chars(part.data(), part.data() + part.size(), eye[c]);
    if (part.empty() || error != std::errc() || end != part.data() + part.size() || (c < 2) == (comma == rest.npos))
      throw InputError("view '" + std::string(text) +
                       "': give iso, top, bottom, front, back, left, right or a direction x,y,z");
    if (comma != rest.npos) rest.remove_prefix(comma + 1);
  }
  if (!eye.allFinite() || eye.norm() < 1e-12) throw InputError("view '" + std::string(text) + "': zero direction");
  return eye.normalized();
}

Camera fit_camera(std::span<const Eigen::Vector3f> positions, const Eigen::Vector3d& eye, int width, int height,
                  double margin) {
  if (!(eye.norm() > 1e-12)) throw InputError("camera: zero view direction");
  if (width < 8) throw InputError::parameter("camera", "width", ">= 8 pixels", width);
  if (height < 8) throw InputError::parameter("camera", "height", ">= 8 pixels", height);
  Camera camera;
  camera.eye = eye.normalized();
  const Eigen::Vector3d world_up = std::abs(camera.eye.z()) > 0.999 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
  camera.right = world_up.cross(camera.eye).normalized();
  camera.up = camera.eye.cross(camera.right);
  camera.width = width;
  camera.height = height;

  // Fit the projected extent of the points themselves (tighter than the box's corners).
  Eigen::Vector3d low = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d high = -low;
  for (const Eigen::Vector3f& point : positions) {
    const Eigen::Vector3d p = point.cast<double>();
    const Eigen::Vector3d q(p.dot(camera.right), p.dot(camera.up), p.dot(camera.eye));
    low = low.cwiseMin(q);
    high = high.cwiseMax(q);
  }
  if (positions.empty()) low = high = Eigen::Vector3d::Zero();
  const Eigen::Vector3d mid = 0.5 * (low + high);
  camera.center = mid.x() * camera.right + mid.y() * camera.up + mid.z() * camera.eye;
  const double free = 1.0 - 2.0 * margin;
  const double sx = (high.x() - low.x()) > 0 ? free * width / (high.x() - low.x()) : 0.0;
  const double sy = (high.y() - low.y()) > 0 ? free * height / (high.y() - low.y()) : 0.0;
  camera.scale = sx > 0 && sy > 0 ? std::min(sx, sy) : std::max({sx, sy, 1.0});
  // Depth range with room for splats standing out of the points' range.
  const double pad = 0.05 * std::max((high - low).norm(), 1e-9);
  camera.near_depth = high.z() - mid.z() + pad;
  camera.far_depth = low.z() - mid.z() - pad;
  return camera;
}

}  // namespace scanfit
