#pragma once
//! \file
//! \brief Writing scans and meshes; every write is atomic (temporary file, then rename).

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "scanfit/geometry/shape.h"
#include "scanfit/io/format.h"

namespace scanfit {

struct WriteOptions {
  std::optional<Format> format;  //!< default: from the extension, PLY when it tells nothing
  bool ascii = false;            //!< PLY only: ascii instead of binary little endian
};

//! \brief Writes `shape` to `path`. PLY keeps every attribute column with its type; the other
//! formats keep what they can hold (positions, normals, faces).
//! \throw InputError when the path cannot be written or the format cannot hold the shape (e.g. STL
//! without triangles).
void write_shape(const Shape& shape, const std::filesystem::path& path, const WriteOptions& options = {});

//! \brief Has `write_to` write a temporary file beside `path`, then renames it over `path`: readers
//! never see a partial file, and the temporary is removed when `write_to` throws (for writers that
//! take a file name, such as OpenCASCADE's).
//! \throw InputError when the rename fails; what `write_to` throws
void replace_file(const std::filesystem::path& path, const std::function<void(const std::filesystem::path&)>& write_to);

//! \brief Writes `text` to `path` atomically (reports, JSON).
void write_text_file(const std::filesystem::path& path, const std::string& text);

//! \brief Removes the temporary files of the replace_file() calls in progress, from any thread.
//! Async-signal-safe (unlink only): a SIGINT or SIGTERM handler calls it and then ends the process,
//! so an interrupted write leaves the previous file as it was and no temporary beside it.
void remove_temporary_files() noexcept;

}  // namespace scanfit
