#pragma once
// Large per-point arrays backed by transparent huge pages (private to the library: src/ only).

#include <cstddef>
#include <cstdint>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace scanfit::detail {

// Asks the kernel to back the whole 2 MiB pages inside [data, data + bytes) with transparent huge
// pages. Where THP is "madvise" (many distributions' default) only advised memory gets them, and
// each first touch of a 4 KiB page is a page fault: about 10 us on the virtual machines we
// measure on, 0.12 s for a 48 MB array; a huge page takes one fault for 512. A hint: ignored
// where unsupported, and harmless on pages already touched.
inline void advise_huge_pages([[maybe_unused]] const void* data, [[maybe_unused]] std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t k_huge = std::uintptr_t{2} << 20;
  const auto begin = (reinterpret_cast<std::uintptr_t>(data) + k_huge - 1) & ~(k_huge - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(k_huge - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#endif
}

// n copies of `value`, their pages advised before they are first touched.
template <class T, class Vector = std::vector<T>>
Vector huge_page_vector(std::size_t n, const T& value) {
  Vector v;
  v.reserve(n);
  advise_huge_pages(v.data(), n * sizeof(T));
  v.resize(n, value);
  return v;
}

}  // namespace scanfit::detail
