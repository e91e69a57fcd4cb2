#include "scanfit/core/errors.h"

#include <fmt/format.h>

namespace scanfit {

InputError InputError::at(const std::string& file, const std::string& where, const std::string& what) {
  std::string message = file.empty() ? std::string("<input>") : file;
  if (!where.empty()) message.append(": ").append(where);
  message.append(": ").append(what);
  return InputError(message);
}

InputError InputError::at_line(const std::string& file, std::uint64_t line, const std::string& what) {
  return at(file, "line " + std::to_string(line), what);
}

InputError InputError::at_byte(const std::string& file, std::uint64_t byte, const std::string& what) {
  return at(file, "byte " + std::to_string(byte), what);
}

InputError InputError::parameter(std::string_view function, std::string_view name, std::string_view range, double value) {
  // %g with 15 digits: counts print whole (200000000, not 2e+08), fractions short (0.1, not 0.100000).
  return InputError(fmt::format("{}: {} must be {}, not {:.15g}", function, name, range, value));
}

}  // namespace scanfit
