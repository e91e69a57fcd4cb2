#pragma once
// A tiny built-in 5 x 7 bitmap font for legends (digits, lower-case letters, a little punctuation):
// pictures carry their numbers without a font library.

#include <array>
#include <cstdint>
#include <string_view>

#include "scanfit/render/image.h"

namespace scanfit::render_detail {

inline constexpr int k_glyph_width = 5;
inline constexpr int k_glyph_height = 7;

//! Rows of a glyph, top first, bit 4 the leftmost pixel; upper case is drawn as lower case and an
//! unknown character as a box.
std::array<std::uint8_t, k_glyph_height> glyph(char c);

//! Draws `text` with its top-left corner at (x, y), each font pixel `size` x `size` image pixels;
//! clipped to the image. Returns the width drawn, pixels.
int draw_text(Image& image, int x, int y, std::string_view text, int size, const std::array<std::uint8_t, 3>& colour);

//! Width of `text` in image pixels (one pixel column between glyphs).
inline int text_width(std::string_view text, int size) {
  return text.empty() ? 0 : static_cast<int>(text.size()) * (k_glyph_width + 1) * size - size;
}

}  // namespace scanfit::render_detail
