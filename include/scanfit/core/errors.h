#pragma once
//! \file
//! \brief The small exception hierarchy of scanfit: one base, three kinds under it.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace scanfit {

//! \brief Every failure scanfit reports; catch it to handle them all.
//! Thrown as itself only when the environment fails (a system library or an OpenGL feature missing);
//! failures of the caller's data or parameters are one of the kinds below.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

//! \brief A bad input file or value. The message names the file and the place:
//! `scan.ply: line 12: expected 3 coordinates` or `scan.ply: byte 4096: truncated vertex data`;
//! for a parameter, the function, the parameter and its range: `smooth: order must be 1 to 4, not 5`.
class InputError : public Error {
 public:
  using Error::Error;

  //! \brief `file: where: what`; `where` may be empty.
  static InputError at(const std::string& file, const std::string& where, const std::string& what);
  static InputError at_line(const std::string& file, std::uint64_t line, const std::string& what);
  static InputError at_byte(const std::string& file, std::uint64_t byte, const std::string& what);
  //! \brief `function: name must be range, not value`, for a parameter outside its range.
  static InputError parameter(std::string_view function, std::string_view name, std::string_view range, double value);
};

//! \brief A fit that cannot be computed (too few points, degenerate configuration).
class FitError : public Error {
 public:
  using Error::Error;
};

//! \brief Connectivity that an algorithm cannot work with (e.g. a face referring to a missing vertex).
class TopologyError : public Error {
 public:
  using Error::Error;
};

}  // namespace scanfit
