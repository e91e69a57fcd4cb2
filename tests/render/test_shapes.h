#pragma once
// Analytic meshes for the render and compare tests: vertices exactly on the surface, exact normals.

#include <cmath>
#include <map>
#include <utility>

#include "scanfit/geometry/shape.h"

namespace scanfit::test {

//! Square [0, size]^2 in the plane z = 0, n x n quads, normals +z.
inline Shape grid_plane(int n, double size) {
  Shape shape;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      shape.positions.emplace_back(float(size * i / n), float(size * j / n), 0.0f);
      shape.normals.emplace_back(0.0f, 0.0f, 1.0f);
    }
  auto id = [n](int i, int j) { return static_cast<std::uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      shape.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      shape.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return shape;
}

//! Cylinder of `radius` along x from 0 to `length`: `around` x `along` quads, outward normals.
inline Shape cylinder_mesh(double radius, double length, int around, int along) {
  Shape shape;
  for (int j = 0; j <= along; ++j)
    for (int i = 0; i < around; ++i) {
      const double angle = 2.0 * M_PI * i / around;
      shape.positions.emplace_back(float(length * j / along), float(radius * std::cos(angle)),
                                   float(radius * std::sin(angle)));
      shape.normals.emplace_back(0.0f, float(std::cos(angle)), float(std::sin(angle)));
    }
  auto id = [around](int i, int j) { return static_cast<std::uint32_t>(j * around + (i % around)); };
  for (int j = 0; j < along; ++j)
    for (int i = 0; i < around; ++i) {
      shape.triangles.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
      shape.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
    }
  return shape;
}

//! Icosphere of `radius` about the origin: an icosahedron split `levels` times, vertices pushed
//! onto the sphere; outward normals. 10 * 4^levels + 2 vertices.
inline Shape icosphere(double radius, int levels) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                    {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p.normalize();
  std::vector<Triangle> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                             {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                             {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> middle;
    auto mid = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::minmax(a, b);
      const auto found = middle.find(key);
      if (found != middle.end()) return found->second;
      v.push_back((v[a] + v[b]).normalized());
      return middle[key] = static_cast<std::uint32_t>(v.size() - 1);
    };
    std::vector<Triangle> next;
    for (const Triangle& tri : f) {
      const std::uint32_t ab = mid(tri[0], tri[1]), bc = mid(tri[1], tri[2]), ca = mid(tri[2], tri[0]);
      next.push_back({tri[0], ab, ca});
      next.push_back({tri[1], bc, ab});
      next.push_back({tri[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    f = std::move(next);
  }
  Shape shape;
  for (const auto& p : v) {
    shape.positions.push_back((radius * p).cast<float>());
    shape.normals.push_back(p.cast<float>());
  }
  shape.triangles = std::move(f);
  return shape;
}

}  // namespace scanfit::test
