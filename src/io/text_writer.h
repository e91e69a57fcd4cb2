#pragma once
//! \file
//! \brief Private: appending numbers to a text buffer with std::to_chars. Floating point uses the
//! shortest representation that reads back to the same bits, so ascii round trips are exact.

#include <charconv>
#include <string>
#include <string_view>
#include <type_traits>

#include "scanfit/geometry/shape.h"

namespace scanfit::io {

template <class T>
void append_number(std::string& out, T value) {
  char buffer[64];  // the longest shortest-form double is 24 characters
  // 8-bit integers go through int so that they print as numbers, never as characters.
  using Printed = std::conditional_t<std::is_integral_v<T> && sizeof(T) < sizeof(int), int, T>;
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), static_cast<Printed>(value));
  out.append(buffer, result.ptr);
}

//! Appends the values separated by single spaces, then a newline.
template <class... T>
void append_line(std::string& out, std::string_view prefix, T... values) {
  out += prefix;
  bool first = prefix.empty();
  ((out += first ? "" : " ", append_number(out, values), first = false), ...);
  out += '\n';
}

//! Appends vertex `v`'s `x y z` in the input's frame (Shape::coordinate()), as double when the
//! shape's coordinates are, else as float, separated by single spaces.
inline void append_coordinates(std::string& out, const Shape& shape, std::size_t v) {
  const Eigen::Vector3d p = shape.coordinate(v);
  for (int a = 0; a < 3; ++a) {
    if (a > 0) out += ' ';
    if (shape.double_coordinates)
      append_number(out, p[a]);
    else
      append_number(out, static_cast<float>(p[a]));
  }
}

//! Appends one line per vertex: `x y z`, or `x y z nx ny nz` when the shape has normals (the vertex
//! records of OFF and XYZ alike).
inline void append_vertex_lines(std::string& out, const Shape& shape) {
  for (std::size_t v = 0; v < shape.size(); ++v) {
    append_coordinates(out, shape, v);
    if (shape.has_normals()) {
      const Eigen::Vector3f& q = shape.normals[v];
      out += ' ';
      append_line(out, "", q.x(), q.y(), q.z());
    } else {
      out += '\n';
    }
  }
}

}  // namespace scanfit::io
