#include "io/lzf.h"

#include <lzf.h>

namespace scanfit::io {

// liblzf checks every back reference and both buffer ends (CHECK_INPUT is on in Debian's build), so
// a malformed stream returns 0 rather than reading or writing out of bounds.
bool lzf_decompress(std::span<const unsigned char> in, std::span<unsigned char> out) {
  if (in.empty() || out.empty()) return in.empty() && out.empty();
  const unsigned int produced = ::lzf_decompress(in.data(), static_cast<unsigned int>(in.size()), out.data(),
                                                 static_cast<unsigned int>(out.size()));
  return produced == out.size();
}

}  // namespace scanfit::io
