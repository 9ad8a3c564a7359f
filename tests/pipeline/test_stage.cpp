// The stage runner (cached, forced, interrupted) and the worker pool's two policies.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>

#include "common/test_util.h"
#include "pipeline/stage.h"
#include "pipeline/worker_pool.h"

namespace mrloc {
namespace {

using test::TempDir;

TEST(StageRunner, CachedStageIsSkippedAndReportsItsWarningsAgain) {
  TempDir d;
  std::vector<StageStatus> stages;
  std::vector<std::string> warnings;
  int runs = 0;
  auto body = [&](std::vector<std::string>& w) {
    ++runs;
    w.push_back("a warning");
  };
  {
    StageRunner r(false, &stages, &warnings, nullptr);
    EXPECT_FALSE(r.Cached("s", d / "s", "fp1", body));
    EXPECT_TRUE(r.Cached("s", d / "s", "fp1", body));
    EXPECT_FALSE(r.Cached("s", d / "s", "fp2", body));  // inputs changed
    EXPECT_FALSE(r.Cached("s", d / "s", "fp2", body, [] { return false; }));  // an output is gone
  }
  EXPECT_EQ(runs, 3);
  EXPECT_EQ(warnings, std::vector<std::string>(4, "a warning"));
  ASSERT_EQ(stages.size(), 4u);
  EXPECT_TRUE(stages[1].cached);
  StageRunner forced(true, &stages, &warnings, nullptr);
  EXPECT_FALSE(forced.Cached("s", d / "s", "fp2", body));
  EXPECT_EQ(runs, 4);
}

TEST(StageRunner, InterruptedStageRunsAgain) {
  TempDir d;
  std::vector<StageStatus> stages;
  std::vector<std::string> warnings;
  StageRunner r(false, &stages, &warnings, nullptr);
  EXPECT_THROW(r.Cached("s", d / "s", "fp", [](std::vector<std::string>&) { throw std::runtime_error("killed"); }),
               std::runtime_error);
  bool ran = false;
  EXPECT_FALSE(r.Cached("s", d / "s", "fp", [&](std::vector<std::string>&) { ran = true; }));
  EXPECT_TRUE(ran);
}

TEST(Fingerprint, ChangesWithContentOrder) {
  EXPECT_EQ(Fingerprint().Add("a").Add("b").Hex(), Fingerprint().Add("a").Add("b").Hex());
  EXPECT_NE(Fingerprint().Add("a").Add("b").Hex(), Fingerprint().Add("ab").Hex());
  EXPECT_NE(Fingerprint().Add("a").Add("b").Hex(), Fingerprint().Add("b").Add("a").Hex());
}

TEST(WorkerPool, EveryItemRunsOnceOnEveryThreadCount) {
  for (int jobs : {1, 2, 5}) {
    std::vector<std::atomic<int>> hits(37);
    long last_done = 0;
    ParallelFor(37, jobs, OnError::kStop, [&](long i, int worker) {
      EXPECT_LT(worker, PoolSize(jobs, 37));
      ++hits[i];
    }, {[&](long done) { last_done = done; }, {}});
    for (const auto& h : hits) EXPECT_EQ(h, 1);
    EXPECT_EQ(last_done, 37);
  }
  EXPECT_EQ(PoolSize(8, 3), 3);
  EXPECT_EQ(PoolSize(8, 0), 1);
}

TEST(WorkerPool, StopRethrowsTheFirstErrorAndHandsOutNoMore) {
  std::atomic<int> ran{0};
  EXPECT_THROW(ParallelFor(1000, 1, OnError::kStop, [&](long i, int) {
                 ++ran;
                 if (i == 3) throw std::invalid_argument("item 3");
               }),
               std::invalid_argument);
  EXPECT_EQ(ran, 4);  // one thread: items 0..3
}

TEST(WorkerPool, CollectRecordsEachFailureInIndexOrderAndRunsTheRest) {
  std::atomic<int> ran{0};
  std::vector<long> reported;
  const auto failures = ParallelFor(20, 3, OnError::kCollect, [&](long i, int) {
    ++ran;
    if (i % 7 == 0) throw std::runtime_error("bad " + std::to_string(i));
  }, {{}, [&](long i, const std::string&) { reported.push_back(i); }});
  EXPECT_EQ(ran, 20);
  ASSERT_EQ(failures.size(), 3u);
  EXPECT_EQ(failures[0].index, 0);
  EXPECT_EQ(failures[1].index, 7);
  EXPECT_EQ(failures[2].what, "bad 14");
  EXPECT_EQ(reported.size(), 3u);
}

}  // namespace
}  // namespace mrloc
