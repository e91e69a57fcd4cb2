#pragma once
// Poses of a part for the tests that ask whether a result depends on how the part lies: a scale
// and a turn (rotations only, so a mesh keeps its orientation), applied as scale * (turn * p).

#include <array>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "scanfit/geometry/shape.h"

namespace scanfit::test {

struct Pose {
  std::string name;
  float scale = 1.0f;
  Eigen::Matrix3f turn = Eigen::Matrix3f::Identity();
};

inline Shape posed(Shape shape, const Pose& pose) {
  for (Eigen::Vector3f& p : shape.positions) p = pose.scale * (pose.turn * p);
  for (Eigen::Vector3f& n : shape.normals) n = pose.turn * n;
  return shape;
}

// Three poses: axes permuted at x5.24; turned off the axes at x5.24; turned otherwise at x0.01.
inline std::vector<Pose> three_poses() {
  const Eigen::Matrix3f permute = (Eigen::Matrix3f() << 0, 0, 1, 1, 0, 0, 0, 1, 0).finished();
  const Eigen::Matrix3f turned =
      (Eigen::AngleAxisf(0.7f, Eigen::Vector3f::UnitZ()) * Eigen::AngleAxisf(0.4f, Eigen::Vector3f::UnitX()))
          .toRotationMatrix() *
      permute;
  const Eigen::Matrix3f turned_otherwise =
      (Eigen::AngleAxisf(1.9f, Eigen::Vector3f::UnitY()) * Eigen::AngleAxisf(-0.6f, Eigen::Vector3f::UnitZ()))
          .toRotationMatrix();
  return {{"x5.24, axes permuted", 5.24f, permute},
          {"x5.24, turned", 5.24f, turned},
          {"x0.01, turned", 0.01f, turned_otherwise}};
}

// The 24 rotations that map the axes onto the axes (every permutation, signs with determinant +1),
// at x1 and x5.24 in turn.
inline std::vector<Pose> axis_poses() {
  constexpr std::array<std::array<int, 3>, 6> permutations{
      {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {1, 0, 2}, {0, 2, 1}, {2, 1, 0}}};
  const std::array<Eigen::Vector3f, 4> signs{Eigen::Vector3f(1, 1, 1), Eigen::Vector3f(-1, -1, 1),
                                             Eigen::Vector3f(-1, 1, -1), Eigen::Vector3f(1, -1, -1)};
  std::vector<Pose> poses;
  for (std::size_t s = 0; s < signs.size(); ++s)
    for (std::size_t p = 0; p < permutations.size(); ++p) {
      Eigen::Matrix3f turn = Eigen::Matrix3f::Zero();
      for (int row = 0; row < 3; ++row) turn(row, permutations[p][row]) = signs[s][row];
      if (turn.determinant() < 0.0f) turn.row(0) *= -1.0f;
      const std::size_t index = poses.size();
      poses.push_back({"axes " + std::to_string(index), index % 2 ? 5.24f : 1.0f, turn});
    }
  return poses;
}

}  // namespace scanfit::test
