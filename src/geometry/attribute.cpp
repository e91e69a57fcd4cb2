#include "scanfit/geometry/attribute.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "core/huge_pages.h"
#include "scanfit/core/parallel.h"

namespace scanfit {
namespace {

// Columns of a million points: huge pages spare most of their first-touch page faults.
Attribute::Storage make_storage(ScalarType type, std::size_t size) {
  switch (type) {
    case ScalarType::Int8: return detail::huge_page_vector<std::int8_t>(size, 0);
    case ScalarType::UInt8: return detail::huge_page_vector<std::uint8_t>(size, 0);
    case ScalarType::Int16: return detail::huge_page_vector<std::int16_t>(size, 0);
    case ScalarType::UInt16: return detail::huge_page_vector<std::uint16_t>(size, 0);
    case ScalarType::Int32: return detail::huge_page_vector<std::int32_t>(size, 0);
    case ScalarType::UInt32: return detail::huge_page_vector<std::uint32_t>(size, 0);
    case ScalarType::Float32: return detail::huge_page_vector<float>(size, 0);
    case ScalarType::Float64: return detail::huge_page_vector<double>(size, 0);
  }
  assert(false && "make_storage: a ScalarType outside the enum");
  return {};
}

template <class T>
T convert(double v) {
  if constexpr (std::is_floating_point_v<T>) {
    return static_cast<T>(v);
  } else {
    if (std::isnan(v)) return T{0};
    const double lo = static_cast<double>(std::numeric_limits<T>::lowest());
    const double hi = static_cast<double>(std::numeric_limits<T>::max());
    return static_cast<T>(std::clamp(std::round(v), lo, hi));
  }
}

}  // namespace

std::size_t scalar_size(ScalarType type) {
  switch (type) {
    case ScalarType::Int8:
    case ScalarType::UInt8: return 1;
    case ScalarType::Int16:
    case ScalarType::UInt16: return 2;
    case ScalarType::Int32:
    case ScalarType::UInt32:
    case ScalarType::Float32: return 4;
    case ScalarType::Float64: return 8;
  }
  return 0;
}

std::string_view scalar_name(ScalarType type) {
  switch (type) {
    case ScalarType::Int8: return "char";
    case ScalarType::UInt8: return "uchar";
    case ScalarType::Int16: return "short";
    case ScalarType::UInt16: return "ushort";
    case ScalarType::Int32: return "int";
    case ScalarType::UInt32: return "uint";
    case ScalarType::Float32: return "float";
    case ScalarType::Float64: return "double";
  }
  return "?";
}

Attribute::Attribute(std::string name, ScalarType type, std::size_t size)
    : name_(std::move(name)), values_(make_storage(type, size)) {}

std::size_t Attribute::size() const {
  return std::visit([](const auto& v) { return v.size(); }, values_);
}

double Attribute::get(std::size_t i) const {
  return std::visit([i](const auto& v) { return static_cast<double>(v[i]); }, values_);
}

void Attribute::set(std::size_t i, double value) {
  std::visit([&](auto& v) { v[i] = convert<typename std::decay_t<decltype(v)>::value_type>(value); }, values_);
}

void Attribute::resize(std::size_t size) {
  std::visit([size](auto& v) { v.resize(size); }, values_);
}

void Attribute::gather(std::span<const std::uint32_t> kept) {
  std::visit(
      [&](auto& v) {
        std::decay_t<decltype(v)> out(kept.size());
        parallel_for(kept.size(), [&](std::size_t i) { out[i] = v[kept[i]]; });
        v = std::move(out);
      },
      values_);
}

const std::byte* Attribute::bytes(std::size_t i) const {
  return std::visit([i](const auto& v) { return reinterpret_cast<const std::byte*>(v.data() + i); }, values_);
}

std::byte* Attribute::bytes(std::size_t i) {
  return std::visit([i](auto& v) { return reinterpret_cast<std::byte*>(v.data() + i); }, values_);
}

Attribute& AttributeSet::add(std::string_view name, ScalarType type, std::size_t size) {
  if (Attribute* existing = find(name)) {
    if (existing->type() != type) *existing = Attribute(std::string(name), type, size);
    existing->resize(size);
    return *existing;
  }
  return columns_.emplace_back(std::string(name), type, size);
}

Attribute* AttributeSet::find(std::string_view name) {
  auto it = std::find_if(columns_.begin(), columns_.end(), [&](const Attribute& a) { return a.name() == name; });
  return it == columns_.end() ? nullptr : &*it;
}

const Attribute* AttributeSet::find(std::string_view name) const {
  return const_cast<AttributeSet*>(this)->find(name);
}

void AttributeSet::remove(std::string_view name) {
  std::erase_if(columns_, [&](const Attribute& a) { return a.name() == name; });
}

void AttributeSet::resize(std::size_t size) {
  for (Attribute& a : columns_) a.resize(size);
}

void AttributeSet::gather(std::span<const std::uint32_t> kept) {
  for (Attribute& a : columns_) a.gather(kept);
}

}  // namespace scanfit
