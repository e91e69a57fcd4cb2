#pragma once
//! \file
//! \brief Private: LZF decompression (the codec of PCD `DATA binary_compressed`), over liblzf.

#include <cstddef>
#include <span>

namespace scanfit::io {

//! Decompresses `in` into `out`, which must be filled exactly. Returns false on a malformed
//! stream (a back reference before the start, a run past either end) or a size mismatch.
bool lzf_decompress(std::span<const unsigned char> in, std::span<unsigned char> out);

}  // namespace scanfit::io
