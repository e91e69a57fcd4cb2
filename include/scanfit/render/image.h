#pragma once
//! \file
//! \brief An 8-bit RGB picture and its PNG file (libpng), written atomically.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace scanfit {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  //!< 3 bytes per pixel, row-major from the top-left

  Image() = default;
  Image(int w, int h, std::uint8_t grey = 0) : width(w), height(h), rgb(static_cast<std::size_t>(w) * h * 3, grey) {}
  std::uint8_t* at(int x, int y) { return rgb.data() + (static_cast<std::size_t>(y) * width + x) * 3; }
  const std::uint8_t* at(int x, int y) const { return rgb.data() + (static_cast<std::size_t>(y) * width + x) * 3; }
};

//! \brief The PNG encoding of an image (8-bit RGB, default compression).
//! \throw Error if libpng fails, std::bad_alloc if it cannot allocate.
std::string encode_png(const Image& image);

//! \brief Writes the image as PNG: a temporary file beside `path`, then renamed over it.
//! \throw InputError naming the path when it cannot be written.
void write_png(const Image& image, const std::filesystem::path& path);

//! \brief Reads an 8-bit RGB or RGBA PNG (tests check what was written).
//! \throw InputError naming the path for a missing or malformed file.
Image read_png(const std::filesystem::path& path);

}  // namespace scanfit
