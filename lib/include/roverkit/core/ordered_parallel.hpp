#pragma once
/// @file Independent tasks on several threads, their results taken in task order: what a batch
/// tool writes, logs and reports stays the same whatever the thread count. Exceptions behave as
/// in a plain loop: when task i throws, the results of the tasks before it are still taken, no
/// task after it is started, and the exception is rethrown once the tasks in flight have ended.

#include <algorithm>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

namespace roverkit {

/// Threads to use for `requested` (0: every core, at least 1).
inline int worker_count(int requested) {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

/// Runs `work(i)` for i in [0, n) on up to `jobs` threads (0: every core) and hands each result
/// to `take(i, result)` on the calling thread in increasing i. With one job nothing is spawned:
/// work(0), take(0), work(1), ... in turn. `work` must be safe to call concurrently.
template <class Work, class Take>
void ordered_parallel(std::size_t n, int jobs, Work&& work, Take&& take) {
  using Result = decltype(work(std::size_t{0}));
  const std::size_t threads =
      std::min<std::size_t>(static_cast<std::size_t>(worker_count(jobs)), n);
  if (threads <= 1) {
    for (std::size_t i = 0; i < n; ++i) take(i, work(i));
    return;
  }
  std::mutex mutex;
  std::condition_variable ready;
  std::vector<std::optional<Result>> results(n);
  std::vector<std::exception_ptr> errors(n);
  std::vector<bool> finished(n, false);
  std::size_t next_task = 0;
  std::size_t limit = n;  // no task at or after a failed one starts

  const auto worker = [&]() {
    for (;;) {
      std::size_t i = 0;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (next_task >= limit) return;
        i = next_task++;
      }
      std::optional<Result> r;
      std::exception_ptr e;
      try {
        r.emplace(work(i));
      } catch (...) {
        e = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (e) limit = std::min(limit, i + 1);
        results[i] = std::move(r);
        errors[i] = e;
        finished[i] = true;
      }
      ready.notify_all();
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(threads);
  for (std::size_t t = 0; t < threads; ++t) pool.emplace_back(worker);

  std::exception_ptr failure;
  for (std::size_t i = 0; i < n; ++i) {
    std::optional<Result> r;
    {
      std::unique_lock<std::mutex> lock(mutex);
      ready.wait(lock, [&] { return finished[i] || i >= limit; });
      if (!finished[i]) break;  // after a failed task: never started
      if (errors[i]) {
        failure = errors[i];
        break;
      }
      r = std::move(results[i]);
      results[i].reset();
    }
    try {
      take(i, std::move(*r));
    } catch (...) {
      failure = std::current_exception();
      std::lock_guard<std::mutex> lock(mutex);
      limit = std::min(limit, i + 1);
      break;
    }
  }
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace roverkit
