#include "scanfit/core/errors.h"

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

}  // namespace scanfit
