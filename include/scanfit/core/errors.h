#pragma once
//! \file
//! \brief The small exception hierarchy of scanfit.

#include <cstdint>
#include <stdexcept>
#include <string>

namespace scanfit {

//! \brief A bad input file or value. The message names the file and the place:
//! `scan.ply: line 12: expected 3 coordinates` or `scan.ply: byte 4096: truncated vertex data`.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;

  //! \brief `file: where: what`; `where` may be empty.
  static InputError at(const std::string& file, const std::string& where, const std::string& what);
  static InputError at_line(const std::string& file, std::uint64_t line, const std::string& what);
  static InputError at_byte(const std::string& file, std::uint64_t byte, const std::string& what);
};

//! \brief A fit that cannot be computed (too few points, degenerate configuration).
class FitError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

//! \brief Connectivity that an algorithm cannot work with (e.g. a face referring to a missing vertex).
class TopologyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace scanfit
