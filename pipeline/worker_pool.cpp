#include "pipeline/worker_pool.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

#include "pipeline/commands.h"

namespace mrloc {

int PoolSize(int requested, long n) {
  return static_cast<int>(std::clamp<long>(n, 1, WorkerThreads(requested)));
}

std::vector<PoolFailure> ParallelFor(long n, int jobs, OnError policy,
                                     const std::function<void(long, int)>& work, const PoolCallbacks& callbacks) {
  std::atomic<long> next{0};
  long done = 0;
  std::mutex mu;
  std::exception_ptr first_error;
  std::vector<PoolFailure> failures;
  auto run = [&](int worker) {
    for (;;) {
      const long i = next++;
      if (i >= n) return;
      std::exception_ptr error;
      std::string what;
      try {
        work(i, worker);
      } catch (const std::exception& e) {
        error = std::current_exception();
        what = e.what();
      } catch (...) {
        error = std::current_exception();
        what = "unknown exception";
      }
      std::lock_guard<std::mutex> lock(mu);
      if (error && policy == OnError::kStop) {
        if (!first_error) first_error = error;
        next = n;
        return;
      }
      if (error) {
        failures.push_back({i, what});
        if (callbacks.on_failure) callbacks.on_failure(i, what);
      }
      ++done;
      if (callbacks.on_done) callbacks.on_done(done);
    }
  };
  const int threads = PoolSize(jobs, n);
  std::vector<std::thread> pool;
  for (int w = 1; w < threads; ++w) pool.emplace_back(run, w);
  run(0);
  for (auto& t : pool) t.join();
  if (first_error) std::rethrow_exception(first_error);
  std::sort(failures.begin(), failures.end(), [](const PoolFailure& a, const PoolFailure& b) { return a.index < b.index; });
  return failures;
}

}  // namespace mrloc
