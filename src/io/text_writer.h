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

//! Appends one line per vertex: `x y z`, or `x y z nx ny nz` when the shape has normals (the vertex
//! records of OFF and XYZ alike).
inline void append_vertex_lines(std::string& out, const Shape& shape) {
  for (std::size_t v = 0; v < shape.size(); ++v) {
    const Eigen::Vector3f& p = shape.positions[v];
    if (shape.has_normals()) {
      const Eigen::Vector3f& q = shape.normals[v];
      append_line(out, "", p.x(), p.y(), p.z(), q.x(), q.y(), q.z());
    } else {
      append_line(out, "", p.x(), p.y(), p.z());
    }
  }
}

}  // namespace scanfit::io
