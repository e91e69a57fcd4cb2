#include "io/lzf.h"

#include <cstring>

namespace scanfit::io {

// The LZF format (Marc Lehmann's liblzf): a control byte below 32 starts a literal run of
// ctrl + 1 bytes; otherwise its top 3 bits are a length (7 means "add the next byte") and its low
// 5 bits with the next byte are a back offset; the match length is that length + 2.
bool lzf_decompress(std::span<const unsigned char> in, std::span<unsigned char> out) {
  std::size_t ip = 0;
  std::size_t op = 0;
  while (ip < in.size()) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {
      const std::size_t length = ctrl + 1;
      if (length > in.size() - ip || length > out.size() - op) return false;
      std::memcpy(out.data() + op, in.data() + ip, length);
      ip += length;
      op += length;
      continue;
    }
    std::size_t length = ctrl >> 5;
    if (length == 7) {
      if (ip >= in.size()) return false;
      length += in[ip++];
    }
    if (ip >= in.size()) return false;
    const std::size_t offset = ((static_cast<std::size_t>(ctrl & 0x1f) << 8) | in[ip++]) + 1;
    length += 2;
    if (offset > op || length > out.size() - op) return false;
    // Byte by byte: the match may overlap the bytes it produces (a run).
    for (std::size_t i = 0; i < length; ++i, ++op) out[op] = out[op - offset];
  }
  return op == out.size();
}

}  // namespace scanfit::io
