// OFF reader and writer (Geomview object file format, ascii).
//
// Header keyword [C][N]OFF, then "vertices faces edges" (on the keyword's line or the next), then
// one vertex per line: x y z [nx ny nz if N] [r g b [a] if C], then one face per line:
// n i_1 ... i_n [face colour, ignored]. COFF colours become red green blue uchar attributes: integer
// values are taken as 0..255, values with a decimal point as 0..1 (both occur in the wild).
// '#' starts a comment; blank lines are skipped.

#include <algorithm>
#include <cmath>
#include <optional>

#include "io/coordinates.h"
#include "io/faces.h"
#include "io/readers.h"
#include "io/text_reader.h"
#include "io/text_writer.h"
#include "scanfit/core/errors.h"
#include "scanfit/geometry/property_names.h"

namespace scanfit::io {
namespace {

class OffLines {
 public:
  OffLines(std::span<const char> bytes, const std::string& name) : reader_(bytes), name_(name) {}

  //! Fields of the next line with content; `what` (and `index` when set) name the record
  //! expected, for the error.
  const std::vector<std::string_view>& next(std::string_view what, std::optional<std::uint64_t> index = {}) {
    std::string_view line;
    while (reader_.next_line(line)) {
      split_fields(strip_comment(line), fields_);
      if (!fields_.empty()) return fields_;
    }
    std::string message = "unexpected end of file, expected ";
    message += what;
    if (index) message += ' ' + std::to_string(*index);
    throw InputError::at_line(name_, reader_.line(), message);
  }
  std::uint64_t line() const { return reader_.line(); }
  std::size_t remaining() const { return reader_.remaining(); }

 private:
  TextReader reader_;
  const std::string& name_;
  std::vector<std::string_view> fields_;
};

std::uint8_t colour_value(std::string_view token, const std::string& name, std::uint64_t line) {
  if (token.find_first_of(".eE") == std::string_view::npos)
    return static_cast<std::uint8_t>(std::clamp<std::int64_t>(number_at<std::int64_t>(token, name, line, "a colour"), 0, 255));
  const double unit = number_at<double>(token, name, line, "a colour");
  return static_cast<std::uint8_t>(std::lround(std::clamp(std::isfinite(unit) ? unit : 0.0, 0.0, 1.0) * 255.0));
}

}  // namespace

ReadResult read_off(std::span<const char> bytes, const std::string& name) {
  ReadResult result;
  Shape& shape = result.shape;
  ReadInfo& info = result.info;
  info.encoding = "ascii";
  OffLines lines(bytes, name);

  std::vector<std::string_view> counts = lines.next("the OFF keyword");
  const std::string_view keyword = counts[0];
  const std::string_view prefix = keyword.size() >= 3 && keyword.ends_with("OFF") ? keyword.substr(0, keyword.size() - 3) : "?";
  if (prefix.find_first_not_of("CN") != std::string_view::npos)
    throw InputError::at_line(name, lines.line(), "expected OFF, NOFF, COFF or CNOFF, got " + quote_token(keyword));
  const bool has_normals = prefix.find('N') != std::string_view::npos;
  const bool has_colours = prefix.find('C') != std::string_view::npos;
  counts.erase(counts.begin());
  if (counts.empty()) counts = lines.next("the counts line");
  if (counts.size() < 2) throw InputError::at_line(name, lines.line(), "expected 'vertices faces edges'");
  const auto vertex_count = number_at<std::uint64_t>(counts[0], name, lines.line(), "a vertex count");
  const auto face_count = number_at<std::uint64_t>(counts[1], name, lines.line(), "a face count");
  // Lower bound of the text left: a vertex is at least "0 0 0\n", a face "3 0 1 2\n".
  if (vertex_count > k_max_vertices || vertex_count > lines.remaining() / 6 ||
      face_count > (lines.remaining() - vertex_count * 6) / 8 + 1)
    throw InputError::at_line(name, lines.line(), "declared counts larger than the file can hold");

  const std::size_t n = vertex_count;
  shape.input_coordinates.resize(n);
  if (has_normals) shape.normals.resize(n);
  std::uint8_t* colours[3] = {};
  if (has_colours) {
    // Added first, pointed at after: adding a column may move the others.
    for (const std::string_view channel : {prop::k_red, prop::k_green, prop::k_blue}) shape.attributes.add(channel, ScalarType::UInt8, n);
    const std::string_view channels[3] = {prop::k_red, prop::k_green, prop::k_blue};
    for (int c = 0; c < 3; ++c) colours[c] = shape.attributes.find(channels[c])->values<std::uint8_t>().data();
  }
  const std::size_t needed = 3 + (has_normals ? 3 : 0) + (has_colours ? 3 : 0);
  for (std::size_t v = 0; v < n; ++v) {
    const auto& fields = lines.next("vertex", v);
    if (fields.size() < needed)
      throw InputError::at_line(name, lines.line(), "expected " + std::to_string(needed) + " values per vertex");
    for (int a = 0; a < 3; ++a) shape.input_coordinates[v][a] = coordinate_at<double>(fields[a], name, lines.line());
    if (has_normals)
      for (int a = 0; a < 3; ++a) shape.normals[v][a] = number_at<float>(fields[3 + a], name, lines.line());
    if (has_colours)
      for (int c = 0; c < 3; ++c) colours[c][v] = colour_value(fields[needed - 3 + c], name, lines.line());
  }

  place_coordinates(shape, CoordinateStorage::Text, name);
  FaceBuilder faces(shape.triangles, info);
  shape.triangles.reserve(face_count);
  std::vector<std::int64_t> corners;
  for (std::uint64_t f = 0; f < face_count; ++f) {
    const auto& fields = lines.next("face", f);
    const auto corner_count = number_at<std::uint64_t>(fields[0], name, lines.line(), "a corner count");
    if (corner_count >= fields.size())
      throw InputError::at_line(name, lines.line(), "face declares " + std::to_string(corner_count) + " corners but lists fewer");
    corners.resize(corner_count);
    for (std::size_t c = 0; c < corner_count; ++c)
      corners[c] = number_at<std::int64_t>(fields[1 + c], name, lines.line(), "a vertex index");
    if (const std::string error = faces.add(corners, n); !error.empty()) throw InputError::at_line(name, lines.line(), error);
  }
  return result;
}

std::string encode_off(const Shape& shape) {
  std::string out = shape.has_normals() ? "NOFF\n" : "OFF\n";
  append_line(out, "", shape.size(), shape.triangles.size(), 0);
  append_vertex_lines(out, shape);
  for (const Triangle& t : shape.triangles) append_line(out, "3", t[0], t[1], t[2]);
  return out;
}

}  // namespace scanfit::io
