#include "scanfit/io/write.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <system_error>

#include "io/readers.h"
#include "scanfit/core/errors.h"

namespace scanfit {
namespace {

// Writes `bytes` to a temporary file beside `path`, then renames it over `path`, so that readers
// never see a partial file. The temporary is removed on any failure.
void write_atomically(const std::filesystem::path& path, std::string_view bytes) {
  const std::string name = path.string();
  std::filesystem::path temporary = path;
  temporary += ".tmp-" + std::to_string(::getpid());
  std::FILE* file = std::fopen(temporary.c_str(), "wb");
  if (!file) throw InputError::at(name, "", std::string("cannot write: ") + std::strerror(errno));
  const bool written = std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size();
  const int write_errno = errno;
  const bool closed = std::fclose(file) == 0;
  std::error_code error;
  if (!written || !closed) {
    std::filesystem::remove(temporary, error);
    throw InputError::at(name, "", std::string("cannot write: ") + std::strerror(written ? errno : write_errno));
  }
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw InputError::at(name, "", "cannot write: " + error.message());
  }
}

// The encoders index arrays by these sizes, so a shape breaking them must not reach them.
void check_invariants(const Shape& shape, const std::string& name) {
  const std::size_t n = shape.size();
  if (!shape.normals.empty() && shape.normals.size() != n)
    throw InputError::at(name, "", "cannot write: " + std::to_string(shape.normals.size()) + " normals for " +
                                       std::to_string(n) + " points");
  for (const Attribute& attribute : shape.attributes)
    if (attribute.size() != n)
      throw InputError::at(name, "", "cannot write: attribute '" + attribute.name() + "' has " +
                                         std::to_string(attribute.size()) + " values for " + std::to_string(n) +
                                         " points");
  for (const Triangle& t : shape.triangles)
    if (t[0] >= n || t[1] >= n || t[2] >= n)
      throw InputError::at(name, "", "cannot write: triangle index out of range");
}

}  // namespace

void write_shape(const Shape& shape, const std::filesystem::path& path, const WriteOptions& options) {
  const std::string name = path.string();
  check_invariants(shape, name);
  const Format format = options.format.value_or(format_from_extension(path).value_or(Format::Ply));
  std::string bytes;
  switch (format) {
    case Format::Ply: bytes = io::encode_ply(shape, options.ascii, name); break;
    case Format::Stl: bytes = io::encode_stl(shape, name); break;
    case Format::Obj: bytes = io::encode_obj(shape); break;
    case Format::Off: bytes = io::encode_off(shape); break;
    case Format::Xyz: bytes = io::encode_xyz(shape); break;
    case Format::Pcd: throw InputError::at(name, "", "writing PCD is not supported (use .ply)");
  }
  write_atomically(path, bytes);
}

void write_text_file(const std::filesystem::path& path, const std::string& text) { write_atomically(path, text); }

}  // namespace scanfit
