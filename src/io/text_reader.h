#pragma once
//! \file
//! \brief Private: a line/token scanner over a memory buffer that tracks line numbers, and strict
//! number parsing with std::from_chars, shared by the text readers (PLY ascii, OBJ, OFF, XYZ, PCD,
//! STL ascii).

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <vector>

#include "scanfit/core/errors.h"

namespace scanfit::io {

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

//! Scans `text` either line by line or token by token (the two may be mixed); `line()` is the
//! 1-based number of the line holding the last returned line or token, for error messages.
class TextReader {
 public:
  //! `first_line` numbers the first line of `text` when it starts inside a file (PLY ascii body).
  explicit TextReader(std::span<const char> text, std::uint64_t first_line = 1)
      : pos_(text.data()), end_(text.data() + text.size()), line_at_pos_(first_line) {}

  bool at_end() const { return pos_ == end_; }
  std::uint64_t line() const { return line_; }
  const char* position() const { return pos_; }
  std::size_t remaining() const { return static_cast<std::size_t>(end_ - pos_); }

  //! Next line without its "\n" or "\r\n"; false at the end of the text.
  bool next_line(std::string_view& line) {
    if (pos_ == end_) return false;
    line_ = line_at_pos_;
    const char* newline = static_cast<const char*>(std::memchr(pos_, '\n', remaining()));
    const char* stop = newline ? newline : end_;
    line = std::string_view(pos_, static_cast<std::size_t>(stop - pos_));
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = newline ? newline + 1 : end_;
    ++line_at_pos_;
    return true;
  }

  //! Next whitespace-separated token, crossing line ends; empty at the end of the text.
  std::string_view next_token() {
    while (pos_ != end_ && is_space(*pos_)) {
      if (*pos_ == '\n') ++line_at_pos_;
      ++pos_;
    }
    line_ = line_at_pos_;
    const char* start = pos_;
    while (pos_ != end_ && !is_space(*pos_)) ++pos_;
    return std::string_view(start, static_cast<std::size_t>(pos_ - start));
  }

 private:
  const char* pos_;
  const char* end_;
  std::uint64_t line_ = 0;
  std::uint64_t line_at_pos_;
};

//! Removes a trailing "# comment" and surrounding blanks.
inline std::string_view strip_comment(std::string_view line) {
  if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
  while (!line.empty() && is_space(line.back())) line.remove_suffix(1);
  while (!line.empty() && is_space(line.front())) line.remove_prefix(1);
  return line;
}

//! Splits `line` into `fields` (reused between calls to avoid per-line allocation) at blanks, and
//! at commas too when `commas` is set; runs of separators count as one.
inline void split_fields(std::string_view line, std::vector<std::string_view>& fields, bool commas = false) {
  fields.clear();
  std::size_t i = 0;
  const auto separator = [&](char c) { return is_space(c) || (commas && c == ','); };
  while (i < line.size()) {
    while (i < line.size() && separator(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !separator(line[i])) ++i;
    if (i > start) fields.push_back(line.substr(start, i - start));
  }
}

//! Parses the whole token as T (integer or floating point; a leading '+' is accepted). Floating
//! point accepts "nan" and "inf" like from_chars: callers that need finite values check.
template <class T>
bool parse_number(std::string_view token, T& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const char* end = token.data() + token.size();
  std::from_chars_result result;
  if constexpr (std::is_floating_point_v<T>) {
    result = std::from_chars(token.data(), end, value, std::chars_format::general);
  } else {
    result = std::from_chars(token.data(), end, value);
  }
  return result.ec == std::errc() && result.ptr == end;
}

//! The token as shown in an error message: quoted and cut to a readable length.
inline std::string quote_token(std::string_view token) {
  constexpr std::size_t k_max_shown = 24;  // enough to recognise a number, short enough for one line
  if (token.empty()) return "end of line";
  std::string shown(token.substr(0, k_max_shown));
  if (token.size() > k_max_shown) shown += "...";
  return "'" + shown + "'";
}

//! `token` as T, or an InputError at `line` naming what was expected.
template <class T>
T number_at(std::string_view token, const std::string& name, std::uint64_t line, std::string_view what = "a number") {
  T value{};
  if (!parse_number(token, value))
    throw InputError::at_line(name, line, "expected " + std::string(what) + ", got " + quote_token(token));
  return value;
}

//! A finite coordinate (float, or double where the reader keeps the text's precision), or an
//! InputError at `line`.
template <class T = float>
T coordinate_at(std::string_view token, const std::string& name, std::uint64_t line) {
  const T value = number_at<T>(token, name, line, "a coordinate");
  if (!std::isfinite(value)) throw InputError::at_line(name, line, "non-finite coordinate " + quote_token(token));
  return value;
}

}  // namespace scanfit::io
