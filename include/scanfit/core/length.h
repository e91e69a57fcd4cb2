#pragma once
//! \file
//! \brief A length in model units or in multiples of the mean point spacing (`3x`), as every length
//! option of the CLI and every length keyword of the Python module takes it (CLI.md, "Units").

#include <string_view>

namespace scanfit {

struct Length {
  double value = 0.0;     //!< model units, or spacings when `relative`
  bool relative = false;  //!< a multiple of the mean spacing
  double resolve(double spacing) const { return relative ? value * spacing : value; }
};

//! \brief "0.5" (model units) or "3x" / "3X" (three mean spacings).
//! \throw InputError for anything else, or a negative or non-finite value; the message quotes `text`.
Length parse_length(std::string_view text);

}  // namespace scanfit
