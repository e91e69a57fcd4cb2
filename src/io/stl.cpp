// STL reader (ascii and binary) and binary writer.
//
// STL repeats every corner in every triangle; corners with identical float bits are welded into
// one vertex through a hash map (O(n)), so the result is an indexed mesh. Facet normals are
// ignored: they are per face, Shape normals are per vertex.

#include <array>
#include <bit>
#include <cstring>
#include <unordered_map>

#include <Eigen/Geometry>

#include "io/binary.h"
#include "io/coordinates.h"
#include "io/faces.h"
#include "io/readers.h"
#include "io/text_reader.h"
#include "scanfit/core/errors.h"

namespace scanfit::io {
namespace {

constexpr std::size_t k_header_size = 84;    // 80-byte comment + uint32 triangle count
constexpr std::size_t k_triangle_size = 50;  // normal, 3 corners (12 floats), uint16 attribute

using CornerBits = std::array<std::uint32_t, 3>;

struct CornerHash {
  std::size_t operator()(const CornerBits& c) const {
    std::uint64_t h = c[0];
    h = h * 0x9E3779B97F4A7C15ull ^ c[1];
    h = h * 0x9E3779B97F4A7C15ull ^ c[2];
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};

class Welder {
 public:
  Welder(Shape& shape, ReadInfo& info, std::size_t expected_corners) : shape_(shape), info_(info) {
    index_.reserve(expected_corners);
  }

  std::int64_t add(const Eigen::Vector3f& corner) {
    ++corners_;
    const CornerBits bits{std::bit_cast<std::uint32_t>(corner.x()), std::bit_cast<std::uint32_t>(corner.y()),
                          std::bit_cast<std::uint32_t>(corner.z())};
    const auto [it, inserted] = index_.try_emplace(bits, static_cast<std::uint32_t>(shape_.positions.size()));
    if (inserted) shape_.positions.push_back(corner);
    return it->second;
  }
  void finish() { info_.welded_vertices = corners_ - shape_.positions.size(); }

 private:
  Shape& shape_;
  ReadInfo& info_;
  std::size_t corners_ = 0;
  std::unordered_map<CornerBits, std::uint32_t, CornerHash> index_;
};

bool is_binary(std::span<const char> bytes) {
  if (bytes.size() >= k_header_size) {
    const auto count = load<std::uint32_t>(bytes.data() + 80, needs_swap(std::endian::little));
    if (bytes.size() == k_header_size + k_triangle_size * static_cast<std::uint64_t>(count)) return true;
  }
  std::string_view text(bytes.data(), bytes.size());
  while (!text.empty() && is_space(text.front())) text.remove_prefix(1);
  return !text.starts_with("solid");
}

ReadResult read_binary(std::span<const char> bytes, const std::string& name) {
  if (bytes.size() < k_header_size) throw InputError::at_byte(name, bytes.size(), "truncated binary STL header");
  const bool swap = needs_swap(std::endian::little);
  const std::uint64_t count = load<std::uint32_t>(bytes.data() + 80, swap);
  const std::uint64_t capacity = (bytes.size() - k_header_size) / k_triangle_size;
  if (count > capacity)
    throw InputError::at_byte(name, bytes.size(), "truncated: " + std::to_string(count) + " triangles declared, the file holds " +
                                                      std::to_string(capacity));
  ReadResult result;
  result.info.encoding = "binary";
  if (count == 0) result.info.empty_reason = "the binary STL declares 0 triangles";
  Welder welder(result.shape, result.info, 3 * count);
  FaceBuilder faces(result.shape.triangles, result.info);
  result.shape.triangles.reserve(count);
  std::array<std::int64_t, 3> corners{};
  for (std::uint64_t t = 0; t < count; ++t) {
    const char* record = bytes.data() + k_header_size + t * k_triangle_size;
    for (int c = 0; c < 3; ++c) {
      const char* corner = record + 12 + 12 * c;  // after the facet normal
      const Eigen::Vector3f p(load<float>(corner, swap), load<float>(corner + 4, swap), load<float>(corner + 8, swap));
      if (!p.allFinite())
        throw InputError::at(name, "byte " + std::to_string(corner - bytes.data()) + ", triangle " + std::to_string(t),
                             "non-finite coordinate");
      corners[c] = welder.add(p);
    }
    faces.add(corners, result.shape.positions.size());  // welded indices are always in range
  }
  welder.finish();
  return result;
}

ReadResult read_ascii(std::span<const char> bytes, const std::string& name) {
  ReadResult result;
  result.info.encoding = "ascii";
  Welder welder(result.shape, result.info, 0);
  FaceBuilder faces(result.shape.triangles, result.info);
  TextReader reader(bytes);
  std::vector<std::int64_t> loop;
  const auto expect = [&](std::string_view word) {
    const std::string_view token = reader.next_token();
    if (token != word) throw InputError::at_line(name, reader.line(), "expected '" + std::string(word) + "', got " + quote_token(token));
  };
  const auto skip_line = [&] {
    std::string_view rest;
    reader.next_line(rest);
  };
  for (std::string_view token = reader.next_token(); !token.empty(); token = reader.next_token()) {
    if (token == "solid" || token == "endsolid") {
      skip_line();  // the solid's name
      continue;
    }
    if (token != "facet") throw InputError::at_line(name, reader.line(), "expected 'facet', got " + quote_token(token));
    skip_line();  // "normal nx ny nz"
    expect("outer");
    expect("loop");
    loop.clear();
    for (token = reader.next_token(); token == "vertex"; token = reader.next_token()) {
      Eigen::Vector3f p;
      for (int a = 0; a < 3; ++a) p[a] = coordinate_at(reader.next_token(), name, reader.line());
      loop.push_back(welder.add(p));
    }
    if (token != "endloop") throw InputError::at_line(name, reader.line(), "expected 'vertex' or 'endloop', got " + quote_token(token));
    expect("endfacet");
    if (const std::string error = faces.add(loop, result.shape.positions.size()); !error.empty())
      throw InputError::at_line(name, reader.line(), error);
  }
  welder.finish();
  if (result.shape.positions.empty()) result.info.empty_reason = "the solid holds no facets";
  return result;
}

}  // namespace

ReadResult read_stl(std::span<const char> bytes, const std::string& name) {
  // Ascii STL too: its corners are welded by their float bits.
  ReadResult result = is_binary(bytes) ? read_binary(bytes, name) : read_ascii(bytes, name);
  place_coordinates(result.shape, CoordinateStorage::Float, name);
  return result;
}

std::string encode_stl(const Shape& shape, const std::string& name) {
  if (!shape.is_mesh()) throw InputError::at(name, "", "cannot write STL: the shape has no triangles");
  if (shape.triangles.size() > 0xFFFFFFFFull) throw InputError::at(name, "", "cannot write STL: too many triangles");
  const bool swap = needs_swap(std::endian::little);
  std::string out(k_header_size + k_triangle_size * shape.triangles.size(), '\0');
  constexpr std::string_view k_comment = "binary STL written by scanfit";
  std::memcpy(out.data(), k_comment.data(), k_comment.size());
  store(out.data() + 80, static_cast<std::uint32_t>(shape.triangles.size()), swap);
  char* record = out.data() + k_header_size;
  const auto corner = [&](std::uint32_t v) -> Eigen::Vector3f { return shape.coordinate(v).cast<float>(); };
  for (const Triangle& t : shape.triangles) {
    const Eigen::Vector3f& p = shape.positions[t[0]];
    // From the local positions: the float corners of a far mesh are too coarse for a normal.
    const Eigen::Vector3f normal =
        (shape.positions[t[1]] - p).cross(shape.positions[t[2]] - p).normalized();  // zero for a zero-area face
    const Eigen::Vector3f a = corner(t[0]), b = corner(t[1]), c = corner(t[2]);
    const std::array<const Eigen::Vector3f*, 4> vectors{&normal, &a, &b, &c};
    for (const Eigen::Vector3f* v : vectors)
      for (int k = 0; k < 3; ++k, record += 4) store(record, (*v)[k], swap);
    record += 2;  // attribute byte count, zero
  }
  return out;
}

}  // namespace scanfit::io
