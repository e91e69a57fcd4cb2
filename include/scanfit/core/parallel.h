#pragma once
//! \file
//! \brief The one parallel loop of scanfit, over oneTBB, and the process-wide thread limit.

#include <cstddef>
#include <memory>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace scanfit {

//! \brief Calls `fn(i)` for every i in [0, n) in parallel. Each index must write only its own slots,
//! so results do not depend on the thread count.
template <class Fn>
void parallel_for(std::size_t n, Fn&& fn, std::size_t grain = 256) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) fn(i);
  });
}

//! \brief Calls `fn(begin, end)` over contiguous chunks of [0, n); for loops that keep per-chunk scratch.
template <class Fn>
void parallel_for_chunks(std::size_t n, Fn&& fn, std::size_t grain = 256) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                    [&](const tbb::blocked_range<std::size_t>& r) { fn(r.begin(), r.end()); });
}

//! \brief Holds a process-wide limit on worker threads while it lives (0 = all cores).
class ThreadLimit {
 public:
  explicit ThreadLimit(std::size_t threads);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;

  //! \brief The number of threads in force.
  static std::size_t current();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace scanfit
