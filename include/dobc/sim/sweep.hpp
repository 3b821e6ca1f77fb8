#pragma once
/// @file
/// Parallel sweeps: N independent closed-loop runs (parameter or uncertainty sweeps,
/// Monte-Carlo runs) over the machine's cores with std::thread. `run(i)` must depend only on
/// i (give each run its own seed, e.g. seed = base + i): the results are then identical to the
/// serial loop `for i: out[i] = run(i)`, in index order, whatever the number of threads.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

#include "dobc/core/validate.hpp"

namespace dobc {
namespace sim {

/// Runs `run(i)` for i = 0..n-1 on `threads` threads (0: std::thread::hardware_concurrency())
/// and returns the results in index order. The first exception thrown by a run is rethrown
/// after all threads have joined. Without exceptions (DOBC_HAS_EXCEPTIONS == 0) an error in a
/// run goes to the error handler of core/error.hpp, which ends the program.
/// @param n       the number of runs
/// @param run     the run, callable as run(std::size_t i), its result default-constructible
/// @param threads the number of threads (0: std::thread::hardware_concurrency()), at most
///                1024; never more than n are started
/// @return the n results, out[i] = run(i)
/// @throws dobc::invalid_argument naming "threads" (> 1024); std::system_error when a thread
///         cannot be created (the threads already started are joined first); otherwise the
///         first exception thrown by a run (the remaining runs are not started)
template <class F>
auto sweep(std::size_t n, F run, unsigned threads = 0)
    -> std::vector<std::decay_t<std::invoke_result_t<F&, std::size_t>>> {
  using Result = std::decay_t<std::invoke_result_t<F&, std::size_t>>;
  validate::require(threads <= 1024, "threads", "must be <= 1024");
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, std::max<std::size_t>(n, 1)));
  std::vector<Result> out(n);
  if (threads <= 1) {
    for (std::size_t i = 0; i < n; ++i) out[i] = run(i);
    return out;
  }
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&]() {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= n) return;
#if DOBC_HAS_EXCEPTIONS
      try {
        out[i] = run(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next.store(n);
        return;
      }
#else
      out[i] = run(i);  // without exceptions a run cannot throw (errors go to the handler)
#endif
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(threads);
#if DOBC_HAS_EXCEPTIONS
  try {
    for (unsigned k = 0; k < threads; ++k) pool.emplace_back(worker);
  } catch (...) {
    // creating a thread failed (std::system_error): stop the workers that started, join
    // them (a joinable std::thread destroyed by the unwinding would call std::terminate),
    // then report the failure
    next.store(n);
    for (auto& th : pool) th.join();
    throw;
  }
#else
  // without exceptions a failure to create a thread ends the program (std::abort from the
  // standard library), as every other error does there
  for (unsigned k = 0; k < threads; ++k) pool.emplace_back(worker);
#endif
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
  return out;
}

}  // namespace sim
}  // namespace dobc
