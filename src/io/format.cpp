#include "scanfit/io/format.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <string>

#include "io/text_reader.h"

namespace scanfit {
namespace {

bool starts_with(std::span<const char> head, std::string_view prefix) {
  return head.size() >= prefix.size() && std::equal(prefix.begin(), prefix.end(), head.begin());
}

// The first word of an OFF file: [ST][C][N][4][n]OFF (geomview), e.g. OFF, NOFF, COFF, CNOFF.
bool is_off_keyword(std::string_view word) {
  if (word.size() < 3 || word.substr(word.size() - 3) != "OFF") return false;
  return word.substr(0, word.size() - 3).find_first_not_of("STCN4n") == std::string_view::npos;
}

bool binary_stl_size_matches(std::span<const char> bytes) {
  constexpr std::size_t k_header = 84;   // 80-byte header + uint32 triangle count
  constexpr std::size_t k_triangle = 50; // 12 floats + uint16 attribute
  if (bytes.size() < k_header) return false;
  std::uint32_t count;
  std::memcpy(&count, bytes.data() + 80, 4);  // little endian on every supported host
  return bytes.size() == k_header + k_triangle * static_cast<std::uint64_t>(count);
}

// Looks at the first lines that are not blank or comments.
std::optional<Format> detect_text(std::span<const char> head) {
  constexpr int k_lines_examined = 64;  // OBJ files often start with mtllib/o/g lines
  io::TextReader reader(head);
  std::string_view line;
  bool first = true;
  for (int i = 0; i < k_lines_examined && reader.next_line(line); ++i) {
    if (line.starts_with("# .PCD")) return Format::Pcd;
    const std::string_view content = io::strip_comment(line);
    if (content.empty()) continue;
    const std::string_view word = content.substr(0, content.find_first_of(" \t"));
    if (first && is_off_keyword(word)) return Format::Off;
    if (first && (word == "VERSION" || word == "FIELDS")) return Format::Pcd;
    if (first && word == "solid") {
      const std::string_view rest(head.data(), head.size());
      return rest.find("facet") != std::string_view::npos ? std::optional(Format::Stl) : std::nullopt;
    }
    first = false;
    if (word == "v" || word == "vn" || word == "f") return Format::Obj;
    // Other OBJ statements may precede the first vertex; anything else is not OBJ.
    if (word != "vt" && word != "o" && word != "g" && word != "s" && word != "mtllib" && word != "usemtl")
      return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace

std::string_view format_name(Format format) {
  switch (format) {
    case Format::Ply: return "ply";
    case Format::Stl: return "stl";
    case Format::Obj: return "obj";
    case Format::Off: return "off";
    case Format::Xyz: return "xyz";
    case Format::Pcd: return "pcd";
  }
  return "?";
}

std::optional<Format> format_from_extension(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension == ".ply") return Format::Ply;
  if (extension == ".stl") return Format::Stl;
  if (extension == ".obj") return Format::Obj;
  if (extension == ".off") return Format::Off;
  if (extension == ".xyz" || extension == ".pts" || extension == ".asc" || extension == ".txt") return Format::Xyz;
  if (extension == ".pcd") return Format::Pcd;
  return std::nullopt;
}

std::optional<Format> detect_format(std::span<const char> head, const std::filesystem::path& path) {
  if (starts_with(head, "ply\n") || starts_with(head, "ply\r\n")) return Format::Ply;
  // Binary STL first: its 80-byte header may well start with "solid".
  if (binary_stl_size_matches(head)) return Format::Stl;
  if (const auto format = detect_text(head)) return format;
  return format_from_extension(path);
}

}  // namespace scanfit
