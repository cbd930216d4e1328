/// @file
/// @brief parallel_for: split an index range over a few std::threads (private to geometry).
#pragma once

#include <algorithm>
#include <exception>
#include <thread>
#include <vector>

namespace gears::detail {

/// Calls fn(begin, end) on disjoint contiguous chunks of [0, n), on at most two threads (the
/// machines have two cores, shared), and only when each thread gets at least min_chunk items:
/// thread start-up costs tens of microseconds. Rethrows the first exception of a worker.
template <typename Fn>
void parallel_for(long n, long min_chunk, Fn&& fn) {
  const long hw = std::max(1L, static_cast<long>(std::thread::hardware_concurrency()));
  const long threads = std::min({2L, hw, std::max(1L, n / std::max(1L, min_chunk))});
  if (threads <= 1) {
    if (n > 0) fn(0L, n);
    return;
  }
  std::vector<std::exception_ptr> errors(static_cast<size_t>(threads));
  std::vector<std::thread> pool;
  const long chunk = (n + threads - 1) / threads;
  for (long t = 0; t < threads; ++t) {
    const long b = t * chunk, e = std::min(n, b + chunk);
    pool.emplace_back([&, t, b, e] {
      try {
        if (b < e) fn(b, e);
      } catch (...) {
        errors[static_cast<size_t>(t)] = std::current_exception();
      }
    });
  }
  for (auto& th : pool) th.join();
  for (auto& err : errors) {
    if (err) std::rethrow_exception(err);
  }
}

}  // namespace gears::detail
