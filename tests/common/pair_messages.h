// Shared checks of the decentralized filters that talk pairwise (ci-ekf, cc-ekf): the message
// counts of a run against its rows, and a set whose rows lack covariances.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <set>

#include "datasets/sim/simulator.h"
#include "estimate/distributed/channel.h"
#include "estimate/estimator.h"
#include "estimate/graph/noise.h"

namespace mrloc::test {

// Every step of run r on set s sends 2 messages per measuring pair (one each way), with
// `per_message` numbers each plus, for every row for which `sent` holds, its numbers and its
// covariance's triangle. Returns how many rows the set had.
inline long ExpectTwoMessagesPerPair(const MeasurementSet& s, const RunResult& r, long per_message,
                                     const std::function<bool(const InterRobotRow&)>& sent) {
  const auto steps = s.RowsByStep();
  long rows_seen = 0;
  for (int k = 0; k < static_cast<int>(steps.size()); ++k) {
    std::set<std::pair<int, int>> pairs;
    long row_numbers = 0;
    for (const InterRobotRow& row : steps[k].inter_robot) {
      pairs.insert({std::min(row.observer, row.target), std::max(row.observer, row.target)});
      if (sent(row)) row_numbers += NumbersIn(row.z) + TriangleCells(static_cast<int>(row.cov.rows()));
      ++rows_seen;
    }
    long messages = 0, numbers = 0;
    for (const auto& [robot, c] : r.steps[static_cast<std::size_t>(k)].sent) {
      messages += c.messages;
      numbers += c.numbers;
    }
    EXPECT_EQ(messages, 2 * static_cast<long>(pairs.size())) << "step " << k;
    EXPECT_EQ(numbers, per_message * messages + row_numbers) << "step " << k;
  }
  return rows_seen;
}

// Two robots for 3 steps, every pair measured, with every inter-robot covariance removed.
inline MeasurementSet SetWithoutCovariances() {
  SimOptions so;
  so.robots = 2;
  so.steps = 3;
  so.range = 100;
  so.drop_fraction = 0;
  MeasurementSet s = Simulate(so, 1);
  for (InterRobotRow& r : s.inter_robot) r.cov = Covariance();
  return s;
}

}  // namespace mrloc::test
