#include "scanfit/io/read.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <system_error>

#include "core/huge_pages.h"
#include "io/readers.h"
#include "scanfit/core/errors.h"

namespace scanfit {
namespace {

std::vector<char> read_whole_file(const std::filesystem::path& path, const std::string& name) {
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (!std::filesystem::exists(status)) throw InputError::at(name, "", "no such file");
  if (std::filesystem::is_directory(status)) throw InputError::at(name, "", "is a directory, not a file");
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file) throw InputError::at(name, "", std::string("cannot open: ") + std::strerror(errno));
  const std::uintmax_t size = std::filesystem::file_size(path, error);
  if (error) throw InputError::at(name, "", "cannot read: " + error.message());
  // Huge pages: a 28 MB file takes 14 page faults instead of 7000.
  std::vector<char> bytes = detail::huge_page_vector<char>(size, 0);
  // One read for the whole file: the parsers then work on memory only.
  if (size > 0 && std::fread(bytes.data(), 1, size, file.get()) != size)
    throw InputError::at(name, "", std::string("cannot read: ") + std::strerror(errno));
  return bytes;
}

}  // namespace

ReadResult read_shape(const std::filesystem::path& path) {
  const std::string name = path.string();
  const std::vector<char> bytes = read_whole_file(path, name);
  if (bytes.empty()) throw InputError::at(name, "", "empty file");
  const auto format = detect_format(bytes, path);
  if (!format) throw InputError::at(name, "", "unknown format (expected ply, stl, obj, off, xyz, pts, asc, txt, pcd)");
  return read_shape(bytes, *format, name);
}

ReadResult read_shape(std::span<const char> bytes, Format format, const std::string& name) {
  if (bytes.empty()) throw InputError::at(name, "", "empty file");
  ReadResult result = [&] {
    switch (format) {
      case Format::Ply: return io::read_ply(bytes, name);
      case Format::Stl: return io::read_stl(bytes, name);
      case Format::Obj: return io::read_obj(bytes, name);
      case Format::Off: return io::read_off(bytes, name);
      case Format::Xyz: return io::read_xyz(bytes, name);
      case Format::Pcd: break;
    }
    return io::read_pcd(bytes, name);
  }();
  result.info.format = format;
  return result;
}

}  // namespace scanfit
