// XYZ / PTS / ASC / TXT point lists: one point per line, values separated by blanks or commas.
//
// Rules: blank lines and '#' comments are skipped. A first line holding a single integer is a point
// count (PTS) and skipped. The first data line fixes the column count n, and every other line must
// have n values (an error names the line otherwise): n = 3 is x y z; n = 6 is x y z nx ny nz; any
// other n >= 4 is x y z followed by float attributes named column_4 ... column_n (1-based column
// numbers), so intensity or colour columns are kept rather than guessed at.

#include <algorithm>

#include "io/coordinates.h"
#include "io/readers.h"
#include "io/text_reader.h"
#include "io/text_writer.h"
#include "scanfit/core/errors.h"

namespace scanfit::io {

ReadResult read_xyz(std::span<const char> bytes, const std::string& name) {
  ReadResult result;
  Shape& shape = result.shape;
  result.info.encoding = "ascii";
  TextReader reader(bytes);
  std::vector<std::string_view> fields;
  bool first_line = true;
  std::size_t columns = 0;  // 0 until the first data line
  std::vector<std::vector<float>> extra;  // columns past x y z, when n is not 6
  std::string_view line;
  while (reader.next_line(line)) {
    split_fields(strip_comment(line), fields, true);
    if (fields.empty()) continue;
    const std::uint64_t n = reader.line();
    if (first_line) {
      first_line = false;
      std::uint64_t count = 0;
      if (fields.size() == 1 && parse_number(fields[0], count)) continue;
    }
    if (columns == 0) {
      if (fields.size() < 3) throw InputError::at_line(name, n, "expected at least 3 values (x y z), got " + std::to_string(fields.size()));
      columns = fields.size();
      if (columns != 6) extra.resize(columns - 3);
    } else if (fields.size() != columns) {
      throw InputError::at_line(name, n, "expected " + std::to_string(columns) + " values like the first point, got " +
                                             std::to_string(fields.size()));
    }
    if (shape.input_coordinates.size() >= k_max_vertices) throw InputError::at_line(name, n, "more than 2^32 - 1 points");
    Eigen::Vector3d p;
    for (int a = 0; a < 3; ++a) p[a] = coordinate_at<double>(fields[a], name, n);
    shape.input_coordinates.push_back(p);
    if (columns == 6) {
      Eigen::Vector3f q;
      for (int a = 0; a < 3; ++a) q[a] = number_at<float>(fields[3 + a], name, n);
      shape.normals.push_back(q);
    }
    for (std::size_t c = 0; c < extra.size(); ++c) extra[c].push_back(number_at<float>(fields[3 + c], name, n));
  }
  if (shape.input_coordinates.empty()) throw InputError::at_line(name, reader.line(), "no points");
  place_coordinates(shape, CoordinateStorage::Text, name);
  for (std::size_t c = 0; c < extra.size(); ++c) {
    Attribute& column = shape.attributes.add("column_" + std::to_string(c + 4), ScalarType::Float32, extra[c].size());
    std::copy(extra[c].begin(), extra[c].end(), column.values<float>().begin());
  }
  return result;
}

std::string encode_xyz(const Shape& shape) {
  std::string out;
  append_vertex_lines(out, shape);
  return out;
}

}  // namespace scanfit::io
