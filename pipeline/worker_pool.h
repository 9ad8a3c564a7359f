// The one worker pool of mrloc: detection over frames, estimator runs in process, and batch's
// (trial, variant, estimator) runs. Items are handed out in index order to `PoolSize` threads,
// the calling thread among them (worker 0).
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace mrloc {

enum class OnError {
  kStop,     // the first exception stops handing out items and is rethrown once all threads are done
  kCollect,  // each exception is recorded and the other items go on
};

struct PoolFailure {
  long index = 0;
  std::string what;
};

struct PoolCallbacks {
  std::function<void(long done)> on_done;                            // after each item, under the lock
  std::function<void(long index, const std::string& what)> on_failure;  // kCollect, under the lock
};

// Threads for `n` items when `requested` were asked for (0 = every core): 1..n.
int PoolSize(int requested, long n);

// Runs work(i, worker) for i in [0, n), worker in [0, PoolSize(jobs, n)). With kCollect, returns
// the failures in index order; with kStop, returns nothing or throws the first failure.
std::vector<PoolFailure> ParallelFor(long n, int jobs, OnError policy,
                                     const std::function<void(long index, int worker)>& work,
                                     const PoolCallbacks& callbacks = {});

}  // namespace mrloc
