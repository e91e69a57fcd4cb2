// Wavefront OBJ reader and writer: v, vn and f; every other statement is ignored.
//
// Normals rule: OBJ attaches normals to face corners, Shape to vertices. Shape::normals is set when
// (a) the faces give every vertex one and the same vn index, or (b) no corner contradicts the
// identity v_i <-> vn_i and there are as many vn as v (normals listed in vertex order, common for
// point clouds without faces). Otherwise the normals are skipped with a warning.

#include <algorithm>
#include <array>
#include <limits>
#include <optional>

#include "io/coordinates.h"
#include "io/faces.h"
#include "io/readers.h"
#include "io/text_reader.h"
#include "io/text_writer.h"
#include "scanfit/core/errors.h"

namespace scanfit::io {
namespace {

constexpr std::int64_t k_no_normal = -1;
constexpr std::int64_t k_conflict = -2;

// One index of a face corner: 1-based, or negative relative to the `count` elements so far.
std::int64_t resolve_index(std::string_view token, std::int64_t count, const std::string& name, std::uint64_t line) {
  const auto index = number_at<std::int64_t>(token, name, line, "a face index");
  if (index == 0) throw InputError::at_line(name, line, "face index 0 (OBJ indices start at 1)");
  if (index < 0) return index < -count ? -1 : count + index;  // -1: rejected as out of range later
  return index - 1;
}

// The statements of the OBJ specification (geometry, grouping, display and free-form ones).
bool is_obj_keyword(std::string_view keyword) {
  static constexpr std::array<std::string_view, 40> k_keywords{
      "v",        "vt",       "vn",         "vp",        "f",     "l",     "p",     "g",    "o",      "s",
      "mg",       "usemtl",   "mtllib",     "cstype",    "deg",   "bmat",  "step",  "curv", "curv2",  "surf",
      "parm",     "trim",     "hole",       "scrv",      "sp",    "end",   "con",   "lod",  "maplib", "usemap",
      "c_interp", "d_interp", "shadow_obj", "trace_obj", "ctech", "stech", "bevel", "call", "csh",    "fo"};
  return std::find(k_keywords.begin(), k_keywords.end(), keyword) != k_keywords.end();
}

}  // namespace

ReadResult read_obj(std::span<const char> bytes, const std::string& name) {
  ReadResult result;
  Shape& shape = result.shape;
  ReadInfo& info = result.info;
  info.encoding = "ascii";
  FaceBuilder faces(shape.triangles, info);
  std::vector<Eigen::Vector3f> listed_normals;
  std::vector<std::int64_t> vertex_normal;  // per vertex: its vn index, k_no_normal or k_conflict
  bool identity_order = true;               // every corner so far has vn index == v index
  std::vector<std::string_view> fields;
  std::vector<std::int64_t> corners;
  std::uint64_t first_statement = 0;  // line of the first statement, 0 while none
  bool recognised = false;            // some statement is one of OBJ's
  TextReader reader(bytes);
  std::string_view line;
  while (reader.next_line(line)) {
    split_fields(strip_comment(line), fields);
    if (fields.empty()) continue;
    const std::string_view keyword = fields[0];
    const std::uint64_t n = reader.line();
    if (first_statement == 0) first_statement = n;
    recognised = recognised || is_obj_keyword(keyword);
    if (keyword == "v" || keyword == "vn") {
      // v may carry a w or an r g b after x y z: ignored.
      if (fields.size() < 4) throw InputError::at_line(name, n, "expected 3 coordinates");
      Eigen::Vector3d p;
      for (int a = 0; a < 3; ++a) p[a] = coordinate_at<double>(fields[1 + a], name, n);
      if (keyword == "vn") {
        listed_normals.emplace_back(p.cast<float>());
        continue;
      }
      if (shape.input_coordinates.size() >= k_max_vertices)
        throw InputError::at_line(name, n, "more than 2^32 - 1 vertices");
      shape.input_coordinates.push_back(p);
      vertex_normal.push_back(k_no_normal);
    } else if (keyword == "f") {
      corners.clear();
      const auto vertex_count = static_cast<std::int64_t>(shape.input_coordinates.size());
      for (std::size_t i = 1; i < fields.size(); ++i) {
        // v, v/vt, v//vn or v/vt/vn
        const std::string_view corner = fields[i];
        const std::size_t slash = corner.find('/');
        const std::int64_t v = resolve_index(corner.substr(0, slash), vertex_count, name, n);
        corners.push_back(v);
        if (slash == std::string_view::npos) continue;
        const std::size_t second = corner.find('/', slash + 1);
        if (second == std::string_view::npos || second + 1 == corner.size()) continue;
        const std::int64_t normal =
            resolve_index(corner.substr(second + 1), static_cast<std::int64_t>(listed_normals.size()), name, n);
        if (normal < 0 || normal >= static_cast<std::int64_t>(listed_normals.size()))
          throw InputError::at_line(name, n, "normal index " + std::string(corner.substr(second + 1)) + " out of range");
        if (v < 0 || v >= vertex_count) continue;  // FaceBuilder reports it
        identity_order = identity_order && normal == v;
        std::int64_t& assigned = vertex_normal[static_cast<std::size_t>(v)];
        if (assigned == k_no_normal) assigned = normal;
        else if (assigned != normal) assigned = k_conflict;
      }
      if (const std::string error = faces.add(corners, shape.input_coordinates.size()); !error.empty())
        throw InputError::at_line(name, n, error);
    }
    // vt, vp, l, p, g, o, s, usemtl, mtllib and unknown statements carry nothing a Shape holds.
  }
  // Unknown statements are skipped, so without this any text or binary file would read as an empty OBJ.
  if (first_statement != 0 && !recognised)
    throw InputError::at_line(name, first_statement, "nothing of OBJ recognised (no v, f or other OBJ statement)");
  if (first_statement == 0) info.empty_reason = "the file holds only comments";
  place_coordinates(shape, CoordinateStorage::Text, name);
  if (listed_normals.empty()) return result;

  bool per_vertex = !shape.positions.empty();
  for (const std::int64_t assigned : vertex_normal) per_vertex = per_vertex && assigned >= 0;
  if (per_vertex) {
    shape.normals.resize(shape.positions.size());
    for (std::size_t v = 0; v < shape.positions.size(); ++v)
      shape.normals[v] = listed_normals[static_cast<std::size_t>(vertex_normal[v])];
  } else if (identity_order && listed_normals.size() == shape.positions.size()) {
    shape.normals = std::move(listed_normals);
  } else {
    info.warnings.push_back("vn normals skipped: they do not map one to one onto the vertices");
  }
  return result;
}

std::string encode_obj(const Shape& shape) {
  std::string out = "# written by scanfit\n";
  for (std::size_t v = 0; v < shape.size(); ++v) {
    out += "v ";
    append_coordinates(out, shape, v);
    out += '\n';
  }
  for (const Eigen::Vector3f& q : shape.normals) append_line(out, "vn", q.x(), q.y(), q.z());
  const bool normals = shape.has_normals();
  for (const Triangle& t : shape.triangles) {
    out += 'f';
    for (const std::uint32_t corner : t) {
      out += ' ';
      append_number(out, corner + 1ull);
      if (normals) {
        out += "//";
        append_number(out, corner + 1ull);
      }
    }
    out += '\n';
  }
  return out;
}

}  // namespace scanfit::io
