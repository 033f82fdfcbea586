// The fork-join helpers of src/common/parallel.hpp: every item once, the caller's results whatever
// the thread count, and exceptions carried back to the caller.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include "../../src/common/parallel.hpp"

namespace planemap {
namespace {

TEST(Parallel, ThreadCountZeroMeansAllCores) {
  EXPECT_EQ(parallel::thread_count(3), 3);
  EXPECT_GE(parallel::thread_count(0), 1);
  EXPECT_EQ(parallel::thread_count(0), std::max(1, static_cast<int>(std::thread::hardware_concurrency())));
}

TEST(Parallel, EveryIndexRunsOnceForAnyThreadCount) {
  for (const int threads : {1, 2, 3, 8}) {
    for (const std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{2}, std::size_t{1000}}) {
      std::vector<std::atomic<int>> runs(n);
      parallel::for_each_index(n, threads, [&](std::size_t i) { runs[i].fetch_add(1); });
      for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(runs[i].load(), 1) << threads << " threads, n " << n << ", item " << i;
    }
  }
}

TEST(Parallel, ItemsRunOnSeveralThreadsWhenAsked) {
  std::atomic<int> inside{0}, most{0};
  parallel::for_each_index(64, 2, [&](std::size_t) {
    const int now = inside.fetch_add(1) + 1;
    for (int seen = most.load(); now > seen && !most.compare_exchange_weak(seen, now);) {
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    inside.fetch_sub(1);
  });
  EXPECT_EQ(most.load(), 2);
}

TEST(Parallel, AnItemsExceptionReachesTheCaller) {
  for (const int threads : {1, 2, 4}) {
    std::atomic<int> started{0};
    EXPECT_THROW(parallel::for_each_index(100, threads,
                                          [&](std::size_t i) {
                                            started.fetch_add(1);
                                            if (i == 5) throw std::runtime_error("item 5");
                                          }),
                 std::runtime_error)
        << threads;
    EXPECT_LT(started.load(), 100 + threads) << threads;
  }
}

TEST(Parallel, InvokeBothRunsBothAndRethrowsEither) {
  for (const int threads : {1, 2}) {
    int a = 0, b = 0;
    parallel::invoke_both(threads, [&] { a = 1; }, [&] { b = 2; });
    EXPECT_EQ(a + b, 3) << threads;
    bool second_ran = false;
    EXPECT_THROW(parallel::invoke_both(
                     threads, [] { throw std::invalid_argument("first"); }, [&] { second_ran = true; }),
                 std::invalid_argument);
    if (threads >= 2) {
      EXPECT_TRUE(second_ran);  // joined before the first's exception leaves
    }
    bool first_ran = false;
    EXPECT_THROW(parallel::invoke_both(
                     threads, [&] { first_ran = true; }, [] { throw std::out_of_range("second"); }),
                 std::out_of_range);
    EXPECT_TRUE(first_ran) << threads;
  }
}

}  // namespace
}  // namespace planemap
