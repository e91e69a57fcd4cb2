#include <atomic>
#include <numeric>

#include <gtest/gtest.h>

#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"

namespace scanfit {
namespace {

TEST(InputError, NamesFileAndPlace) {
  EXPECT_STREQ(InputError::at_line("scan.ply", 12, "expected 3 coordinates").what(),
               "scan.ply: line 12: expected 3 coordinates");
  EXPECT_STREQ(InputError::at_byte("a.stl", 84, "truncated").what(), "a.stl: byte 84: truncated");
  EXPECT_STREQ(InputError::at("a.off", "", "empty file").what(), "a.off: empty file");
}

TEST(Parallel, VisitsEveryIndexOnceUnderAnyThreadLimit) {
  for (const std::size_t threads : {1u, 2u, 0u}) {
    const ThreadLimit limit(threads);
    if (threads > 0) {
      EXPECT_EQ(ThreadLimit::current(), threads);
    }
    std::vector<int> hits(100000, 0);
    parallel_for(hits.size(), [&](std::size_t i) { hits[i] += 1; });
    EXPECT_EQ(std::accumulate(hits.begin(), hits.end(), 0), 100000);
    std::atomic<std::size_t> covered{0};
    parallel_for_chunks(hits.size(), [&](std::size_t begin, std::size_t end) { covered += end - begin; });
    EXPECT_EQ(covered.load(), hits.size());
  }
}

}  // namespace
}  // namespace scanfit
