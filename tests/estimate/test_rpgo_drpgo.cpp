// rpgo (Sec. 3) and drpgo (Sec. 4) as estimators: a hand-checked 2-robot case, equality with dead
// reckoning without inter-robot measurements, exact recovery of noise-free sets of every type,
// D-RPGO's local graphs rebuilt independently, channel counts, and the gain over dr.
#include <gtest/gtest.h>

#include <numbers>

#include "common/test_util.h"
#include "datasets/io/measurement_io.h"
#include "datasets/sim/simulator.h"
#include "estimate/estimators/dr.h"
#include "estimate/estimators/drpgo.h"
#include "estimate/estimators/rpgo.h"
#include "estimate/graph/project.h"
#include "estimate/solvers/levenberg_marquardt.h"

namespace mrloc {
namespace {

PoseTable Estimates(Estimator& e, const MeasurementSet& set) { return RunEstimator(e, set).estimates; }

// Two robots, k = 0 only: priors t1 = 0, t2 = (1,0,0), R = I, and one measurement 1 → 2.
MeasurementSet TwoRobots(Measurement z) {
  MeasurementSet s;
  s.initial[1] = SE3();
  s.initial[2] = SE3(SO3(), Vec3(1, 0, 0));
  s.inter_robot.push_back({0, 1, 2, z, 0, {}});
  return s;
}

TEST(RpgoDrpgo, HandCheckedTwoRobotCases) {
  // Position (1.3,0,0) or distance 1.3: minimize ¼‖d − (b−a)‖² + ½‖d − m‖² over d = t2 − t1 with
  // t1 + t2 = a + b fixed: d = ((b − a) + 2m)/3 = 1.2, so t1 = (−0.1,0,0), t2 = (1.1,0,0), R = I.
  // Orientation Rz(0.3): ½a² + ½b² + ½(0.3 − (b − a))² gives R1 = Rz(−0.1), R2 = Rz(0.1).
  struct Case {
    Measurement z;
    SE3 T1, T2;
  };
  const Vec3 z_axis = Vec3::UnitZ();
  const std::vector<Case> cases = {
      {PositionMeasurement{Vec3(1.3, 0, 0)}, SE3(SO3(), Vec3(-0.1, 0, 0)), SE3(SO3(), Vec3(1.1, 0, 0))},
      {DistanceMeasurement{1.3}, SE3(SO3(), Vec3(-0.1, 0, 0)), SE3(SO3(), Vec3(1.1, 0, 0))},
      {OrientationMeasurement{SO3::Exp(0.3 * z_axis)}, SE3(SO3::Exp(-0.1 * z_axis), Vec3::Zero()),
       SE3(SO3::Exp(0.1 * z_axis), Vec3(1, 0, 0))},
      {BearingMeasurement{Vec3::UnitX()}, SE3(), SE3(SO3(), Vec3(1, 0, 0))},  // already consistent
  };
  for (const Case& c : cases) {
    const MeasurementSet set = TwoRobots(c.z);
    RpgoOptions ro;
    ro.epsilon = 1e-12;
    DrpgoOptions dop;
    dop.descent.epsilon = 1e-12;
    Rpgo rpgo(ro);
    Drpgo drpgo(dop);
    for (Estimator* e : std::initializer_list<Estimator*>{&rpgo, &drpgo}) {
      const PoseTable est = Estimates(*e, set);
      EXPECT_TRUE(est.at({1, 0}).IsApprox(c.T1, 1e-10)) << e->Name() << " " << ToString(TypeOf(c.z));
      EXPECT_TRUE(est.at({2, 0}).IsApprox(c.T2, 1e-10)) << e->Name() << " " << ToString(TypeOf(c.z));
    }
  }
}

MeasurementSet Sim(int robots, int steps, std::uint64_t seed, bool noise = true) {
  SimOptions o;
  o.robots = robots;
  o.steps = steps;
  if (!noise) o.odom_rot_sigma = o.odom_trans_sigma = o.meas_rot_sigma = o.meas_trans_sigma = 0;
  return Simulate(o, seed);
}

TEST(Drpgo, EqualsDeadReckoningWithoutInterRobotMeasurements) {
  MeasurementSet set = Sim(4, 80, 2);
  set.inter_robot.clear();
  DeadReckoning dr;
  Drpgo drpgo;
  Rpgo rpgo;
  const PoseTable a = Estimates(dr, set), b = Estimates(drpgo, set), c = Estimates(rpgo, set);
  for (const auto& [id, T] : a) {
    EXPECT_TRUE(b.at(id).IsApprox(T, 0));  // bit-identical: no solve runs
    EXPECT_TRUE(c.at(id).IsApprox(T, 1e-9));
  }
}

TEST(RpgoDrpgo, RobotWithNoNeighboursEqualsDeadReckoning) {
  MeasurementSet set = Sim(4, 60, 3);
  std::erase_if(set.inter_robot, [](const InterRobotRow& r) { return r.observer == 4 || r.target == 4; });
  ASSERT_FALSE(set.inter_robot.empty());
  DeadReckoning dr;
  Drpgo drpgo;
  Rpgo rpgo;
  const PoseTable a = Estimates(dr, set), b = Estimates(drpgo, set), c = Estimates(rpgo, set);
  for (int k = 0; k <= 60; ++k) {
    EXPECT_TRUE(b.at({4, k}).IsApprox(a.at({4, k}), 0));
    EXPECT_TRUE(c.at({4, k}).IsApprox(a.at({4, k}), 1e-9));
  }
  EXPECT_FALSE(b.at({1, 60}).IsApprox(a.at({1, 60}), 1e-3));  // the others did collaborate
}

class NoiseFree : public ::testing::TestWithParam<MeasurementType> {};

TEST_P(NoiseFree, RecoveredTo1e9ByBoth) {
  MeasurementSet set = Sim(5, 40, 4, /*noise=*/false);
  if (GetParam() != MeasurementType::kPose) set = ProjectMeasurementSet(set, GetParam());
  Rpgo rpgo;
  Drpgo drpgo;
  for (Estimator* e : std::initializer_list<Estimator*>{&rpgo, &drpgo}) {
    const PoseTable est = Estimates(*e, set);
    for (const auto& [id, T] : *set.truth) EXPECT_TRUE(est.at(id).IsApprox(T, 1e-9)) << e->Name();
  }
}

INSTANTIATE_TEST_SUITE_P(Types, NoiseFree, ::testing::ValuesIn(kAllMeasurementTypes),
                         [](const auto& p) { return std::string(ToString(p.param)); });

// D-RPGO's local graph G_i(k) rebuilt here from the spec (issue text / Sec. 4), solved with LM.
SE3 IndependentLocalSolve(int i, int k, const MeasurementSet& set, const std::map<int, SE3>& prior) {
  std::vector<const InterRobotRow*> rows;
  std::set<int> nbrs;
  for (const InterRobotRow& r : set.inter_robot) {
    if (r.k != k || (r.observer != i && r.target != i)) continue;
    rows.push_back(&r);
    nbrs.insert(r.observer == i ? r.target : r.observer);
  }
  if (nbrs.empty()) return prior.at(i);
  std::map<int, int> var{{i, 0}};
  std::vector<SE3> x{prior.at(i)};
  for (int j : nbrs) var[j] = static_cast<int>(x.size()), x.push_back(prior.at(j));
  std::vector<CostEdge> edges;
  for (const auto& [robot, v] : var) edges.push_back({kGroundedIndex, v, PoseMeasurement{prior.at(robot)}});
  for (const InterRobotRow* r : rows) edges.push_back({var.at(r->observer), var.at(r->target), r->z});
  LevenbergMarquardtOptions o;
  o.epsilon = 1e-11;
  const SolveSummary s = MinimizeLevenbergMarquardt(PoseGraphCost(static_cast<int>(x.size()), edges), &x, o);
  EXPECT_EQ(s.termination, Termination::kGradientTolerance) << "independent solve did not converge";
  return x[0];
}

TEST(Drpgo, EveryLocalSolveMatchesAnIndependentRebuild) {
  for (MeasurementType type : kAllMeasurementTypes) {
    MeasurementSet set = Sim(5, 12, 6);
    set.inter_robot.push_back({5, 2, 1, DistanceMeasurement{3.0}, 0, {}});  // a second sensor on a pair
    std::stable_sort(set.inter_robot.begin(), set.inter_robot.end(),
                     [](const auto& a, const auto& b) { return a.k < b.k; });
    if (type != MeasurementType::kPose) set = ProjectMeasurementSet(set, type);
    DrpgoOptions o;
    o.descent.epsilon = 1e-11;
    Drpgo drpgo(o);
    const PoseTable est = Estimates(drpgo, set);
    std::map<int, SE3> retained = set.initial;
    for (int k = 0; k <= set.LastStep(); ++k) {
      std::map<int, SE3> prior = retained;  // T̂_0j(k), formed by every robot before any solve
      if (k > 0) {
        for (const InterTimeRow& r : set.inter_time) {
          if (r.k == k) prior[r.robot] = retained.at(r.robot) * r.T_prev_curr;
        }
      }
      for (const auto& [i, T] : prior) {
        const SE3 expected = IndependentLocalSolve(i, k, set, prior);
        ASSERT_TRUE(est.at({i, k}).IsApprox(expected, 1e-7))
            << ToString(type) << " robot " << i << " k " << k;
        retained[i] = est.at({i, k});
      }
    }
  }
}

// Issue 16: the default local solver (LM) reaches Algorithm 1's minimizer on every G_i(k), for
// every type, on noisy simulated sets (3 seeds, 5 robots, with a second sensor on a pair) and on
// every committed set, the MR.CLAM excerpt's landmark sightings and a κ = 10 trial included,
// both at ε = 1e-10.
// Each solve stops at ‖grad f‖ ≤ ε, so the two differ by about ε/λ_min(H) per solve, and the
// chained priors carry it on.
// Study: protects against D-RPGO's default LM local solver leaving Algorithm 1's minimizer.
TEST(DrpgoStudy, LevenbergMarquardtEqualsAlgorithm1OnEveryLocalGraph) {
  std::vector<std::pair<std::string, MeasurementSet>> sets;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    for (MeasurementType type : kAllMeasurementTypes) {
      MeasurementSet set = Sim(5, 25, seed);
      set.inter_robot.push_back({5, 2, 1, DistanceMeasurement{3.0}, 0, {}});
      std::stable_sort(set.inter_robot.begin(), set.inter_robot.end(),
                       [](const auto& a, const auto& b) { return a.k < b.k; });
      if (type != MeasurementType::kPose) set = ProjectMeasurementSet(set, type);
      sets.emplace_back(std::string(ToString(type)) + " seed " + std::to_string(seed), set);
    }
  }
  // And the committed sets: tests/data/tiny and the golden sets (the MR.CLAM excerpt's real
  // distance, bearing and position rows, with its landmark sightings).
  // And kappa10_excerpt: a Fig. 7–8 trial at κ = 10, where Newton's model (the second-order
  // terms) taken from the first step led robot 4's solve at k = 16 to another minimizer, 0.93 m
  // from Algorithm 1's; LM takes them only once its steps are small (levenberg_marquardt.cpp).
  for (const std::string rel : {"tiny", "golden/sets/pose", "golden/sets/orientation", "golden/sets/position",
                                "golden/sets/bearing", "golden/sets/distance", "golden/sets/mrclam", "kappa10_excerpt"})
    sets.emplace_back(rel, ReadMeasurementSet(test::TestData(rel)));
  for (const auto& [name, set] : sets) {
    DrpgoOptions gd, lm;
    gd.descent.epsilon = lm.descent.epsilon = 1e-10;
    gd.local_solver = LocalSolver::kGradientDescent;
    Drpgo a(gd), b(lm);
    const RunResult ra = RunEstimator(a, set), rb = RunEstimator(b, set);
    long gd_iterations = 0, lm_iterations = 0;
    for (const StepOutput& s : ra.steps)
      for (const SolveSummary& x : s.solves) gd_iterations += x.iterations;
    for (const StepOutput& s : rb.steps)
      for (const SolveSummary& x : s.solves) {
        lm_iterations += x.iterations;
        EXPECT_EQ(x.termination, Termination::kGradientTolerance) << name;
      }
    double worst = 0;
    for (const auto& [id, T] : ra.estimates) {
      const SE3& U = rb.estimates.at(id);
      worst = std::max({worst, (T.translation() - U.translation()).norm(), SO3::Distance(T.rotation(), U.rotation())});
    }
    EXPECT_LT(worst, 1e-8) << name;
    if (gd_iterations > 0) {  // tiny's rows agree with its dead reckoning: nothing to iterate
      EXPECT_LT(lm_iterations, gd_iterations) << name;
    }
  }
}

TEST(Rpgo, AgreesWithGradientDescentOnEveryStep) {
  const MeasurementSet set = ProjectMeasurementSet(Sim(2, 6, 8), MeasurementType::kBearing);
  RpgoOptions lm, gd;
  lm.epsilon = gd.epsilon = 1e-11;
  gd.solver = RpgoSolver::kGradientDescent;
  Rpgo a(lm), b(gd);
  const PoseTable ea = Estimates(a, set), eb = Estimates(b, set);
  for (const auto& [id, T] : ea) EXPECT_TRUE(eb.at(id).IsApprox(T, 1e-7));
}

TEST(Drpgo, ChannelCountsAndFifteenNumbersPerNeighbour) {
  const MeasurementSet set = Sim(5, 100, 7);
  Drpgo drpgo;
  const RunResult r = RunEstimator(drpgo, set);
  const auto steps = set.RowsByStep();
  long total = 0;
  for (int k = 0; k <= set.LastStep(); ++k) {
    std::map<int, std::set<int>> nbrs;
    std::map<int, int> own;
    for (const InterRobotRow& row : steps[k].inter_robot) {
      nbrs[row.observer].insert(row.target);
      nbrs[row.target].insert(row.observer);
      ++own[row.observer];
    }
    for (const auto& [i, n] : nbrs) {
      const CommStats& c = r.steps[k].sent.at(i);
      EXPECT_EQ(c.messages, static_cast<long>(n.size()));  // one message per neighbour
      EXPECT_EQ(c.numbers, 6 * static_cast<long>(n.size()) + 6 * own[i]);
      EXPECT_LE(c.numbers, 15 * static_cast<long>(n.size()));  // Sec. 4.1
      total += c.messages;
    }
    EXPECT_EQ(r.steps[k].sent.size(), nbrs.size());  // robots without neighbours send nothing
    EXPECT_EQ(r.steps[k].solves.size(), nbrs.size());
  }
  EXPECT_GT(total, 100);
}

// Study (Monte Carlo): protects against rpgo or drpgo doing no better than dead reckoning, the
// papers' headline result (Knuth and Barooah 2013, Sec. 6).
TEST(RpgoDrpgoStudy, BeatDeadReckoningOnFiveRobots) {
  // 20 trials of 5 robots with pose measurements: mean final position error over robots
  // (docs/estimators.md has the 200-step numbers).
  double e_dr = 0, e_rpgo = 0, e_drpgo = 0;
  constexpr int K = 40;
  for (int t = 0; t < 20; ++t) {
    const MeasurementSet set = Sim(5, K, 100 + t);
    DeadReckoning dr;
    Rpgo rpgo;
    Drpgo drpgo;
    const PoseTable a = Estimates(dr, set), b = Estimates(rpgo, set), c = Estimates(drpgo, set);
    for (int i = 1; i <= 5; ++i) {
      const Vec3 truth = set.truth->at({i, K}).translation();
      e_dr += (a.at({i, K}).translation() - truth).norm();
      e_rpgo += (b.at({i, K}).translation() - truth).norm();
      e_drpgo += (c.at({i, K}).translation() - truth).norm();
    }
  }
  EXPECT_LT(e_rpgo, 0.8 * e_dr);
  EXPECT_LT(e_drpgo, 0.9 * e_dr);
  EXPECT_LE(e_rpgo, e_drpgo);  // the centralized solution uses every measurement
}

}  // namespace
}  // namespace mrloc
