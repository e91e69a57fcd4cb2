#pragma once
// A flat test grid shared by the geometry and neighbourhood tests.

#include <cstdint>

#include "scanfit/geometry/shape.h"

namespace scanfit::test {

// n x n vertices at `step` in the plane z = 3, two triangles per cell when `mesh`: edges of length
// step (4 per cell, shared) and one diagonal of step * sqrt(2).
inline Shape grid(int n, float step, bool mesh) {
  Shape shape;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) shape.positions.emplace_back(float(i) * step, float(j) * step, 3.0f);
  if (mesh)
    for (int j = 0; j + 1 < n; ++j)
      for (int i = 0; i + 1 < n; ++i) {
        const auto v = static_cast<std::uint32_t>(j * n + i);
        shape.triangles.push_back({v, v + 1, v + std::uint32_t(n) + 1});
        shape.triangles.push_back({v, v + std::uint32_t(n) + 1, v + std::uint32_t(n)});
      }
  return shape;
}

}  // namespace scanfit::test
