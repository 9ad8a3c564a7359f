// Pairwise consistency maximization (estimate/graph/pcm.h): the maximum clique against brute force,
// the loop statistic's distribution on outlier-free data, and rpgo with PCM against the planted rows.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <tuple>
#include <set>

#include "datasets/sim/simulator.h"
#include "estimate/common/chi_square.h"
#include "estimate/estimators/depgo.h"
#include "estimate/estimators/drpgo.h"
#include "estimate/estimators/epgo.h"
#include "estimate/estimators/rpgo.h"
#include "estimate/graph/pcm.h"
#include "datasets/sim/outliers.h"

namespace mrloc {
namespace {

bool IsClique(const std::vector<std::vector<char>>& adj, const std::vector<int>& c) {
  for (std::size_t i = 0; i < c.size(); ++i)
    for (std::size_t j = i + 1; j < c.size(); ++j)
      if (!adj[c[i]][c[j]]) return false;
  return true;
}

TEST(Pcm, MaximumCliqueIsTheLargestByBruteForce) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + trial % 13;
    const double density = 0.2 + 0.6 * (trial % 7) / 6.0;
    std::bernoulli_distribution edge(density);
    std::vector<std::vector<char>> adj(n, std::vector<char>(n, 0));
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) adj[i][j] = adj[j][i] = edge(rng);
    int best = 0;
    for (int mask = 1; mask < (1 << n); ++mask) {
      std::vector<int> c;
      for (int v = 0; v < n; ++v)
        if (mask >> v & 1) c.push_back(v);
      if (static_cast<int>(c.size()) > best && IsClique(adj, c)) best = static_cast<int>(c.size());
    }
    const std::vector<int> exact = MaximumClique(adj, 64);
    EXPECT_TRUE(IsClique(adj, exact));
    EXPECT_EQ(static_cast<int>(exact.size()), best) << "n " << n;
    // The greedy heuristic (exact_max 0) returns a clique, never larger than the maximum.
    const std::vector<int> greedy = MaximumClique(adj, 0);
    EXPECT_TRUE(IsClique(adj, greedy));
    EXPECT_LE(greedy.size(), exact.size());
    EXPECT_GE(greedy.size(), 1u);
  }
}

SimOptions PoseSet(double fraction, OutlierKind kind = OutlierKind::kUniform) {
  SimOptions o;
  o.robots = 4;
  o.steps = 25;
  o.outlier_fraction = fraction;
  o.outlier_kind = kind;
  return o;
}

// Every step of `s`, in order.
void FeedAllSteps(const MeasurementSet& s, PairwiseConsistency* pcm) {
  const auto steps = s.RowsByStep();
  for (int k = 0; k < static_cast<int>(steps.size()); ++k) {
    std::map<int, const InterTimeRow*> odo;
    for (const InterTimeRow& r : steps[k].inter_time) odo[r.robot] = &r;
    pcm->AddStep(k, odo, steps[k].inter_robot);
  }
}

// On outlier-free Gaussian data the loop statistic of two rows is χ²_6 to first order: about
// 1 − p of the pairs exceed the p-quantile.
TEST(Pcm, LoopStatisticIsChiSquareOnInliers) {
  long pairs = 0, above = 0;
  const double threshold = ChiSquareQuantile(0.9, 6);
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const MeasurementSet s = Simulate(PoseSet(0), seed);
    PairwiseConsistency pcm(0.9, 40);
    FeedAllSteps(s, &pcm);
    for (std::size_t i = 0; i < s.inter_robot.size(); ++i) {
      for (std::size_t j = i + 1; j < s.inter_robot.size(); ++j) {
        const InterRobotRow &a = s.inter_robot[i], &b = s.inter_robot[j];
        if (std::minmax(a.observer, a.target) != std::minmax(b.observer, b.target)) continue;
        ++pairs;
        above += pcm.LoopDistanceSquared(a, b) > threshold;
      }
    }
  }
  ASSERT_GT(pairs, 1000);
  const double rate = static_cast<double>(above) / static_cast<double>(pairs);
  EXPECT_GT(rate, 0.05) << above << " of " << pairs;
  EXPECT_LT(rate, 0.15) << above << " of " << pairs;
}

// With 30 % planted uniform outliers (no two of them agree), PCM's final sets leave out exactly the
// planted rows, and rpgo with PCM ends where rpgo on the inliers does. (Flipped rows of one pair
// at nearby steps do agree with each other, and can outnumber the pair's inliers: PCM keeps
// the largest consistent set, not the true one; docs/estimators.md.) This holds when the inliers
// of every pair are themselves consistent, which the test checks first: at the 0.999 quantile an
// inlier pair exceeds the threshold now and then (seed 6 here; seed 2 with clang's floating
// point), and then the largest consistent set rightly leaves one of them out.
// Study: protects against PCM's consistent set dropping inliers or keeping planted outliers.
TEST(PcmStudy, FinalSetsAreThePlantedInliersAndRpgoEndsAtLeastSquaresOnThem) {
  const double threshold = ChiSquareQuantile(0.999, 6);
  int checked = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const MeasurementSet s = Simulate(PoseSet(0.3), seed);
    std::set<long> planted;
    for (const OutlierRow& o : *s.outliers) planted.insert(o.line);
    PairwiseConsistency pcm(0.999, 40);
    FeedAllSteps(s, &pcm);
    bool inliers_agree = true;
    for (std::size_t i = 0; i < s.inter_robot.size(); ++i)
      for (std::size_t j = i + 1; j < s.inter_robot.size(); ++j) {
        const InterRobotRow &ra = s.inter_robot[i], &rb = s.inter_robot[j];
        if (planted.count(ra.source_line) || planted.count(rb.source_line)) continue;
        if (std::minmax(ra.observer, ra.target) != std::minmax(rb.observer, rb.target)) continue;
        inliers_agree &= pcm.LoopDistanceSquared(ra, rb) <= threshold;
      }
    if (!inliers_agree) continue;
    ++checked;
    EXPECT_EQ(pcm.Outliers(), planted) << "seed " << seed;

    RpgoOptions o;
    o.pcm = 0.999;
    Rpgo with(o), plain;
    MeasurementSet clean = s;
    clean.inter_robot.clear();
    for (const InterRobotRow& r : s.inter_robot)
      if (!planted.count(r.source_line)) clean.inter_robot.push_back(r);
    const RunResult a = RunEstimator(with, s), b = RunEstimator(plain, clean);
    const int K = s.LastStep();
    for (int robot = 1; robot <= 4; ++robot) {
      const SE3& x = a.estimates.at({robot, K});
      const SE3& y = b.estimates.at({robot, K});
      EXPECT_LT((x.translation() - y.translation()).norm(), 1e-6) << "seed " << seed << " robot " << robot;
    }
    // epgo with PCM ends where epgo on the inliers does.
    EpgoOptions eo;
    eo.solver.epsilon = 1e-12;
    eo.solver.function_tolerance = 0;
    Epgo eplain(eo);
    eo.pcm = 0.999;
    Epgo ewith(eo);
    const RunResult ea = RunEstimator(ewith, s), eb = RunEstimator(eplain, clean);
    for (int robot = 1; robot <= 4; ++robot)
      EXPECT_LT((ea.estimates.at({robot, K}).translation() - eb.estimates.at({robot, K}).translation()).norm(), 1e-6)
          << "epgo, seed " << seed << " robot " << robot;
  }
  EXPECT_GE(checked, 4) << "too few seeds whose inliers all agree";
}

// drpgo's PCM is distributed: each robot decides its pairs from its own odometry and the chains in
// its neighbours' messages. Its decisions at arrival equal those of one centralized
// PairwiseConsistency fed every step, and the rows it leaves out are left out of both local graphs:
// drpgo and depgo with PCM equal themselves on the set without those rows.
TEST(Pcm, DrpgoDecidesAsACentralizedPcmFromTheChainsInItsMessages) {
  for (std::uint64_t seed : {1, 2}) {
    const MeasurementSet s = Simulate(PoseSet(0.3), seed);
    PairwiseConsistency central(0.999, 40);
    std::set<long> at_arrival;
    const auto steps = s.RowsByStep();
    for (int k = 0; k < static_cast<int>(steps.size()); ++k) {
      std::map<int, const InterTimeRow*> odo;
      for (const InterTimeRow& r : steps[k].inter_time) odo[r.robot] = &r;
      std::vector<InterRobotRow> rows(steps[k].inter_robot.begin(), steps[k].inter_robot.end());
      std::sort(rows.begin(), rows.end(), [](const InterRobotRow& a, const InterRobotRow& b) {
        return std::tie(a.observer, a.target, a.source_line) < std::tie(b.observer, b.target, b.source_line);
      });
      central.AddStep(k, odo, rows);
      for (const InterRobotRow& r : rows)
        if (central.Outliers().count(r.source_line)) at_arrival.insert(r.source_line);
    }
    ASSERT_FALSE(at_arrival.empty());
    MeasurementSet kept = s;
    kept.inter_robot.clear();
    for (const InterRobotRow& r : s.inter_robot)
      if (!at_arrival.count(r.source_line)) kept.inter_robot.push_back(r);
    DrpgoOptions o;
    Drpgo plain(o);
    o.pcm = 0.999;
    Drpgo with(o);
    const RunResult a = RunEstimator(with, s);
    std::set<long> rejected;
    for (const StepOutput& step : a.steps)
      for (const RejectedRow& row : step.rejected) rejected.insert(row.line);
    EXPECT_EQ(rejected, at_arrival) << "seed " << seed;
    // To rounding: a robot whose pair lost every row still solves its priors-only graph.
    const RunResult b = RunEstimator(plain, kept);
    for (const auto& [id, T] : a.estimates)
      EXPECT_LT((T.translation() - b.estimates.at(id).translation()).norm(), 1e-12) << "seed " << seed;
    // The chains cost 27 numbers per message after a pair's first.
    long sent = 0, sent_plain = 0;
    for (const StepOutput& step : a.steps)
      for (const auto& [robot, c] : step.sent) sent += c.numbers;
    for (const StepOutput& step : b.steps)
      for (const auto& [robot, c] : step.sent) sent_plain += c.numbers;
    EXPECT_GT(sent, sent_plain);
    DepgoOptions d;  // EPGO's LM stops on the relative decrease by default: tighter here
    d.solver.epsilon = 1e-12;
    d.solver.function_tolerance = 0;
    Depgo dplain(d);
    d.pcm = 0.999;
    Depgo dwith(d);
    const RunResult da = RunEstimator(dwith, s), db = RunEstimator(dplain, kept);
    for (const auto& [id, T] : da.estimates)
      EXPECT_LT((T.translation() - db.estimates.at(id).translation()).norm(), 1e-8) << "depgo, seed " << seed;
  }
}

// Two rows of one pair in one step (a second sensor, or a row attributed to the wrong robot) close
// a loop without motion: E = z_q⁻¹ z_p, even at k = 0, before any odometry.
TEST(Pcm, RowsOfOneStepCompareDirectly) {
  const MeasurementSet s = Simulate(PoseSet(0), 1);
  ASSERT_FALSE(s.inter_robot.empty());
  InterRobotRow a = s.inter_robot.front(), b = a, c = a;
  b.source_line = 1000;
  std::get<PoseMeasurement>(c.z).T_ij = FlipPose(std::get<PoseMeasurement>(a.z).T_ij);
  c.source_line = 1001;
  PairwiseConsistency pcm(0.999, 40);
  pcm.AddStep(a.k, {}, std::vector<InterRobotRow>{a, b, c});
  EXPECT_NEAR(pcm.LoopDistanceSquared(a, b), 0, 1e-12);
  EXPECT_GT(pcm.LoopDistanceSquared(a, c), 1e3);
  EXPECT_EQ(pcm.Outliers(), std::set<long>{1001});
}

TEST(Pcm, OptionsAndCovariancesAreChecked) {
  RpgoOptions o;
  o.pcm = 1;
  EXPECT_THROW(o.Validate(), UsageError);
  o.pcm = 0.99;
  o.solver = RpgoSolver::kIncremental;
  EXPECT_THROW(o.Validate(), UsageError);
  MeasurementSet s = Simulate(PoseSet(0), 1);
  for (InterRobotRow& r : s.inter_robot) r.cov = Covariance();
  RpgoOptions p;
  p.pcm = 0.99;
  Rpgo rpgo(p);
  EXPECT_THROW(RunEstimator(rpgo, s), InputError);
}

}  // namespace
}  // namespace mrloc
