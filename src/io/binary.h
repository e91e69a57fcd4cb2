#pragma once
//! \file
//! \brief Private: loading and storing scalars of either byte order from unaligned buffers, and
//! the scalar types of binary files as seen by the readers.

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "scanfit/geometry/attribute.h"

namespace scanfit::io {

//! True when data stored in `file_order` must be byte-reversed on this machine.
inline bool needs_swap(std::endian file_order) { return file_order != std::endian::native; }

//! Copies `size` bytes, reversing them when `swap` is set.
inline void copy_scalar(const char* from, std::byte* to, std::size_t size, bool swap) {
  std::memcpy(to, from, size);
  if (swap) std::reverse(to, to + size);
}

template <class T>
T load(const char* from, bool swap) {
  T value;
  copy_scalar(from, reinterpret_cast<std::byte*>(&value), sizeof(T), swap);
  return value;
}

template <class T>
void store(char* to, T value, bool swap) {
  copy_scalar(reinterpret_cast<const char*>(&value), reinterpret_cast<std::byte*>(to), sizeof(T), swap);
}

//! Calls fn(T{}) with T the C++ type of `type`.
template <class Fn>
decltype(auto) visit_scalar(ScalarType type, Fn&& fn) {
  switch (type) {
    case ScalarType::Int8: return fn(std::int8_t{});
    case ScalarType::UInt8: return fn(std::uint8_t{});
    case ScalarType::Int16: return fn(std::int16_t{});
    case ScalarType::UInt16: return fn(std::uint16_t{});
    case ScalarType::Int32: return fn(std::int32_t{});
    case ScalarType::UInt32: return fn(std::uint32_t{});
    case ScalarType::Float32: return fn(float{});
    case ScalarType::Float64: break;
  }
  return fn(double{});
}

//! One value of `type` at `from`, converted to double (exact for every type but 64-bit ints,
//! which the PLY and PCD readers do not accept).
inline double load_as_double(const char* from, ScalarType type, bool swap) {
  return visit_scalar(type, [&](auto zero) { return static_cast<double>(load<decltype(zero)>(from, swap)); });
}

//! `count` values of `type`, `stride` bytes apart at `from`, converted to To (float, or double for
//! coordinates kept at the file's precision) and stored `to_stride` values apart at `to`. The
//! switch is outside the loop: this is the hot path of binary readers.
template <class To>
void load_floats(const char* from, std::size_t stride, std::size_t count, ScalarType type, bool swap, To* to,
                 std::size_t to_stride) {
  visit_scalar(type, [&](auto zero) {
    using T = decltype(zero);
    for (std::size_t i = 0; i < count; ++i) to[i * to_stride] = static_cast<To>(load<T>(from + i * stride, swap));
  });
}

template <std::size_t N>
void load_column_n(const char* from, std::size_t stride, std::size_t count, bool swap, std::byte* to) {
  for (std::size_t i = 0; i < count; ++i) {
    std::memcpy(to + i * N, from + i * stride, N);
    if (swap) std::reverse(to + i * N, to + (i + 1) * N);
  }
}

//! `count` raw values of `size` (1, 2, 4 or 8) bytes, `stride` bytes apart at `from`, packed at
//! `to`. The size is a template constant in the loop so that memcpy compiles to one move.
inline void load_column(const char* from, std::size_t stride, std::size_t count, std::size_t size, bool swap,
                        std::byte* to) {
  if (count == 0) return;  // `to` may be the null data() of an empty vector
  if (!swap && stride == size) {
    std::memcpy(to, from, count * size);
    return;
  }
  switch (size) {
    case 1: return load_column_n<1>(from, stride, count, swap, to);
    case 2: return load_column_n<2>(from, stride, count, swap, to);
    case 4: return load_column_n<4>(from, stride, count, swap, to);
    default: return load_column_n<8>(from, stride, count, swap, to);
  }
}

}  // namespace scanfit::io
