#pragma once
/// Work spread over threads, each taking the next item not yet taken.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace cellmap {

/// Runs fn(item, thread) for every item in [0, n) on up to `threads` threads (the caller one of
/// them, thread 0), each taking the next item not taken; rethrows the first error once all have
/// stopped (the others stop at their next item).
template <class Fn>
void parallelFor(std::size_t threads, std::size_t n, const Fn& fn) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto body = [&](std::size_t thread) {
    try {
      for (std::size_t i = next++; i < n && !failed; i = next++) fn(i, thread);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      failed = true;
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < std::min(threads, n); ++t) pool.emplace_back(body, t);
  body(0);
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace cellmap
