// PCD reader (Point Cloud Library format v0.5-0.7): DATA ascii, binary and binary_compressed.
//
// Fields x y z give positions, normal_x normal_y normal_z normals (when all three are present),
// rgb or rgba (4 bytes, packed 0xAARRGGBB, stored as float or uint) red green blue uchar
// attributes, "_" is padding and skipped; every other field becomes an attribute of its type. A
// field with COUNT k > 1 becomes k attributes name_0 ... name_{k-1} when k <= 64 and is skipped with a
// warning when larger (feature histograms). Points whose x, y or z is not finite (organised clouds
// mark missing cells with NaN) are dropped and counted in ReadInfo::nonfinite_points. Double x, y or
// z (TYPE F SIZE 8) and ascii coordinates are read as double and placed like the PLY reader's
// (coordinates.h): a georeferenced cloud keeps its precision.

#include <algorithm>
#include <bit>
#include <cmath>
#include <optional>
#include <string>

#include "io/binary.h"
#include "io/coordinates.h"
#include "io/lzf.h"
#include "io/readers.h"
#include "io/text_reader.h"
#include "scanfit/core/errors.h"
#include "scanfit/geometry/property_names.h"

namespace scanfit::io {
namespace {

constexpr std::size_t k_max_expanded_count = 64;  // more elements per field: a descriptor, not per-point data
constexpr std::size_t k_max_fields = 4096;        // keeps header handling linear-ish on hostile input

struct PcdField {
  std::string name;
  ScalarType type = ScalarType::Float32;
  std::size_t count = 1;
};

struct PcdHeader {
  std::vector<PcdField> fields;
  std::uint64_t points = 0;
  std::string data;
  std::size_t body_offset = 0;
  std::uint64_t body_line = 0;
};

ScalarType field_type(char kind, std::uint64_t size, const std::string& name, std::uint64_t line) {
  if (kind == 'F' && size == 4) return ScalarType::Float32;
  if (kind == 'F' && size == 8) return ScalarType::Float64;
  if (kind == 'I' && size == 1) return ScalarType::Int8;
  if (kind == 'I' && size == 2) return ScalarType::Int16;
  if (kind == 'I' && size == 4) return ScalarType::Int32;
  if (kind == 'U' && size == 1) return ScalarType::UInt8;
  if (kind == 'U' && size == 2) return ScalarType::UInt16;
  if (kind == 'U' && size == 4) return ScalarType::UInt32;
  throw InputError::at_line(name, line, "unsupported field type " + std::string(1, kind) + std::to_string(size));
}

PcdHeader parse_header(std::span<const char> bytes, const std::string& name) {
  TextReader reader(bytes);
  PcdHeader header;
  std::vector<std::string_view> fields;
  std::vector<std::uint64_t> sizes;
  std::vector<char> kinds;
  std::vector<std::uint64_t> counts;
  std::optional<std::uint64_t> width, height, points;
  std::uint64_t fields_line = 0;
  std::string_view line;
  while (header.data.empty()) {
    if (!reader.next_line(line)) throw InputError::at_line(name, reader.line(), "header ends early (no DATA line)");
    const std::uint64_t n = reader.line();
    split_fields(strip_comment(line), fields);
    if (fields.empty()) continue;
    const std::string_view key = fields[0];
    const std::span<const std::string_view> values(fields.data() + 1, fields.size() - 1);
    const auto numbers = [&](std::vector<std::uint64_t>& out) {
      out.clear();
      for (const std::string_view v : values) out.push_back(number_at<std::uint64_t>(v, name, n, "a number"));
    };
    const auto one_number = [&]() {
      if (values.size() != 1) throw InputError::at_line(name, n, "expected one number after " + std::string(key));
      return number_at<std::uint64_t>(values[0], name, n, "a number");
    };
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (values.size() > k_max_fields) throw InputError::at_line(name, n, "too many fields");
    if (key == "FIELDS" || key == "COLUMNS") {
      header.fields.clear();
      for (const std::string_view v : values) header.fields.push_back({std::string(v), ScalarType::Float32, 1});
      fields_line = n;
    } else if (key == "SIZE") {
      numbers(sizes);
    } else if (key == "TYPE") {
      kinds.clear();
      for (const std::string_view v : values) {
        if (v.size() != 1) throw InputError::at_line(name, n, "expected a type letter F, I or U, got " + quote_token(v));
        kinds.push_back(v[0]);
      }
    } else if (key == "COUNT") {
      numbers(counts);
    } else if (key == "WIDTH") {
      width = one_number();
    } else if (key == "HEIGHT") {
      height = one_number();
    } else if (key == "POINTS") {
      points = one_number();
    } else if (key == "DATA") {
      if (values.size() != 1) throw InputError::at_line(name, n, "expected 'DATA ascii|binary|binary_compressed'");
      header.data = values[0];
      if (header.data != "ascii" && header.data != "binary" && header.data != "binary_compressed")
        throw InputError::at_line(name, n, "unsupported DATA encoding " + quote_token(values[0]));
    } else {
      throw InputError::at_line(name, n, "unknown header keyword " + quote_token(key));
    }
  }
  const std::uint64_t data_line = reader.line();
  if (header.fields.empty()) throw InputError::at_line(name, data_line, "header has no FIELDS");
  const std::size_t f = header.fields.size();
  if (sizes.size() != f || kinds.size() != f || (!counts.empty() && counts.size() != f))
    throw InputError::at_line(name, fields_line, "FIELDS, SIZE, TYPE and COUNT list different numbers of fields");
  constexpr std::uint64_t k_max_values = 1 << 20;  // per point; bounds the slot table of plan_slots
  std::uint64_t values = 0;
  for (std::size_t i = 0; i < f; ++i) {
    header.fields[i].type = field_type(kinds[i], sizes[i], name, fields_line);
    if (!counts.empty()) {
      if (counts[i] == 0 || counts[i] > k_max_values) throw InputError::at_line(name, fields_line, "bad COUNT for field " + header.fields[i].name);
      header.fields[i].count = counts[i];
    }
    values += header.fields[i].count;
  }
  if (values > k_max_values) throw InputError::at_line(name, fields_line, "too many values per point");
  if (!width) throw InputError::at_line(name, data_line, "header has no WIDTH");
  const std::uint64_t h = height.value_or(1);
  if (h != 0 && *width > k_max_vertices / h) throw InputError::at_line(name, data_line, "WIDTH x HEIGHT too large");
  header.points = points.value_or(*width * h);
  if (header.points != *width * h)
    throw InputError::at_line(name, data_line, "POINTS " + std::to_string(header.points) + " differs from WIDTH x HEIGHT");
  header.body_offset = static_cast<std::size_t>(reader.position() - bytes.data());
  header.body_line = data_line + 1;
  return header;
}

// Where one element (field, k) of a point goes.
struct Slot {
  //! Coordinate: a position read as double into input_coordinates (double fields or ascii data)
  enum class Target { Skip, Position, Coordinate, Normal, Colour, Attribute } target = Target::Skip;
  ScalarType type = ScalarType::Float32;
  int axis = 0;
  Attribute* attribute = nullptr;
  std::size_t base = 0;    //!< binary: byte offset of point 0
  std::size_t stride = 0;  //!< binary: bytes between points
};

CoordinateStorage storage_of(const PcdHeader& header) {
  const bool double_axis = std::any_of(header.fields.begin(), header.fields.end(), [](const PcdField& f) {
    return f.count == 1 && f.type == ScalarType::Float64 && is_position_axis(f.name);
  });
  return coordinate_storage(double_axis, header.data == "ascii");
}

std::vector<Slot> plan_slots(const PcdHeader& header, CoordinateStorage storage, Shape& shape, ReadInfo& info,
                             const std::string& name) {
  const auto has = [&](std::string_view field) {
    for (const PcdField& f : header.fields)
      if (f.name == field && f.count == 1) return true;
    return false;
  };
  if (!has(prop::k_x) || !has(prop::k_y) || !has(prop::k_z)) throw InputError::at(name, "header", "FIELDS need x, y and z");
  const bool normals = has("normal_x") && has("normal_y") && has("normal_z");
  const std::size_t n = header.points;
  const bool double_positions = storage != CoordinateStorage::Float;
  if (double_positions)
    shape.input_coordinates.resize(n);
  else
    shape.positions.resize(n);
  if (normals) shape.normals.resize(n);

  std::vector<Slot> slots;
  std::vector<std::string> attribute_names;  // of slots, to point at once every column exists
  const auto axis_of = [](std::string_view field, std::string_view a, std::string_view b, std::string_view c) {
    return field == a ? 0 : field == b ? 1 : field == c ? 2 : -1;
  };
  for (const PcdField& field : header.fields) {
    for (std::size_t k = 0; k < field.count; ++k) {
      Slot& slot = slots.emplace_back();
      slot.type = field.type;
      attribute_names.emplace_back();
      if (field.name == "_") continue;
      if (field.count > k_max_expanded_count) {
        if (k == 0) info.warnings.push_back("field '" + field.name + "' (COUNT " + std::to_string(field.count) + ") skipped");
        continue;
      }
      const int position = field.count == 1 ? axis_of(field.name, prop::k_x, prop::k_y, prop::k_z) : -1;
      const int normal = field.count == 1 && normals ? axis_of(field.name, "normal_x", "normal_y", "normal_z") : -1;
      if (position >= 0) {
        slot.target = double_positions ? Slot::Target::Coordinate : Slot::Target::Position;
        slot.axis = position;
      } else if (normal >= 0) {
        slot.target = Slot::Target::Normal;
        slot.axis = normal;
      } else if ((field.name == "rgb" || field.name == "rgba") && field.count == 1 && scalar_size(field.type) == 4 &&
                 !shape.attributes.contains(prop::k_red) && !shape.attributes.contains(prop::k_green) &&
                 !shape.attributes.contains(prop::k_blue)) {
        slot.target = Slot::Target::Colour;
        for (const std::string_view channel : {prop::k_red, prop::k_green, prop::k_blue})
          shape.attributes.add(channel, ScalarType::UInt8, n);
      } else {
        const std::string column = field.count == 1 ? field.name : field.name + "_" + std::to_string(k);
        if (shape.attributes.contains(column)) throw InputError::at(name, "header", "duplicate field '" + column + "'");
        slot.target = Slot::Target::Attribute;
        shape.attributes.add(column, field.type, n);
        attribute_names.back() = column;
      }
    }
  }
  for (std::size_t s = 0; s < slots.size(); ++s)
    if (slots[s].target == Slot::Target::Attribute) slots[s].attribute = shape.attributes.find(attribute_names[s]);
  return slots;
}

struct Colours {
  std::uint8_t* channel[3];
  explicit Colours(Shape& shape) {
    const std::string_view names[3] = {prop::k_red, prop::k_green, prop::k_blue};
    for (int c = 0; c < 3; ++c) {
      Attribute* column = shape.attributes.find(names[c]);
      // A field may itself be called red (of any type); then no rgb slot exists and none is written.
      channel[c] = column && column->type() == ScalarType::UInt8 ? column->values<std::uint8_t>().data() : nullptr;
    }
  }
  void set(std::size_t i, std::uint32_t packed) {
    channel[0][i] = static_cast<std::uint8_t>(packed >> 16);
    channel[1][i] = static_cast<std::uint8_t>(packed >> 8);
    channel[2][i] = static_cast<std::uint8_t>(packed);
  }
};

float* float_target(const Slot& slot, Shape& shape) {
  return float_axis(shape, slot.target == Slot::Target::Position, slot.axis);
}

void read_ascii(std::span<const char> body, std::uint64_t first_line, std::size_t n, const std::vector<Slot>& slots,
                Shape& shape, const std::string& name) {
  TextReader reader(body, first_line);
  Colours colours(shape);
  std::vector<std::string_view> fields;
  std::string_view line;
  for (std::size_t i = 0; i < n; ++i) {
    do {
      if (!reader.next_line(line))
        throw InputError::at_line(name, reader.line(), "unexpected end of file at point " + std::to_string(i) + " of " + std::to_string(n));
      split_fields(strip_comment(line), fields);
    } while (fields.empty());
    const std::uint64_t l = reader.line();
    if (fields.size() != slots.size())
      throw InputError::at_line(name, l, "expected " + std::to_string(slots.size()) + " values, got " + std::to_string(fields.size()));
    for (std::size_t s = 0; s < slots.size(); ++s) {
      const Slot& slot = slots[s];
      switch (slot.target) {
        case Slot::Target::Position:
        case Slot::Target::Normal:
          // NaN is how organised clouds mark missing points: accepted here, dropped afterwards.
          float_target(slot, shape)[3 * i] = number_at<float>(fields[s], name, l);
          break;
        case Slot::Target::Coordinate:
          coordinate_axis(shape, slot.axis)[3 * i] = number_at<double>(fields[s], name, l);
          break;
        case Slot::Target::Colour:
          colours.set(i, slot.type == ScalarType::Float32 ? std::bit_cast<std::uint32_t>(number_at<float>(fields[s], name, l))
                                                          : static_cast<std::uint32_t>(number_at<std::int64_t>(fields[s], name, l)));
          break;
        case Slot::Target::Attribute:
          visit_scalar(slot.type, [&](auto zero) {
            using T = decltype(zero);
            slot.attribute->values<T>()[i] = number_at<T>(fields[s], name, l);
          });
          break;
        case Slot::Target::Skip: break;
      }
    }
  }
}

// Binary and decompressed data alike: each slot is a column at (base, stride).
void read_columns(const char* data, std::size_t n, const std::vector<Slot>& slots, Shape& shape) {
  if (n == 0) return;
  const bool swap = needs_swap(std::endian::little);  // PCL writes host order, little endian in practice
  Colours colours(shape);
  for (const Slot& slot : slots) {
    const char* from = data + slot.base;
    switch (slot.target) {
      case Slot::Target::Position:
      case Slot::Target::Normal: load_floats(from, slot.stride, n, slot.type, swap, float_target(slot, shape), 3); break;
      case Slot::Target::Coordinate:
        load_floats(from, slot.stride, n, slot.type, swap, coordinate_axis(shape, slot.axis), 3);
        break;
      case Slot::Target::Colour:
        for (std::size_t i = 0; i < n; ++i) colours.set(i, load<std::uint32_t>(from + i * slot.stride, swap));
        break;
      case Slot::Target::Attribute:
        load_column(from, slot.stride, n, scalar_size(slot.type), swap, slot.attribute->bytes(0));
        break;
      case Slot::Target::Skip: break;
    }
  }
}

}  // namespace

ReadResult read_pcd(std::span<const char> bytes, const std::string& name) {
  const PcdHeader header = parse_header(bytes, name);
  ReadResult result;
  Shape& shape = result.shape;
  result.info.encoding = header.data;
  const std::span<const char> body = bytes.subspan(header.body_offset);

  std::size_t point_size = 0;
  for (const PcdField& field : header.fields) point_size += scalar_size(field.type) * field.count;
  const std::uint64_t n = header.points;
  // Checked before plan_slots allocates the columns.
  if (header.data == "ascii") {
    std::size_t values = 0;
    for (const PcdField& field : header.fields) values += field.count;
    if (n > (body.size() + 1) / (2 * values))
      throw InputError::at_line(name, header.body_line, std::to_string(n) + " points declared, more than the file can hold");
  } else if (header.data == "binary" && n > body.size() / point_size) {
    throw InputError::at_byte(name, bytes.size(), "truncated: " + std::to_string(n) + " points of " +
                                                      std::to_string(point_size) + " bytes declared");
  }

  std::vector<unsigned char> decompressed;
  if (header.data == "binary_compressed") {
    if (body.size() < 8) throw InputError::at_byte(name, bytes.size(), "truncated compressed data header");
    const auto compressed = load<std::uint32_t>(body.data(), needs_swap(std::endian::little));
    const auto uncompressed = load<std::uint32_t>(body.data() + 4, needs_swap(std::endian::little));
    const std::size_t where = header.body_offset;
    if (compressed > body.size() - 8)
      throw InputError::at_byte(name, where, "compressed size " + std::to_string(compressed) + " past the end of the file");
    if (uncompressed != n * point_size)
      throw InputError::at_byte(name, where + 4, "uncompressed size " + std::to_string(uncompressed) + " differs from " +
                                                     std::to_string(n) + " points x " + std::to_string(point_size) + " bytes");
    // A 3-byte LZF back reference yields at most 264 bytes: a larger claimed ratio is a lie, and
    // would make us allocate for it.
    constexpr std::uint64_t k_max_lzf_ratio = 88;
    if (uncompressed > k_max_lzf_ratio * compressed + 32)
      throw InputError::at_byte(name, where, "uncompressed size impossible for the compressed size");
    decompressed.resize(uncompressed);
    const auto* in = reinterpret_cast<const unsigned char*>(body.data() + 8);
    if (!lzf_decompress({in, compressed}, decompressed))
      throw InputError::at_byte(name, where + 8, "corrupt LZF compressed data");
  }

  const CoordinateStorage storage = storage_of(header);
  std::vector<Slot> slots = plan_slots(header, storage, shape, result.info, name);
  if (header.data == "ascii") {
    read_ascii(body, header.body_line, n, slots, shape, name);
  } else {
    // binary: rows of point_size bytes; binary_compressed: field after field, each n x size x count.
    const bool by_columns = header.data == "binary_compressed";
    std::size_t s = 0;
    std::size_t field_offset = 0;
    for (const PcdField& field : header.fields) {
      const std::size_t size = scalar_size(field.type);
      for (std::size_t k = 0; k < field.count; ++k, ++s) {
        slots[s].base = by_columns ? n * field_offset + k * size : field_offset + k * size;
        slots[s].stride = by_columns ? size * field.count : point_size;
      }
      field_offset += size * field.count;
    }
    read_columns(by_columns ? reinterpret_cast<const char*>(decompressed.data()) : body.data(), n, slots, shape);
  }

  std::vector<std::uint32_t> kept;
  kept.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (storage == CoordinateStorage::Float ? shape.positions[i].allFinite() : shape.input_coordinates[i].allFinite())
      kept.push_back(static_cast<std::uint32_t>(i));
  if (kept.size() != n) {
    result.info.nonfinite_points = n - kept.size();
    if (kept.empty()) result.info.empty_reason = "all " + std::to_string(n) + " points are NaN or infinite";
    shape.keep_vertices(kept);
  }
  place_coordinates(shape, storage, name);
  return result;
}

}  // namespace scanfit::io
