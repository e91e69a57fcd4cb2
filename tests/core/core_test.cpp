#include <atomic>
#include <numeric>
#include <type_traits>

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

TEST(InputError, NamesParameterAndRange) {
  EXPECT_STREQ(InputError::parameter("smooth", "order", "1 to 4", 5).what(), "smooth: order must be 1 to 4, not 5");
  EXPECT_STREQ(InputError::parameter("generate", "outliers", "0 to 1", 1.5).what(),
               "generate: outliers must be 0 to 1, not 1.5");
  EXPECT_STREQ(InputError::parameter("generate", "points", "at most 100,000,000", 2e8).what(),
               "generate: points must be at most 100,000,000, not 200000000");
}

// A caller catching scanfit::Error sees every failure the library reports, and only those.
TEST(Error, EveryKindIsAnError) {
  const auto caught_as_error = [](auto thrown) {
    try {
      throw thrown;
    } catch (const Error& e) {
      return std::string(e.what()) == "what";
    } catch (...) {
      return false;
    }
  };
  EXPECT_TRUE(caught_as_error(Error("what")));
  EXPECT_TRUE(caught_as_error(InputError("what")));
  EXPECT_TRUE(caught_as_error(FitError("what")));
  EXPECT_TRUE(caught_as_error(TopologyError("what")));
  EXPECT_FALSE(caught_as_error(std::runtime_error("what")));
  static_assert(std::is_base_of_v<std::runtime_error, Error>);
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
