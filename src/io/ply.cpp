// PLY reader and writer (ascii, binary little and big endian).
//
// Vertex properties x y z become positions, nx ny nz normals (when all three are present), every
// other scalar an attribute column of its exact type, so a read-write round trip is bit for bit.
// Double and ascii coordinates are read as double and placed by place_coordinates() (a far origin,
// the file's values kept where float offsets lose them), so double x y z round trip bit for bit too.
// The face element's vertex_indices (or vertex_index) list gives polygons; every other element and
// property is skipped with a warning. Binary vertices without list properties are decoded column by
// column with strided memcpy, the hot path for large scans.

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/huge_pages.h"
#include "io/binary.h"
#include "io/coordinates.h"
#include "io/faces.h"
#include "io/readers.h"
#include "io/text_reader.h"
#include "io/text_writer.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/geometry/property_names.h"

namespace scanfit::io {
namespace {

struct PlyProperty {
  std::string name;
  ScalarType type = ScalarType::Float32;  //!< the value type, or the item type of a list
  std::optional<ScalarType> count_type;   //!< set for a list property
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
  std::set<std::string, std::less<>> property_names;  //!< of `properties`, to reject a name declared twice

  bool has_lists() const {
    for (const PlyProperty& p : properties)
      if (p.count_type) return true;
    return false;
  }
  //! Bytes of the smallest binary record: every scalar, and every list's count with no items.
  std::size_t min_binary_size() const {
    std::size_t size = 0;
    for (const PlyProperty& p : properties) size += scalar_size(p.count_type.value_or(p.type));
    return size;
  }
};

enum class PlyEncoding { Ascii, BinaryLittleEndian, BinaryBigEndian };

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::Ascii;
  std::vector<PlyElement> elements;
  std::set<std::string, std::less<>> element_names;  //!< of `elements`, to reject a name declared twice
  std::size_t body_offset = 0;    //!< first byte after end_header
  std::uint64_t body_line = 0;    //!< number of the line after end_header
};

constexpr std::string_view k_face = "face";
constexpr std::string_view k_vertex = "vertex";

std::optional<ScalarType> ply_scalar_type(std::string_view word) {
  struct Spelling {
    std::string_view name;
    ScalarType type;
  };
  static constexpr std::array<Spelling, 16> k_spellings{{
      {"char", ScalarType::Int8},     {"int8", ScalarType::Int8},       {"uchar", ScalarType::UInt8},
      {"uint8", ScalarType::UInt8},   {"short", ScalarType::Int16},     {"int16", ScalarType::Int16},
      {"ushort", ScalarType::UInt16}, {"uint16", ScalarType::UInt16},   {"int", ScalarType::Int32},
      {"int32", ScalarType::Int32},   {"uint", ScalarType::UInt32},     {"uint32", ScalarType::UInt32},
      {"float", ScalarType::Float32}, {"float32", ScalarType::Float32}, {"double", ScalarType::Float64},
      {"float64", ScalarType::Float64},
  }};
  for (const Spelling& s : k_spellings)
    if (s.name == word) return s.type;
  return std::nullopt;
}

bool is_integer_type(ScalarType type) { return type != ScalarType::Float32 && type != ScalarType::Float64; }

PlyHeader parse_header(std::span<const char> bytes, const std::string& name) {
  TextReader reader(bytes);
  std::string_view line;
  if (!reader.next_line(line) || line != "ply") throw InputError::at_line(name, 1, "missing 'ply' magic line");
  PlyHeader header;
  bool has_format = false;
  std::vector<std::string_view> fields;
  const auto type_at = [&](std::string_view word) {
    const auto type = ply_scalar_type(word);
    if (!type) throw InputError::at_line(name, reader.line(), "unsupported property type " + quote_token(word));
    return *type;
  };
  while (true) {
    if (!reader.next_line(line)) throw InputError::at_line(name, reader.line(), "header ends early (no end_header)");
    split_fields(line, fields);
    if (fields.empty()) continue;
    const std::string_view keyword = fields[0];
    if (keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "end_header") break;
    if (keyword == "format") {
      if (fields.size() != 3) throw InputError::at_line(name, reader.line(), "expected 'format <encoding> 1.0'");
      if (fields[1] == "ascii") header.encoding = PlyEncoding::Ascii;
      else if (fields[1] == "binary_little_endian") header.encoding = PlyEncoding::BinaryLittleEndian;
      else if (fields[1] == "binary_big_endian") header.encoding = PlyEncoding::BinaryBigEndian;
      else throw InputError::at_line(name, reader.line(), "unknown PLY format " + quote_token(fields[1]));
      has_format = true;
    } else if (keyword == "element") {
      if (fields.size() != 3) throw InputError::at_line(name, reader.line(), "expected 'element <name> <count>'");
      // A second element of a name would leave the reader to guess which one the file means.
      if (!header.element_names.emplace(fields[1]).second)
        throw InputError::at_line(name, reader.line(), "duplicate element " + quote_token(fields[1]));
      PlyElement& element = header.elements.emplace_back();
      element.name = fields[1];
      element.count = number_at<std::uint64_t>(fields[2], name, reader.line(), "an element count");
    } else if (keyword == "property") {
      if (header.elements.empty()) throw InputError::at_line(name, reader.line(), "property before any element");
      PlyProperty property;
      if (fields.size() == 5 && fields[1] == "list") {
        property.count_type = type_at(fields[2]);
        if (!is_integer_type(*property.count_type))
          throw InputError::at_line(name, reader.line(), "list count type must be an integer type");
        property.type = type_at(fields[3]);
        property.name = fields[4];
      } else if (fields.size() == 3) {
        property.type = type_at(fields[1]);
        property.name = fields[2];
      } else {
        throw InputError::at_line(name, reader.line(), "expected 'property <type> <name>'");
      }
      PlyElement& element = header.elements.back();
      constexpr std::size_t k_max_properties = 4096;  // keeps hostile headers from costing quadratic time
      if (element.properties.size() >= k_max_properties)
        throw InputError::at_line(name, reader.line(), "too many properties");
      // A second column of a name (x twice) would have the later silently overwrite the earlier.
      if (!element.property_names.insert(property.name).second)
        throw InputError::at_line(
            name, reader.line(),
            "duplicate property " + quote_token(property.name) + " in element " + quote_token(element.name));
      element.properties.push_back(std::move(property));
    } else {
      throw InputError::at_line(name, reader.line(), "unknown header keyword " + quote_token(keyword));
    }
  }
  if (!has_format) throw InputError::at_line(name, reader.line(), "header has no format line");
  header.body_offset = static_cast<std::size_t>(reader.position() - bytes.data());
  header.body_line = reader.line() + 1;
  return header;
}

// Rejects declared counts the remaining bytes cannot hold, before anything is allocated. A binary
// record takes at least min_binary_size() bytes; an ascii value at least one digit and a separator.
void check_counts(const PlyHeader& header, std::size_t body_size, const std::string& name) {
  const bool ascii = header.encoding == PlyEncoding::Ascii;
  std::uint64_t left = ascii ? body_size + 1 : body_size;  // the last ascii value may lack its separator
  for (const PlyElement& element : header.elements) {
    const std::uint64_t record = ascii ? 2 * element.properties.size() : element.min_binary_size();
    if (record == 0) continue;
    if (element.count > left / record) {
      const std::string what = "element '" + element.name + "' declares " + std::to_string(element.count) +
                               " records, more than the remaining " + std::to_string(left) + " bytes can hold";
      if (ascii) throw InputError::at_line(name, header.body_line, what);
      throw InputError::at_byte(name, header.body_offset + (body_size - left), what);
    }
    left -= element.count * record;
  }
}

// Where each vertex property goes.
struct VertexColumn {
  //! Coordinate: a position read as double into input_coordinates (double or ascii files)
  enum class Target { Skip, Position, Coordinate, Normal, Attribute } target = Target::Skip;
  int axis = 0;  //!< Position, Coordinate, Normal: 0..2
  Attribute* attribute = nullptr;
};

CoordinateStorage storage_of(const PlyElement& element, bool ascii) {
  const bool double_axis = std::any_of(element.properties.begin(), element.properties.end(), [](const PlyProperty& p) {
    return !p.count_type && p.type == ScalarType::Float64 && is_position_axis(p.name);
  });
  return coordinate_storage(double_axis, ascii);
}

std::vector<VertexColumn> vertex_columns(const PlyElement& element, CoordinateStorage storage, Shape& shape, ReadInfo& info,
                                         const std::string& name) {
  if (element.count > k_max_vertices)
    throw InputError::at(name, "element 'vertex'", "more than 2^32 - 1 vertices");
  const auto axis_of = [](std::string_view property, std::string_view a, std::string_view b, std::string_view c) {
    return property == a ? 0 : property == b ? 1 : property == c ? 2 : -1;
  };
  std::array<bool, 3> has_position{};
  std::array<bool, 3> has_normal{};
  const bool double_positions = storage != CoordinateStorage::Float;
  for (const PlyProperty& p : element.properties) {
    if (p.count_type) continue;
    if (const int a = axis_of(p.name, prop::k_x, prop::k_y, prop::k_z); a >= 0) has_position[a] = true;
    if (const int a = axis_of(p.name, prop::k_nx, prop::k_ny, prop::k_nz); a >= 0) has_normal[a] = true;
  }
  if (!(has_position[0] && has_position[1] && has_position[2]))
    throw InputError::at(name, "element 'vertex'", "needs scalar properties x, y and z");
  const bool normals = has_normal[0] && has_normal[1] && has_normal[2];

  std::vector<VertexColumn> columns(element.properties.size());
  for (std::size_t i = 0; i < columns.size(); ++i) {
    const PlyProperty& p = element.properties[i];
    VertexColumn& column = columns[i];
    if (p.count_type) {
      info.warnings.push_back("vertex list property '" + p.name + "' skipped");
    } else if (const int a = axis_of(p.name, prop::k_x, prop::k_y, prop::k_z); a >= 0) {
      column = {double_positions ? VertexColumn::Target::Coordinate : VertexColumn::Target::Position, a, nullptr};
    } else if (const int n = axis_of(p.name, prop::k_nx, prop::k_ny, prop::k_nz); normals && n >= 0) {
      column = {VertexColumn::Target::Normal, n, nullptr};
    } else {
      column.target = VertexColumn::Target::Attribute;
      shape.attributes.add(p.name, p.type, element.count);
    }
  }
  // Pointers only once every column exists: adding a column may move the others.
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i].target == VertexColumn::Target::Attribute)
      columns[i].attribute = shape.attributes.find(element.properties[i].name);
  if (double_positions)
    shape.input_coordinates = detail::huge_page_vector(element.count, Eigen::Vector3d::Zero().eval());
  else
    shape.positions = detail::huge_page_vector<Eigen::Vector3f, PositionVector>(element.count, Eigen::Vector3f::Zero());
  if (normals) shape.normals = detail::huge_page_vector(element.count, Eigen::Vector3f::Zero().eval());
  return columns;
}

float* float_target(const VertexColumn& column, Shape& shape) {
  return float_axis(shape, column.target == VertexColumn::Target::Position, column.axis);
}

std::string record_place(std::string_view element, std::uint64_t index) {
  return std::string(element) + " " + std::to_string(index);
}

// ---- binary ------------------------------------------------------------------------------------

class BinaryBody {
 public:
  BinaryBody(std::span<const char> bytes, std::size_t offset, bool swap, const std::string& name)
      : bytes_(bytes), pos_(offset), swap_(swap), name_(name) {}

  bool swap() const { return swap_; }
  const char* here() const { return bytes_.data() + pos_; }
  std::size_t left() const { return bytes_.size() - pos_; }
  void advance(std::size_t n) { pos_ += n; }

  [[noreturn]] void fail(std::string_view element, std::uint64_t index, const std::string& what) const {
    throw InputError::at(name_, "byte " + std::to_string(pos_) + ", " + record_place(element, index), what);
  }
  //! Ensures `n` more bytes exist.
  void need(std::uint64_t n, std::string_view element, std::uint64_t index) const {
    if (n > left()) fail(element, index, "truncated " + std::string(element) + " data");
  }
  //! Reads a list count, checking that its items fit in the file.
  std::size_t list_count(const PlyProperty& p, std::string_view element, std::uint64_t index) {
    const std::size_t count_size = scalar_size(*p.count_type);
    need(count_size, element, index);
    const double count = load_as_double(here(), *p.count_type, swap_);
    if (count < 0) fail(element, index, "negative list count");
    // 2^64 itself does not convert: a uint64 count that large is absurd anyway.
    if (!(count < 18446744073709551616.0)) fail(element, index, "absurd list count");
    advance(count_size);
    const auto n = static_cast<std::uint64_t>(count);
    if (n > left() / scalar_size(p.type)) fail(element, index, "list of " + std::to_string(n) + " items past the end of the file");
    return static_cast<std::size_t>(n);
  }

 private:
  std::span<const char> bytes_;
  std::size_t pos_;
  bool swap_;
  const std::string& name_;
};

void read_binary_vertices(BinaryBody& body, const PlyElement& element, const std::vector<VertexColumn>& columns,
                          Shape& shape) {
  const std::size_t n = element.count;
  if (n == 0) return;  // float_target and coordinate_axis need a first element
  if (!element.has_lists()) {
    const std::size_t record = element.min_binary_size();
    // check_counts bounded n * record by the whole body, but list items of earlier elements may
    // have used some of it: check again against what is left, without overflow.
    if (n > body.left() / record) body.fail(k_vertex, body.left() / record, "truncated vertex data");
    // Blocks of records in parallel, each column by column.
    parallel_for_chunks(n, [&](std::size_t first, std::size_t last) {
      const char* records = body.here() + first * record;
      std::size_t offset = 0;
      for (std::size_t i = 0; i < columns.size(); ++i) {
        const PlyProperty& p = element.properties[i];
        const VertexColumn& column = columns[i];
        if (column.target == VertexColumn::Target::Attribute) {
          load_column(records + offset, record, last - first, scalar_size(p.type), body.swap(),
                      column.attribute->bytes(first));
        } else if (column.target == VertexColumn::Target::Coordinate) {
          load_floats(records + offset, record, last - first, p.type, body.swap(),
                      coordinate_axis(shape, column.axis) + 3 * first, 3);
        } else if (column.target != VertexColumn::Target::Skip) {
          load_floats(records + offset, record, last - first, p.type, body.swap(), float_target(column, shape) + 3 * first, 3);
        }
        offset += scalar_size(p.type);
      }
    }, std::size_t{1} << 14);
    body.advance(n * record);
    return;
  }
  for (std::size_t v = 0; v < n; ++v) {
    for (std::size_t i = 0; i < columns.size(); ++i) {
      const PlyProperty& p = element.properties[i];
      const VertexColumn& column = columns[i];
      if (p.count_type) {
        body.advance(body.list_count(p, k_vertex, v) * scalar_size(p.type));
        continue;
      }
      body.need(scalar_size(p.type), k_vertex, v);
      if (column.target == VertexColumn::Target::Attribute) {
        load_column(body.here(), 0, 1, scalar_size(p.type), body.swap(), column.attribute->bytes(v));
      } else if (column.target == VertexColumn::Target::Coordinate) {
        load_floats(body.here(), 0, 1, p.type, body.swap(), coordinate_axis(shape, column.axis) + 3 * v, 3);
      } else if (column.target != VertexColumn::Target::Skip) {
        load_floats(body.here(), 0, 1, p.type, body.swap(), float_target(column, shape) + 3 * v, 3);
      }
      body.advance(scalar_size(p.type));
    }
  }
}

// Faces (when `faces` is set and the element has an index list) or any element to skip.
void read_binary_records(BinaryBody& body, const PlyElement& element, std::optional<std::size_t> index_property,
                         FaceBuilder* faces, std::uint64_t vertex_count) {
  if (!element.has_lists()) {
    const std::size_t record = element.min_binary_size();
    if (record > 0 && element.count > body.left() / record)
      body.fail(element.name, body.left() / record, "truncated " + element.name + " data");
    body.advance(element.count * record);
    return;
  }
  std::vector<std::int64_t> corners;
  for (std::uint64_t r = 0; r < element.count; ++r) {
    for (std::size_t i = 0; i < element.properties.size(); ++i) {
      const PlyProperty& p = element.properties[i];
      const std::size_t size = scalar_size(p.type);
      if (!p.count_type) {
        body.need(size, element.name, r);
        body.advance(size);
        continue;
      }
      const std::size_t count = body.list_count(p, element.name, r);
      if (!faces || i != index_property) {
        body.advance(count * size);
        continue;
      }
      corners.resize(count);
      for (std::size_t c = 0; c < count; ++c) {
        const double index = load_as_double(body.here() + c * size, p.type, body.swap());
        if (index != std::floor(index)) body.fail(element.name, r, "non-integer vertex index");
        // Out-of-range values (negative, too large) are clamped here and rejected by FaceBuilder.
        corners[c] = index < 0 ? -1 : static_cast<std::int64_t>(std::min(index, 9.0e18));
      }
      if (const std::string error = faces->add(corners, vertex_count); !error.empty()) body.fail(element.name, r, error);
      body.advance(count * size);
    }
  }
}

// ---- ascii -------------------------------------------------------------------------------------

class AsciiBody {
 public:
  AsciiBody(std::span<const char> body, std::uint64_t first_line, const std::string& name)
      : reader_(body, first_line), name_(name) {}

  //! The next value, or an error naming the record when the file ends first.
  std::string_view token(std::string_view element, std::uint64_t index) {
    const std::string_view t = reader_.next_token();
    if (t.empty())
      throw InputError::at_line(name_, reader_.line(),
                                "unexpected end of file in " + record_place(element, index));
    return t;
  }
  std::uint64_t line() const { return reader_.line(); }
  const std::string& name() const { return name_; }

  std::size_t list_count(std::string_view element, std::uint64_t index) {
    const auto count = number_at<std::int64_t>(token(element, index), name_, line(), "a list count");
    if (count < 0) throw InputError::at_line(name_, line(), "negative list count");
    // Every item needs at least two characters.
    if (static_cast<std::uint64_t>(count) > reader_.remaining() / 2 + 1)
      throw InputError::at_line(name_, line(), "list of " + std::to_string(count) + " items past the end of the file");
    return static_cast<std::size_t>(count);
  }

  void skip_record(const PlyElement& element, std::uint64_t index) {
    for (const PlyProperty& p : element.properties) {
      const std::size_t items = p.count_type ? list_count(element.name, index) : 1;
      for (std::size_t k = 0; k < items; ++k) token(element.name, index);
    }
  }

 private:
  TextReader reader_;
  const std::string& name_;
};

void parse_scalar(AsciiBody& body, std::string_view token, ScalarType type, std::byte* to) {
  visit_scalar(type, [&](auto zero) {
    using T = decltype(zero);
    const T value = number_at<T>(token, body.name(), body.line(), "a " + std::string(scalar_name(type)) + " value");
    std::memcpy(to, &value, sizeof(T));
  });
}

void read_ascii_vertices(AsciiBody& body, const PlyElement& element, const std::vector<VertexColumn>& columns,
                         Shape& shape) {
  for (std::size_t v = 0; v < element.count; ++v) {
    for (std::size_t i = 0; i < columns.size(); ++i) {
      const PlyProperty& p = element.properties[i];
      const VertexColumn& column = columns[i];
      if (p.count_type) {
        const std::size_t items = body.list_count(k_vertex, v);
        for (std::size_t k = 0; k < items; ++k) body.token(k_vertex, v);
        continue;
      }
      const std::string_view t = body.token(k_vertex, v);
      switch (column.target) {
        case VertexColumn::Target::Coordinate:
          shape.input_coordinates[v][column.axis] = coordinate_at<double>(t, body.name(), body.line());
          break;
        case VertexColumn::Target::Position: break;  // ascii positions are Coordinate
        case VertexColumn::Target::Normal: shape.normals[v][column.axis] = number_at<float>(t, body.name(), body.line()); break;
        case VertexColumn::Target::Attribute: parse_scalar(body, t, p.type, column.attribute->bytes(v)); break;
        case VertexColumn::Target::Skip: break;
      }
    }
  }
}

void read_ascii_faces(AsciiBody& body, const PlyElement& element, std::size_t index_property, FaceBuilder& faces,
                      std::uint64_t vertex_count) {
  std::vector<std::int64_t> corners;
  for (std::uint64_t f = 0; f < element.count; ++f) {
    for (std::size_t i = 0; i < element.properties.size(); ++i) {
      const PlyProperty& p = element.properties[i];
      const std::size_t items = p.count_type ? body.list_count(element.name, f) : 1;
      if (i != index_property) {
        for (std::size_t k = 0; k < items; ++k) body.token(element.name, f);
        continue;
      }
      corners.resize(items);
      for (std::size_t k = 0; k < items; ++k)
        corners[k] = number_at<std::int64_t>(body.token(element.name, f), body.name(), body.line(), "a vertex index");
      if (const std::string error = faces.add(corners, vertex_count); !error.empty())
        throw InputError::at_line(body.name(), body.line(), error);
    }
  }
}

// ---- element dispatch --------------------------------------------------------------------------

std::optional<std::size_t> face_index_property(const PlyElement& element) {
  for (std::size_t i = 0; i < element.properties.size(); ++i) {
    const PlyProperty& p = element.properties[i];
    if (p.count_type && (p.name == "vertex_indices" || p.name == "vertex_index")) return i;
  }
  return std::nullopt;
}

}  // namespace

ReadResult read_ply(std::span<const char> bytes, const std::string& name) {
  const PlyHeader header = parse_header(bytes, name);
  const std::size_t body_size = bytes.size() - header.body_offset;
  check_counts(header, body_size, name);

  ReadResult result;
  Shape& shape = result.shape;
  ReadInfo& info = result.info;
  info.encoding = header.encoding == PlyEncoding::Ascii                ? "ascii"
                  : header.encoding == PlyEncoding::BinaryLittleEndian ? "binary_little_endian"
                                                                       : "binary_big_endian";

  const PlyElement* vertex_element = nullptr;
  for (const PlyElement& element : header.elements)
    if (element.name == k_vertex && !vertex_element) vertex_element = &element;
  if (!vertex_element) throw InputError::at(name, "header", "no vertex element");
  const CoordinateStorage storage = storage_of(*vertex_element, header.encoding == PlyEncoding::Ascii);
  const std::vector<VertexColumn> columns = vertex_columns(*vertex_element, storage, shape, info, name);
  const std::uint64_t vertex_count = vertex_element->count;

  FaceBuilder faces(shape.triangles, info);
  bool faces_read = false;
  const auto face_plan = [&](const PlyElement& element) -> std::optional<std::size_t> {
    if (element.name != k_face || faces_read) return std::nullopt;
    const auto index = face_index_property(element);
    if (!index) return std::nullopt;
    faces_read = true;
    // A face takes at least 4 bytes ("3 0 1 2" or uchar count and indices): no reserve beyond that.
    shape.triangles.reserve(std::min<std::uint64_t>(element.count, body_size / 4));
    for (std::size_t i = 0; i < element.properties.size(); ++i)
      if (i != *index) info.warnings.push_back("face property '" + element.properties[i].name + "' skipped");
    return index;
  };
  const auto skipped = [&](const PlyElement& element) {
    info.warnings.push_back("element '" + element.name + "' (" + std::to_string(element.count) + " records) skipped");
  };

  if (header.encoding == PlyEncoding::Ascii) {
    AsciiBody body(bytes.subspan(header.body_offset), header.body_line, name);
    for (const PlyElement& element : header.elements) {
      if (&element == vertex_element) {
        read_ascii_vertices(body, element, columns, shape);
      } else if (const auto index = face_plan(element)) {
        read_ascii_faces(body, element, *index, faces, vertex_count);
      } else {
        skipped(element);
        if (!element.properties.empty())
          for (std::uint64_t r = 0; r < element.count; ++r) body.skip_record(element, r);
      }
    }
  } else {
    const std::endian order =
        header.encoding == PlyEncoding::BinaryLittleEndian ? std::endian::little : std::endian::big;
    BinaryBody body(bytes, header.body_offset, needs_swap(order), name);
    for (const PlyElement& element : header.elements) {
      if (&element == vertex_element) {
        read_binary_vertices(body, element, columns, shape);
        continue;
      }
      const auto index = face_plan(element);
      if (!index) skipped(element);
      read_binary_records(body, element, index, index ? &faces : nullptr, vertex_count);
    }
    for (std::size_t v = 0; v < shape.positions.size(); ++v)
      if (!shape.positions[v].allFinite()) throw InputError::at(name, "vertex " + std::to_string(v), "non-finite coordinate");
    for (std::size_t v = 0; v < shape.input_coordinates.size(); ++v)
      if (!shape.input_coordinates[v].allFinite())
        throw InputError::at(name, "vertex " + std::to_string(v), "non-finite coordinate");
  }
  place_coordinates(shape, storage, name);
  return result;
}

// ---- writer ------------------------------------------------------------------------------------

namespace {

// Binary records go out in blocks of about this many bytes, each encoded in parallel: no buffer of
// the whole file (60 MB for an analysed 1M-point cloud, whose first touch alone costs 0.15 s).
constexpr std::size_t k_block_bytes = std::size_t{4} << 20;

// Calls encode(first, last, out) for the records [first, last) in parallel, out pointing at the
// first one's bytes, block by block; each block then goes to `sink`.
template <class Encode>
void write_records(std::size_t count, std::size_t record, const Sink& sink, Encode&& encode) {
  if (count == 0 || record == 0) return;
  const std::size_t block_records = std::max<std::size_t>(1, k_block_bytes / record);
  std::string block;
  for (std::size_t begin = 0; begin < count; begin += block_records) {
    const std::size_t size = std::min(block_records, count - begin);
    block.resize(size * record);
    parallel_for_chunks(size, [&](std::size_t first, std::size_t last) {
      encode(begin + first, begin + last, block.data() + first * record);
    }, 4096);
    sink(block);
  }
}

}  // namespace

void write_ply(const Shape& shape, bool ascii, const std::string& name, const Sink& sink) {
  const std::size_t n = shape.size();
  const bool normals = shape.has_normals();
  std::string out = "ply\nformat ";
  out += ascii ? "ascii" : "binary_little_endian";
  out += " 1.0\ncomment written by scanfit\nelement vertex " + std::to_string(n) + "\n";
  // Double in, double out (Shape::double_coordinates); float otherwise, as the scanners write.
  const ScalarType coordinate_type = shape.double_coordinates ? ScalarType::Float64 : ScalarType::Float32;
  for (const std::string_view axis : {prop::k_x, prop::k_y, prop::k_z})
    out += "property " + std::string(scalar_name(coordinate_type)) + " " + std::string(axis) + "\n";
  if (normals)
    for (const std::string_view axis : {prop::k_nx, prop::k_ny, prop::k_nz})
      out += "property float " + std::string(axis) + "\n";
  for (const Attribute& attribute : shape.attributes) {
    if (attribute.name().empty() || attribute.name().find_first_of(" \t\r\n") != std::string::npos)
      throw InputError::at(name, "", "cannot write attribute named '" + attribute.name() + "' to PLY");
    out += "property " + std::string(scalar_name(attribute.type())) + " " + attribute.name() + "\n";
  }
  if (shape.is_mesh()) out += "element face " + std::to_string(shape.triangles.size()) + "\nproperty list uchar int vertex_indices\n";
  out += "end_header\n";

  if (ascii) {
    for (std::size_t v = 0; v < n; ++v) {
      append_coordinates(out, shape, v);
      if (normals)
        for (int a = 0; a < 3; ++a) {
          out += ' ';
          append_number(out, shape.normals[v][a]);
        }
      for (const Attribute& attribute : shape.attributes) {
        out += ' ';
        visit_scalar(attribute.type(), [&](auto zero) { append_number(out, attribute.values<decltype(zero)>()[v]); });
      }
      out += '\n';
    }
    for (const Triangle& t : shape.triangles) append_line(out, "3", t[0], t[1], t[2]);
    sink(out);
    return;
  }
  sink(out);

  const bool swap = needs_swap(std::endian::little);
  const std::size_t coordinates_size = 3 * scalar_size(coordinate_type);
  std::size_t record = coordinates_size + (normals ? 3 * sizeof(float) : 0);
  for (const Attribute& attribute : shape.attributes) record += scalar_size(attribute.type());
  write_records(n, record, sink, [&](std::size_t first, std::size_t last, char* vertices) {
    // Column by column, like the reader: one tight loop per property.
    for (std::size_t v = first; v < last; ++v) {
      const Eigen::Vector3d p = shape.coordinate(v);
      char* to = vertices + (v - first) * record;
      for (int a = 0; a < 3; ++a) {
        if (shape.double_coordinates)
          store(to + a * sizeof(double), p[a], swap);
        else
          store(to + a * sizeof(float), static_cast<float>(p[a]), swap);
      }
    }
    std::size_t offset = coordinates_size;
    if (normals) {
      for (std::size_t v = first; v < last; ++v)
        for (int a = 0; a < 3; ++a)
          store(vertices + (v - first) * record + offset + a * sizeof(float), shape.normals[v][a], swap);
      offset += 3 * sizeof(float);
    }
    for (const Attribute& attribute : shape.attributes) {
      visit_scalar(attribute.type(), [&](auto zero) {
        using T = decltype(zero);
        const auto values = attribute.values<T>();
        for (std::size_t v = first; v < last; ++v) store(vertices + (v - first) * record + offset, values[v], swap);
      });
      offset += scalar_size(attribute.type());
    }
  });
  constexpr std::size_t k_face_record = 1 + 3 * sizeof(std::int32_t);
  write_records(shape.triangles.size(), k_face_record, sink, [&](std::size_t first, std::size_t last, char* face) {
    for (std::size_t f = first; f < last; ++f) {
      *face++ = 3;
      for (int c = 0; c < 3; ++c, face += sizeof(std::int32_t))
        store(face, static_cast<std::int32_t>(shape.triangles[f][c]), swap);
    }
  });
}

}  // namespace scanfit::io
