// dmap and dmap-approx (estimators/dmap.h, Nerurkar et al. 2009): with a window over the whole
// run and no marginalization dmap is the centralized LM solution of the batch problem (rpgo's
// weighted G(k)); marginalization gives the Schur complement of the window's normal equations;
// the marginal prior's gradient matches finite differences; the data messages and DCG
// iterations are those documented; bad options and missing covariances are refused.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <set>

#include "datasets/sim/simulator.h"
#include "estimate/common/error.h"
#include "estimate/estimators/dmap.h"
#include "estimate/estimators/dmap_approx.h"
#include "estimate/estimators/rpgo.h"
#include "estimate/graph/noise.h"

namespace mrloc {
namespace {

MeasurementSet SmallSet(MeasurementType type, int robots = 3, int steps = 10) {
  SimOptions o;
  o.robots = robots;
  o.steps = steps;
  o.type = type;
  o.both_directions = true;
  o.drop_fraction = 0.3;
  o.range = 100;
  o.odom_trans_sigma = 0.02;
  o.odom_rot_sigma = 0.01;
  o.meas_trans_sigma = 0.05;
  o.meas_rot_sigma = 0.02;
  o.distance_sigma = 0.05;
  o.initial_trans_sigma = 0.05;
  o.initial_rot_sigma = 0.02;
  return Simulate(o, 11);
}

Priors PriorsOf(const MeasurementSet& set) { return {set.initial, set.initial_cov}; }

// A whole-run window (no automatic marginalization) fed steps 0..steps−1 and solved.
DmapWindow SolvedWindow(const MeasurementSet& set, int steps) {
  DmapOptions o;
  o.window = 0;
  DmapWindow w(o, PriorsOf(set));
  const auto rows = set.RowsByStep();
  for (int k = 0; k < steps; ++k) w.AddStep({k, rows[static_cast<std::size_t>(k)]});
  w.Solve();
  return w;
}

TEST(Dmap, WholeRunWindowEqualsTheCentralizedBatchSolution) {
  for (MeasurementType type : {MeasurementType::kPose, MeasurementType::kOrientation, MeasurementType::kPosition,
                               MeasurementType::kBearing, MeasurementType::kDistance}) {
    const MeasurementSet set = SmallSet(type);
    DmapOptions o;
    o.window = 0;
    o.solve_every = 1;
    o.relative_decrease = 1e-14;
    o.max_iterations = 300;
    Dmap dmap(o);
    RpgoOptions ro;
    ro.weighting = Weighting::kCovariance;
    ro.epsilon = 1e-10;
    Rpgo rpgo(ro);
    const RunResult a = RunEstimator(dmap, set), b = RunEstimator(rpgo, set);
    for (const auto& [id, T] : b.estimates) {
      const SE3& U = a.estimates.at(id);
      EXPECT_LE((U.translation() - T.translation()).norm(), 1e-6) << ToString(type) << " k " << id.k;
      EXPECT_LE(SO3::Distance(U.rotation(), T.rotation()), 1e-6) << ToString(type) << " k " << id.k;
    }
    // Smoothed(): the window at the end, i.e. rpgo's solution of G(K).
    const PoseTable smoothed = *a.smoothed;
    const MeasurementGraph& g = rpgo.graph();
    for (std::size_t u = 1; u < g.nodes().size(); ++u)
      EXPECT_LE((smoothed.at(g.nodes()[u]).translation() - rpgo.values()[u].translation()).norm(), 1e-6);
  }
}

// The window's system with the first `old` steps eliminated directly (Schur complement).
void Schur(const Eigen::MatrixXd& H, const Eigen::VectorXd& e, long old, Eigen::MatrixXd* Hs, Eigen::VectorXd* es,
           double* df) {
  const long n = H.rows(), r = n - old;
  const Eigen::LDLT<Eigen::MatrixXd> Aoo(H.topLeftCorner(old, old));
  *Hs = H.bottomRightCorner(r, r) - H.bottomLeftCorner(r, old) * Aoo.solve(H.topRightCorner(old, r));
  *es = e.tail(r) - H.bottomLeftCorner(r, old) * Aoo.solve(e.head(old));
  *df = -0.5 * e.head(old).dot(Aoo.solve(e.head(old)));
}

TEST(Dmap, MarginalizationGivesTheSchurComplement) {
  for (MeasurementType type : {MeasurementType::kPose, MeasurementType::kBearing, MeasurementType::kDistance}) {
    const MeasurementSet set = SmallSet(type, 3, 8);
    DmapWindow w = SolvedWindow(set, 6);
    const auto steps = set.RowsByStep();
    Eigen::MatrixXd H, H2, Hs;
    Eigen::VectorXd e, e2, es;
    const double f = w.System(&H, &e);
    // Two steps at once directly; dmap eliminates them one at a time.
    double df = 0;
    Schur(H, e, 2 * 18, &Hs, &es, &df);
    w.Marginalize(2);
    EXPECT_EQ(w.first_step(), 2);
    const double f2 = w.System(&H2, &e2);
    EXPECT_LE((H2 - Hs).norm(), 1e-9 * Hs.norm()) << ToString(type);
    EXPECT_LE((e2 - es).norm(), 1e-9 * (es.norm() + 1)) << ToString(type);
    EXPECT_NEAR(f2, f + df, 1e-9 * f) << ToString(type);
    // And once more, after new steps and a solve: the prior carries over.
    for (int k = 6; k < 8; ++k) w.AddStep({k, steps[k]});
    w.Solve();
    const double f3 = w.System(&H, &e);
    Schur(H, e, 18, &Hs, &es, &df);
    w.Marginalize(1);
    const double f4 = w.System(&H2, &e2);
    EXPECT_LE((H2 - Hs).norm(), 1e-9 * Hs.norm()) << ToString(type);
    EXPECT_LE((e2 - es).norm(), 1e-9 * (es.norm() + 1)) << ToString(type);
    EXPECT_NEAR(f4, f3 + df, 1e-9 * f3) << ToString(type);
  }
}

TEST(Dmap, MarginalizingAStepSendsTable2sMessages) {
  // A complete pose graph (drop_fraction 0, both directions): A is dense, 6N × 6N. Each robot
  // broadcasts its 6 pivot rows of [A B c_m] (Alg. 2) and sends one partial sum of f0 unless it
  // is the root: O(N) numbers per robot (Table II), at most 6 rows of 12N + 1 entries.
  for (int N : {2, 3, 5}) {
    SimOptions o;
    o.robots = N;
    o.steps = 3;
    o.range = 100;
    o.drop_fraction = 0;
    o.both_directions = true;
    o.initial_trans_sigma = 0.05;
    o.initial_rot_sigma = 0.02;
    DmapWindow w = SolvedWindow(Simulate(o, 4), 3);
    w.TakeSent();
    w.team().TakeOperations();
    w.Marginalize(1);
    const auto sent = w.TakeSent();
    const auto ops = w.team().TakeOperations();
    for (int robot : w.robots()) {
      const bool root = robot == w.robots().front();
      EXPECT_EQ(sent.at(robot).messages, 6 + (root ? 0 : 1)) << N;
      EXPECT_LE(sent.at(robot).numbers, 6L * (12 * N + 1) + 2) << N;
      EXPECT_GT(sent.at(robot).numbers, 6L * 6 * N / 2) << N;  // at least half of A's rows
      EXPECT_GT(ops.at(robot), 0);
    }
  }
}

TEST(Dmap, GradientOfTheWindowWithItsMarginalPriorMatchesFiniteDifferences) {
  DmapWindow w = SolvedWindow(SmallSet(MeasurementType::kBearing, 3, 8), 8);
  w.Marginalize(3);
  // Move the prior's step away from its linearization point, then compare e = −grad f.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0, 0.05);
  for (int robot : w.robots()) {
    Vec6 d;
    for (int i = 0; i < 6; ++i) d[i] = n(rng);
    w.SetPose(robot, 3, Retract(w.Pose(robot, 3), d));
  }
  Eigen::MatrixXd H;
  Eigen::VectorXd e;
  w.System(&H, &e);
  const std::vector<int> robots = w.robots();
  const double h = 1e-6;
  for (int var = 0; var < 2; ++var) {  // the first two robots' poses at step 3 (variables 0, 1)
    const int robot = robots[static_cast<std::size_t>(var)];
    for (int c = 0; c < 6; ++c) {
      const SE3 T = w.Pose(robot, 3);
      Vec6 d = Vec6::Zero();
      d[c] = h;
      Eigen::MatrixXd Hx;
      Eigen::VectorXd ex;
      w.SetPose(robot, 3, Retract(T, d));
      const double fp = w.System(&Hx, &ex);
      w.SetPose(robot, 3, Retract(T, -d));
      const double fm = w.System(&Hx, &ex);
      w.SetPose(robot, 3, T);
      const long row = 6 * var + c;
      EXPECT_NEAR(-(fp - fm) / (2 * h), e[row], 1e-5 * (1 + std::abs(e[row]))) << row;
    }
  }
}

TEST(Dmap, DataMessagesAndApproximateCgIterations) {
  const MeasurementSet set = SmallSet(MeasurementType::kDistance, 4, 12);
  DmapApprox approx;
  const RunResult r = RunEstimator(approx, set);
  const auto steps = set.RowsByStep();
  long solves = 0;
  for (std::size_t k = 0; k < r.steps.size(); ++k) {
    for (const SolveSummary& s : r.steps[k].solves) {
      ++solves;
      EXPECT_EQ(s.linear_iterations, 4L * s.iterations);  // N = 4 DCG iterations per LM iteration
      EXPECT_FALSE(r.steps[k].operations.empty());
    }
  }
  // Steps 0..12: solves at k = 4 and k = 9 (solve_every 5; at 9 the window is full and steps
  // 0..4 are marginalized); none at 10..12.
  EXPECT_EQ(solves, 2);
  // A step without a solve sends only data: each observer its rows of the step with their
  // covariances (distance: 1 + 1 numbers) to the target, each robot in a row its pose (6).
  for (int k : {1, 2, 3, 10}) {
    std::map<int, long> numbers;
    std::map<int, std::set<int>> targets;
    std::set<int> involved;
    for (const InterRobotRow& row : steps[static_cast<std::size_t>(k)].inter_robot) {
      numbers[row.observer] += 2;
      targets[row.observer].insert(row.target);
      involved.insert(row.observer);
      involved.insert(row.target);
    }
    for (int robot : involved) numbers[robot] += 6;
    for (const auto& [robot, c] : r.steps[static_cast<std::size_t>(k)].sent) {
      EXPECT_EQ(c.numbers, numbers[robot]) << k << " " << robot;
      EXPECT_EQ(c.messages, static_cast<long>(targets[robot].size()) + (involved.count(robot) ? 1 : 0)) << k;
    }
    EXPECT_TRUE(r.steps[static_cast<std::size_t>(k)].operations.empty());
  }
}

TEST(Dmap, RefusesBadOptionsAndRowsWithoutCovariances) {
  auto bad = [](auto edit) {
    DmapOptions o;
    edit(o);
    EXPECT_THROW(o.Validate(), UsageError);
  };
  bad([](DmapOptions& o) { o.window = 1; });
  bad([](DmapOptions& o) { o.marginalize_every = 10; });
  bad([](DmapOptions& o) { o.solve_every = 0; });
  bad([](DmapOptions& o) { o.cg_iterations = -2; });
  bad([](DmapOptions& o) { o.relative_decrease = 1; });
  bad([](DmapOptions& o) { o.initial_lambda = 0; });
  MeasurementSet set = SmallSet(MeasurementType::kPose);
  set.inter_robot[0].cov = Covariance();
  Dmap dmap;
  EXPECT_THROW(RunEstimator(dmap, set), InputError);
}

}  // namespace
}  // namespace mrloc
