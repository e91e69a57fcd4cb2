#pragma once
//! \file
//! \brief A named per-vertex column of scalars, kept in the type it was read with so that a
//! read-write round trip is bit for bit.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace scanfit {

//! \brief Storage types of attribute columns (the PLY scalar types).
enum class ScalarType : std::uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

//! \brief Size in bytes of one value.
std::size_t scalar_size(ScalarType type);
//! \brief PLY spelling: char, uchar, short, ushort, int, uint, float, double.
std::string_view scalar_name(ScalarType type);

//! \brief One named column of n values of one scalar type.
class Attribute {
 public:
  using Storage = std::variant<std::vector<std::int8_t>, std::vector<std::uint8_t>, std::vector<std::int16_t>,
                               std::vector<std::uint16_t>, std::vector<std::int32_t>, std::vector<std::uint32_t>,
                               std::vector<float>, std::vector<double>>;

  Attribute(std::string name, ScalarType type, std::size_t size);

  const std::string& name() const { return name_; }
  ScalarType type() const { return static_cast<ScalarType>(values_.index()); }
  std::size_t size() const;

  //! \brief Typed view; T must be the storage type exactly (type() tells it). Another T is the
  //! caller's bug, stopped by std::bad_variant_access rather than reading the wrong bytes.
  template <class T>
  std::span<T> values() {
    return std::span<T>(std::get<std::vector<T>>(values_));
  }
  template <class T>
  std::span<const T> values() const {
    return std::span<const T>(std::get<std::vector<T>>(values_));
  }

  //! \brief The values, moved out of a column that is being dropped (it is left empty): the Python
  //! module hands them to numpy without a copy.
  Storage release() && { return std::move(values_); }

  //! \brief Value i converted to double, whatever the storage type.
  double get(std::size_t i) const;
  //! \brief Stores v converted to the storage type (rounded and clamped for integers).
  void set(std::size_t i, double v);

  void resize(std::size_t size);
  //! \brief Keeps the values at `kept` indices, in that order.
  void gather(std::span<const std::uint32_t> kept);
  //! \brief Raw bytes of value i, in host byte order.
  const std::byte* bytes(std::size_t i) const;
  std::byte* bytes(std::size_t i);

 private:
  std::string name_;
  Storage values_;
};

//! \brief Ordered set of attribute columns, all of one length, looked up by name.
class AttributeSet {
 public:
  //! \brief Adds a column (or returns the existing one of that name, retyped if the type differs).
  Attribute& add(std::string_view name, ScalarType type, std::size_t size);
  Attribute* find(std::string_view name);
  const Attribute* find(std::string_view name) const;
  bool contains(std::string_view name) const { return find(name) != nullptr; }
  void remove(std::string_view name);

  std::size_t count() const { return columns_.size(); }
  auto begin() { return columns_.begin(); }
  auto end() { return columns_.end(); }
  auto begin() const { return columns_.begin(); }
  auto end() const { return columns_.end(); }

  void resize(std::size_t size);
  void gather(std::span<const std::uint32_t> kept);

 private:
  std::vector<Attribute> columns_;
};

}  // namespace scanfit
