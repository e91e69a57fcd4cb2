#include "fuzz_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return scanfit::fuzz::read_as(data, size, scanfit::Format::Ply);
}
