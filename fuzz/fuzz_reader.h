#pragma once
// The body shared by every fuzz target: read the bytes as one format, accept InputError, and abort
// when a successful read breaks a Shape invariant (which a crash-only harness would miss).

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "scanfit/core/errors.h"
#include "scanfit/io/read.h"

namespace scanfit::fuzz {

inline void check_invariants(const Shape& shape) {
  const std::size_t n = shape.size();
  if (!shape.normals.empty() && shape.normals.size() != n) std::abort();
  for (const Attribute& attribute : shape.attributes)
    if (attribute.size() != n) std::abort();
  for (const Triangle& t : shape.triangles)
    if (t[0] >= n || t[1] >= n || t[2] >= n || t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) std::abort();
  for (const auto& p : shape.positions)
    if (!p.allFinite()) std::abort();
}

inline int read_as(const std::uint8_t* data, std::size_t size, Format format) {
  try {
    const ReadResult result =
        read_shape(std::span<const char>(reinterpret_cast<const char*>(data), size), format, "fuzz");
    check_invariants(result.shape);
  } catch (const InputError&) {
    // Bad input is expected; anything else escapes and is a finding.
  }
  return 0;
}

}  // namespace scanfit::fuzz
