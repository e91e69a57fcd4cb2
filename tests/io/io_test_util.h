#pragma once
// Helpers shared by the io tests: temporary folders, binary fixture builders, error checks.

#include <gtest/gtest.h>

#include <atomic>
#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <string>
#include <string_view>
#include <unistd.h>

#include "scanfit/core/errors.h"
#include "scanfit/io/read.h"

namespace scanfit::test {

//! A fresh folder, removed with everything in it at the end of the test.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    path_ = std::filesystem::temp_directory_path() /
            ("scanfit_io_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline void write_file(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline ReadResult read_bytes(std::string_view bytes, Format format, const std::string& name) {
  return read_shape(std::span<const char>(bytes.data(), bytes.size()), format, name);
}

//! Appends binary scalars in a chosen byte order (for hand-built fixtures).
class Bytes {
 public:
  explicit Bytes(std::endian order = std::endian::little) : order_(order) {}
  template <class T>
  Bytes& put(T value) {
    char raw[sizeof(T)];
    std::memcpy(raw, &value, sizeof(T));
    if (order_ != std::endian::native)
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(raw[i], raw[sizeof(T) - 1 - i]);
    text_.append(raw, sizeof(T));
    return *this;
  }
  Bytes& text(std::string_view s) {
    text_ += s;
    return *this;
  }
  const std::string& str() const { return text_; }

 private:
  std::endian order_;
  std::string text_;
};

//! Success when `fn` throws an InputError whose message contains every piece.
inline testing::AssertionResult fails_with(const std::function<void()>& fn, std::initializer_list<std::string_view> pieces) {
  try {
    fn();
  } catch (const InputError& error) {
    const std::string message = error.what();
    for (const std::string_view piece : pieces)
      if (message.find(piece) == std::string::npos)
        return testing::AssertionFailure() << "message '" << message << "' lacks '" << piece << "'";
    if (message.find('\n') != std::string::npos) return testing::AssertionFailure() << "message spans lines: " << message;
    return testing::AssertionSuccess() << message;
  } catch (const std::exception& other) {
    return testing::AssertionFailure() << "threw a non-InputError: " << other.what();
  }
  return testing::AssertionFailure() << "did not throw";
}

//! Reading `text` as `format` fails with an InputError naming `name` and every piece.
inline testing::AssertionResult read_fails(std::string_view text, Format format, const std::string& name,
                                           std::initializer_list<std::string_view> pieces) {
  const auto result = fails_with([&] { read_bytes(text, format, name); }, pieces);
  if (!result) return result;
  return fails_with([&] { read_bytes(text, format, name); }, {std::string_view(name)});
}

}  // namespace scanfit::test
