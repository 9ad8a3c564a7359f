// Robust losses and graduated non-convexity (estimate/solvers/robust.h): the losses' closed
// forms, IRLS ending at a stationary point of the robust cost (checked by finite differences),
// GNC-TLS equal to the plain solution without outliers and to least squares on the inliers with
// them, and the rejected rows equal to the planted ones.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "common/outlier_sets.h"
#include "datasets/sim/simulator.h"
#include "estimate/estimators/drpgo.h"
#include "estimate/estimators/ekf.h"
#include "estimate/estimators/iekf.h"
#include "estimate/estimators/rpgo.h"
#include "estimate/solvers/robust.h"

namespace mrloc {
namespace {

using test::Contaminated;
using test::Inliers;
using test::MaxDifference;
using test::OutlierLines;
using test::RejectedLines;

TEST(Robust, LossesAreTheirClosedForms) {
  const double c2 = 4;
  for (double s : {0.0, 1.0, 4.0, 9.0, 100.0}) {
    EXPECT_DOUBLE_EQ(RobustRho(RobustLoss::kNone, s, c2), s);
    EXPECT_DOUBLE_EQ(RobustRho(RobustLoss::kHuber, s, c2), s <= 4 ? s : 4 * std::sqrt(s) - 4);
    EXPECT_DOUBLE_EQ(RobustRho(RobustLoss::kCauchy, s, c2), 4 * std::log(1 + s / 4));
    EXPECT_DOUBLE_EQ(RobustRho(RobustLoss::kGncTls, s, c2), std::min(s, 4.0));
  }
  // Huber is C¹ at the threshold.
  const double h = 1e-6;
  EXPECT_NEAR((RobustRho(RobustLoss::kHuber, c2 + h, c2) - RobustRho(RobustLoss::kHuber, c2 - h, c2)) / (2 * h), 1, 1e-6);
}

// IRLS ends where the robust cost's directional derivatives vanish (central differences along
// random tangent directions of every node, not the solver's own gradient), whether each weighted
// solve converges or stops after one or three iterations (robust_inner_iterations), and the
// capped loops end where the default one does.
TEST(Robust, HuberAndCauchyEndAtAStationaryPointOfTheRobustCost) {
  const MeasurementSet s = Simulate(Contaminated(0.2), 5);
  const MeasurementGraph g = BuildGraph(s, 12);
  for (RobustLoss loss : {RobustLoss::kHuber, RobustLoss::kCauchy}) {
    std::vector<SE3> by_default;
    for (int inner : {0, 1, 3}) {
      SCOPED_TRACE("robust_inner_iterations " + std::to_string(inner));
      RpgoOptions o;
      o.robust.robust_loss = loss;
      o.robust.robust_inner_iterations = inner;
      o.robust.robust_max_rounds = 2000;
      o.epsilon = 1e-11;
      std::vector<SE3> values = DeadReckoningValues(s, g).T_0u;
      RobustResult rr;
      SolveGraph(g, &values, o, &rr);
      EXPECT_GT(rr.rounds, 2);
      EXPECT_LT(rr.rounds, o.robust.robust_max_rounds);  // ended at unchanged weights
      if (inner == 0) by_default = values;
      double apart = 0;
      for (std::size_t u = 0; u < values.size(); ++u)
        apart = std::max(apart, (by_default[u].translation() - values[u].translation()).norm());
      EXPECT_LT(apart, 1e-6);
      const GraphCost gc = BuildCost(g);
      const std::vector<char> mask = RobustMask(g.edges(), o.robust);
      std::vector<SE3> x;
      for (std::size_t u = 0; u < gc.variable.size(); ++u)
        if (gc.variable[u] != kGroundedIndex) x.push_back(values[u]);
      test::ExpectStationaryAlongRandomDirections(
          x.size(),
          [&](const std::vector<Vec6>& d, double t) {
            std::vector<SE3> y = x;
            for (std::size_t u = 0; u < y.size(); ++u) y[u] = Retract(x[u], t * d[u]);
            return RobustCost(gc.cost, mask, y, o.robust);
          },
          std::string(NameOf(loss)));
      // And not the plain solution: the loss changed the estimate.
      std::vector<SE3> plain = DeadReckoningValues(s, g).T_0u;
      SolveGraph(g, &plain, RpgoOptions{});
      double moved = 0;
      for (std::size_t u = 0; u < plain.size(); ++u) moved = std::max(moved, (plain[u].translation() - values[u].translation()).norm());
      EXPECT_GT(moved, 1e-3) << NameOf(loss);
    }
  }
}

TEST(Robust, GncEqualsThePlainSolutionWithoutOutliers) {
  for (MeasurementType type : {MeasurementType::kPose, MeasurementType::kPosition}) {
    SimOptions so = Contaminated(0, type);
    const MeasurementSet set = Simulate(so, 5);
    RpgoOptions plain_o, gnc_o;
    gnc_o.robust.robust_loss = RobustLoss::kGncTls;
    Rpgo plain(plain_o), gnc(gnc_o);
    const RunResult a = RunEstimator(plain, set);
    const RunResult b = RunEstimator(gnc, set);
    // Bit for bit: every residual is within its threshold, so GNC stops after the plain solve.
    for (const auto& [id, T] : a.estimates) {
      EXPECT_EQ(T.translation(), b.estimates.at(id).translation());
      EXPECT_EQ(T.rotation().matrix(), b.estimates.at(id).rotation().matrix());
    }
    EXPECT_TRUE(RejectedLines(b).empty());
  }
}

// With outliers, GNC-TLS rejects exactly the planted rows, and its estimates are least squares on
// the inliers: those of the plain solver on the set without the outlier rows.
// Study: protects against GNC-TLS keeping an outlier or losing an inlier.
TEST(RobustStudy, GncRejectsThePlantedRowsAndEqualsLeastSquaresOnTheInliers) {
  for (const auto& [type, seed] : {std::pair{MeasurementType::kPose, 1}, std::pair{MeasurementType::kPosition, 2}}) {
    {
      const MeasurementSet set = Simulate(Contaminated(0.3, type), static_cast<std::uint64_t>(seed));
      ASSERT_GT(set.outliers->size(), 5u);
      RpgoOptions gnc_o;
      gnc_o.robust.robust_loss = RobustLoss::kGncTls;
      Rpgo gnc(gnc_o), plain;
      const RunResult robust = RunEstimator(gnc, set);
      const RunResult clean = RunEstimator(plain, Inliers(set));
      EXPECT_EQ(RejectedLines(robust), OutlierLines(set)) << ToString(type) << " seed " << seed;
      EXPECT_LT(MaxDifference(robust.estimates, clean.estimates), 1e-6) << ToString(type) << " seed " << seed;
      // The outliers do move the plain solution.
      Rpgo plain2;
      EXPECT_GT(MaxDifference(RunEstimator(plain2, set).estimates, clean.estimates), 0.1);
    }
  }
}

// Inside D-RPGO's local solves: a rejected row leaves robot i's local solution as if it were
// absent (a wrongly named robot's prior then meets no edge), so the estimates are drpgo's on the
// inliers.
TEST(Robust, GncInEveryDrpgoLocalSolveRejectsThePlantedRows) {
  for (const auto& [type, seed] : {std::pair{MeasurementType::kPose, 3}, std::pair{MeasurementType::kPosition, 4}}) {
    const MeasurementSet set = Simulate(Contaminated(0.3, type), static_cast<std::uint64_t>(seed));
    DrpgoOptions o;
    o.robust.robust_loss = RobustLoss::kGncTls;
    o.descent.epsilon = 1e-11;
    Drpgo gnc(o);
    DrpgoOptions po;
    po.descent.epsilon = 1e-11;
    Drpgo plain(po);
    const RunResult robust = RunEstimator(gnc, set);
    const RunResult clean = RunEstimator(plain, Inliers(set));
    EXPECT_EQ(RejectedLines(robust), OutlierLines(set)) << ToString(type);
    EXPECT_LT(MaxDifference(robust.estimates, clean.estimates), 1e-7) << ToString(type);
    Drpgo plain2(po);
    EXPECT_GT(MaxDifference(RunEstimator(plain2, set).estimates, clean.estimates), 0.1);
  }
}

TEST(Robust, OptionsAreValidated) {
  RpgoOptions o;
  o.robust.robust_loss = RobustLoss::kGncTls;
  o.solver = RpgoSolver::kIncremental;
  EXPECT_THROW(o.Validate(), UsageError);
  o.solver = RpgoSolver::kLevenbergMarquardt;
  o.robust.gnc_factor = 1;
  EXPECT_THROW(o.Validate(), UsageError);
  o.robust.gnc_factor = 1.4;
  o.robust.robust_quantile = 1;
  EXPECT_THROW(o.Validate(), UsageError);
  o.robust.robust_quantile = 0.99;
  o.robust.robust_inner_iterations = -1;
  EXPECT_THROW(o.Validate(), UsageError);
}

}  // namespace
}  // namespace mrloc

namespace mrloc {
namespace {

// Five robots that all see each other, at k = 0 only.
SimOptions FirstStepOnly(MeasurementType type, double outlier_fraction) {
  SimOptions o;
  o.robots = 5;
  o.steps = 0;
  o.drop_fraction = 0;
  o.range = 100;
  o.type = type;
  o.outlier_fraction = outlier_fraction;
  return o;
}

// The χ² gate at k = 0, where the priors are known (P ≈ 0) and S is the rows' own covariance: on
// outlier-free Gaussian data its false-rejection rate is 1 − p (binomial bounds at 4σ), and with
// planted gross errors it rejects every one of them.
TEST(Chi2Gate, FalseRejectionRateIsOneMinusTheQuantile) {
  const double p = 0.9;
  for (MeasurementType type : {MeasurementType::kPose, MeasurementType::kPosition, MeasurementType::kBearing,
                               MeasurementType::kDistance}) {
    long rows = 0, rejected = 0;
    for (std::uint64_t seed = 1; seed <= 150; ++seed) {
      const SimOptions o = FirstStepOnly(type, 0);
      DrpgoOptions d;
      d.chi2_gate = p;
      Drpgo drpgo(d);
      RpgoOptions ro;
      ro.chi2_gate = p;
      Rpgo rpgo(ro);
      const MeasurementSet set = Simulate(o, seed);
      rows += static_cast<long>(set.inter_robot.size());
      const std::set<long> a = RejectedLines(RunEstimator(drpgo, set));
      EXPECT_EQ(a, RejectedLines(RunEstimator(rpgo, set)));  // rpgo's warm start is the prior at k = 0
      rejected += static_cast<long>(a.size());
    }
    const double rate = static_cast<double>(rejected) / static_cast<double>(rows);
    const double sd = std::sqrt(p * (1 - p) / static_cast<double>(rows));
    EXPECT_NEAR(rate, 1 - p, 4 * sd) << ToString(type) << ": " << rejected << " of " << rows;
  }
}

// Over a run, rpgo gates at its warm start with the marginal covariance of G(k − 1): on
// outlier-free data it rejects about 1 − p of the rows, and with outliers it keeps the inliers.
TEST(Chi2Gate, RpgoGatesAtTheWarmStartOverARun) {
  long rows = 0, rejected = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const MeasurementSet set = Simulate(Contaminated(0), seed);
    RpgoOptions ro;
    ro.chi2_gate = 0.95;
    Rpgo rpgo(ro);
    rows += static_cast<long>(set.inter_robot.size());
    rejected += static_cast<long>(RejectedLines(RunEstimator(rpgo, set)).size());
  }
  const double rate = static_cast<double>(rejected) / static_cast<double>(rows);
  EXPECT_LT(rate, 0.05 + 4 * std::sqrt(0.05 * 0.95 / static_cast<double>(rows))) << rejected << " of " << rows;
  EXPECT_GT(rate, 0.0);
  const MeasurementSet bad = Simulate(Contaminated(0.3), 2);
  RpgoOptions ro;
  ro.chi2_gate = 0.999;
  Rpgo rpgo(ro);
  test::ExpectCatchesThePlantedRows(RunEstimator(rpgo, bad), bad);
}

TEST(Chi2Gate, RejectsEveryPlantedRowAtTheFirstStepAndNeedsCovariances) {
  const SimOptions o = FirstStepOnly(MeasurementType::kPose, 0.3);
  DrpgoOptions d;
  d.chi2_gate = 0.999;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const MeasurementSet set = Simulate(o, seed);
    Drpgo drpgo(d);
    const std::set<long> rejected = RejectedLines(RunEstimator(drpgo, set));
    for (long line : OutlierLines(set)) EXPECT_TRUE(rejected.count(line)) << "seed " << seed << " line " << line;
  }
  MeasurementSet bare = Simulate(o, 1);
  for (InterRobotRow& r : bare.inter_robot) r.cov = Covariance();
  Drpgo drpgo(d);
  EXPECT_THROW(RunEstimator(drpgo, bare), InputError);
  d.chi2_gate = 1;
  EXPECT_THROW(d.Validate(), UsageError);
}

// The filters' innovation gate, the same checks: at k = 0 the innovations are exact, so 1 − p of
// the outlier-free rows fail (the iekf's sequential innovations too), and planted rows all fail.
TEST(Chi2Gate, FiltersGateOnTheInnovation) {
  const double p = 0.9;
  for (bool sequential : {false, true}) {
    for (MeasurementType type : {MeasurementType::kPose, MeasurementType::kBearing, MeasurementType::kDistance}) {
      long rows = 0, rejected = 0;
      for (std::uint64_t seed = 1; seed <= 150; ++seed) {
        const MeasurementSet set = Simulate(FirstStepOnly(type, 0), seed);
        rows += static_cast<long>(set.inter_robot.size());
        IekfOptions io;
        io.chi2_gate = p;
        EkfOptions eo;
        eo.chi2_gate = p;
        Iekf iekf(io);
        Ekf ekf(eo);
        rejected += static_cast<long>(RejectedLines(sequential ? RunEstimator(iekf, set) : RunEstimator(ekf, set)).size());
      }
      const double rate = static_cast<double>(rejected) / static_cast<double>(rows);
      EXPECT_NEAR(rate, 1 - p, 4 * std::sqrt(p * (1 - p) / static_cast<double>(rows)))
          << (sequential ? "iekf " : "ekf ") << ToString(type);
    }
  }
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const MeasurementSet set = Simulate(FirstStepOnly(MeasurementType::kPose, 0.3), seed);
    EkfOptions eo;
    eo.chi2_gate = 0.999;
    Ekf ekf(eo);
    const std::set<long> rejected = RejectedLines(RunEstimator(ekf, set));
    for (long line : OutlierLines(set)) EXPECT_TRUE(rejected.count(line)) << "seed " << seed << " line " << line;
  }
}

}  // namespace
}  // namespace mrloc
