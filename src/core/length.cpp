#include "scanfit/core/length.h"

#include <charconv>
#include <cmath>
#include <string>

#include "scanfit/core/errors.h"

namespace scanfit {

Length parse_length(std::string_view text) {
  Length length;
  std::string_view number = text;
  if (!number.empty() && (number.back() == 'x' || number.back() == 'X')) {
    length.relative = true;
    number.remove_suffix(1);
  }
  double value = 0.0;
  const auto [end, error] = std::from_chars(number.data(), number.data() + number.size(), value);
  if (number.empty() || error != std::errc() || end != number.data() + number.size() || !std::isfinite(value) ||
      value < 0.0)
    throw InputError("'" + std::string(text) +
                     "' is not a length: give model units (0.5) or a multiple of the spacing (3x)");
  length.value = value;
  return length;
}

}  // namespace scanfit
