#pragma once
// Fork-join helpers for stages whose work items are independent. Each item writes its own slot of
// the output, so results never depend on the number of threads; only the wall time does.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

namespace planemap::parallel {

/// The threads to use for @p requested: itself when > 0, all cores for 0 (at least 1).
inline int thread_count(int requested) {
  if (requested > 0) return requested;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

/// Runs @p fn(i) for every i in [0, n) on up to @p threads threads, the caller's among them. Items
/// are handed out one at a time, since their costs differ widely (a facade against a sign). The
/// first exception an item throws stops the others from starting new items and is rethrown here.
/// @note A thread the system refuses to start is no error: the threads that did start do its share.
template <class Fn>
void for_each_index(std::size_t n, int threads, const Fn& fn) {
  const std::size_t workers = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(threads, 1)));
  if (workers <= 1) {
    for (std::size_t i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto work = [&] {
    while (!failed.load(std::memory_order_relaxed)) {
      const std::size_t i = next.fetch_add(1, std::memory_order_relaxed);
      if (i >= n) return;
      try {
        fn(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed.store(true, std::memory_order_relaxed);
      }
    }
  };
  std::vector<std::thread> helpers;
  helpers.reserve(workers - 1);
  for (std::size_t k = 1; k < workers; ++k) {
    try {
      helpers.emplace_back(work);
    } catch (const std::system_error&) {
      break;
    }
  }
  work();
  for (std::thread& helper : helpers) helper.join();
  if (error) std::rethrow_exception(error);
}

/// Runs @p first and @p second, side by side when @p threads >= 2 (@p second on a new thread): an
/// exception of either is rethrown once both have finished. Else one after the other, and an
/// exception of @p first skips @p second.
template <class First, class Second>
void invoke_both(int threads, const First& first, const Second& second) {
  if (threads < 2) {
    first();
    second();
    return;
  }
  std::exception_ptr second_error;
  std::thread other;
  try {
    other = std::thread([&] {
      try {
        second();
      } catch (...) {
        second_error = std::current_exception();
      }
    });
  } catch (const std::system_error&) {  // no thread to be had: one after the other
    first();
    second();
    return;
  }
  try {
    first();
  } catch (...) {
    other.join();
    throw;
  }
  other.join();
  if (second_error) std::rethrow_exception(second_error);
}

}  // namespace planemap::parallel
