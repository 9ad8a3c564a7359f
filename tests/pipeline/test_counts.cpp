// What a distributed run computed and sent (pipeline/counts.h): per-robot totals, their CSV, and
// the batch's counts.csv with intervals over trials.
#include "pipeline/counts.h"

#include <gtest/gtest.h>

#include <functional>
#include <map>

#include "common/test_util.h"
#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"
#include "datasets/sim/simulator.h"
#include "estimate/common/error.h"
#include "pipeline/batch.h"
#include "pipeline/commands.h"

namespace mrloc {
namespace {

namespace fs = std::filesystem;

using test::ErrorOf;

TEST(Counts, CountRunSumsEachRobotsStepsAndTheTeamsIterations) {
  RunResult r;
  r.steps.resize(3);
  r.steps[0].sent = {{0, {2, 12}}, {1, {1, 6}}};
  r.steps[0].operations = {{0, 100}};
  const auto solve = [](int robot, int iterations, long linear_iterations) {
    SolveSummary s;
    s.robot = robot;
    s.iterations = iterations;
    s.linear_iterations = linear_iterations;
    return s;
  };
  r.steps[0].solves = {solve(0, 3, 40), solve(1, 2, 0)};
  r.steps[2].sent = {{1, {4, 30}}};
  r.steps[2].operations = {{1, 7}};
  r.steps[2].solves = {solve(0, 5, 2)};
  const auto c = CountRun(r);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].robot, 0);
  EXPECT_EQ(c[0].messages, 2);
  EXPECT_EQ(c[0].numbers, 12);
  EXPECT_EQ(c[0].operations, 100);
  EXPECT_EQ(c[1].messages, 5);
  EXPECT_EQ(c[1].numbers, 36);
  EXPECT_EQ(c[1].operations, 7);
  for (const RobotCounts& x : c) {
    EXPECT_EQ(x.steps, 3);
    EXPECT_EQ(x.solves, 3);
    EXPECT_EQ(x.iterations, 10);
    EXPECT_EQ(x.linear_iterations, 42);
  }
  // Not distributed: nothing to count. Distributed without operation counts: -1.
  EXPECT_TRUE(CountRun(RunResult{}).empty());
  r.steps[0].operations.clear();
  r.steps[2].operations.clear();
  EXPECT_EQ(CountRun(r)[0].operations, -1);
}

TEST(Counts, CsvRoundTripsAndRejectsWhatIsNotACount) {
  test::TempDir tmp;
  std::vector<RobotCounts> rows(2);
  rows[0] = {.robot = 0, .steps = 10, .solves = 2, .iterations = 9, .linear_iterations = 0, .messages = 5,
             .numbers = 30, .operations = 15600000000};  // past 2^31, as dmap's are
  rows[1] = {.robot = 3, .steps = 10, .solves = 2, .iterations = 9, .linear_iterations = 0, .messages = 1,
             .numbers = 6, .operations = -1};
  test::WriteText(tmp / "c.csv", CountsCsv(rows));
  const auto back = ReadCountsCsv(tmp / "c.csv");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].operations, 15600000000);
  EXPECT_EQ(back[1].robot, 3);
  EXPECT_EQ(back[1].operations, -1);
  EXPECT_EQ(CountsCsv(back), CountsCsv(rows));
  const std::string header = "robot,steps,solves,iterations,linear_iterations,messages,numbers,operations\n";
  test::WriteText(tmp / "bad.csv", header + "0,10,2,9,0,-5,30,\n");
  EXPECT_NE(ErrorOf([&] { ReadCountsCsv(tmp / "bad.csv"); }).find("bad.csv:2: messages must be a whole count"), std::string::npos);
  test::WriteText(tmp / "bad.csv", header + "0,10,2,9,0,5,3.5,\n");
  EXPECT_NE(ErrorOf([&] { ReadCountsCsv(tmp / "bad.csv"); }).find("bad.csv:2: numbers must be a whole count"), std::string::npos);
  test::WriteText(tmp / "bad.csv", header);
  EXPECT_NE(ErrorOf([&] { ReadCountsCsv(tmp / "bad.csv"); }).find("no robots"), std::string::npos);
}

TEST(Counts, SummaryIsTheMeanOverRobotsThenTrialsAndItsIntervalHoldsIt) {
  auto trial = [](long m0, long m1) {
    std::vector<RobotCounts> t(2);
    t[0] = {.robot = 0, .iterations = 4, .messages = m0, .numbers = 6 * m0};
    t[1] = {.robot = 1, .iterations = 4, .messages = m1, .numbers = 6 * m1};
    return t;
  };
  const std::vector<std::vector<RobotCounts>> trials{trial(1, 3), trial(5, 5), trial(2, 10)};
  const CountsSummary s = SummarizeCounts("as-is", "x", trials, 0, 1);
  EXPECT_EQ(s.trials, 3);
  std::map<std::string, CountsSummary::Quantity> q;
  for (const auto& x : s.quantities) q[x.name] = x;
  EXPECT_FALSE(q.count("operations"));  // none counted
  EXPECT_DOUBLE_EQ(q["messages"].mean, (2.0 + 5.0 + 6.0) / 3);
  EXPECT_DOUBLE_EQ(q["messages"].max_mean, (3.0 + 5.0 + 10.0) / 3);
  EXPECT_DOUBLE_EQ(q["numbers"].mean, 6 * (2.0 + 5.0 + 6.0) / 3);
  EXPECT_DOUBLE_EQ(q["iterations"].mean, 4);
  const CountsSummary b = SummarizeCounts("as-is", "x", trials, 500, 1);
  for (const auto& x : b.quantities) {
    EXPECT_LE(x.lo, x.mean) << x.name;
    EXPECT_GE(x.hi, x.mean) << x.name;
    if (x.name == "messages") {  // within the trials' range [2, 6]
      EXPECT_GE(x.lo, 2.0 - 1e-12);
      EXPECT_LE(x.hi, 6.0 + 1e-12);
    }
  }
  EXPECT_LT(b.quantities[2].lo, b.quantities[2].hi);  // messages vary over trials
  EXPECT_NE(CountsSummaryMarkdown({s}).find("| as-is/x | 3 | 4 [4, 4] |"), std::string::npos);
}

// Batch writes each distributed run's counts; they equal the per-step counts of `mrloc estimate`
// (OUT.comm.csv) summed, and the tables regenerated from the runs are unchanged by them.
TEST(Counts, BatchCountsEqualEstimatesPerStepCountsSummed) {
  test::TempDir tmp;
  SimOptions o;
  o.robots = 3;
  o.steps = 20;
  std::vector<fs::path> trials;
  for (int t = 0; t < 3; ++t) {
    trials.push_back(tmp / ("trial_" + std::to_string(t)));
    WriteMeasurementSet(trials.back(), Simulate(o, 300 + t));
  }
  BatchRequest r;
  r.trials = trials;
  r.out = tmp / "b";
  r.estimators = {"dr", "drpgo"};
  r.variants = {"as-is"};
  r.bootstrap = 50;
  RunBatch(r, {});
  EXPECT_FALSE(fs::exists(tmp / "b/runs/trial_0/as-is/dr.counts.csv"));  // not distributed
  const auto batch_counts = ReadCountsCsv(tmp / "b/runs/trial_1/as-is/drpgo.counts.csv");
  EstimateRequest e;
  e.meas_dir = trials[1];
  e.estimator = "drpgo";
  e.out = tmp / "e/drpgo.csv";
  const EstimateReport rep = RunEstimate(e, {});
  ASSERT_TRUE(rep.comm);
  std::map<int, std::pair<long, long>> summed;
  CsvReader c(*rep.comm, {"k", "robot", "messages", "numbers"});
  while (c.Next()) {
    summed[c.Int(1)].first += c.Int(2);
    summed[c.Int(1)].second += c.Int(3);
  }
  ASSERT_EQ(batch_counts.size(), summed.size());
  for (const RobotCounts& x : batch_counts) {
    EXPECT_EQ(x.messages, summed[x.robot].first);
    EXPECT_EQ(x.numbers, summed[x.robot].second);
    EXPECT_EQ(x.steps, 21);
  }
  CsvReader s(tmp / "b/counts.csv", {"variant", "estimator", "trials", "quantity", "mean"});
  int rows = 0;
  while (s.Next()) {
    EXPECT_EQ(s.Str(1), "drpgo");
    EXPECT_EQ(s.Int(2), 3);
    ++rows;
  }
  EXPECT_EQ(rows, 4);  // iterations, linear_iterations, messages, numbers
  const std::string summary = test::ReadText(tmp / "b/summary.csv");
  TablesRequest t;
  t.dir = tmp / "b";
  t.bootstrap = 50;
  RunTables(t);
  EXPECT_EQ(test::ReadText(tmp / "b/summary.csv"), summary);  // drpgo.counts is no estimator
}

}  // namespace
}  // namespace mrloc
