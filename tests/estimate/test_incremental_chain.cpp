// rpgo's `solver: incremental` (solvers/incremental_chain.h, issue 16): the same estimate as the
// full Levenberg–Marquardt re-solve of G(k) at every step, on every type and committed set; the
// gradient and cost it keeps per block equal those of the whole graph evaluated from scratch; the
// newest block's covariance equals H⁻¹'s; noise-free sets recovered exactly; bad edges refused;
// on 100 steps of MR.CLAM Dataset 7, where G(k) is not convex, it converges at every step to a
// cost no higher than LM's. epgo's chain (the same template over EPGO's cost): the full re-solve's
// estimates and costs, its kept sums, and LM's function-tolerance stops on Dataset 7.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>

#include "common/test_util.h"
#include "datasets/io/measurement_io.h"
#include "datasets/sim/simulator.h"
#include "estimate/common/error.h"
#include "estimate/estimators/epgo.h"
#include "estimate/estimators/rpgo.h"
#include "estimate/graph/linearization.h"
#include "estimate/graph/project.h"
#include "estimate/solvers/incremental_chain.h"

namespace mrloc {
namespace {

MeasurementSet Sim(int robots, int steps, std::uint64_t seed, bool noise = true) {
  SimOptions o;
  o.robots = robots;
  o.steps = steps;
  if (!noise) o.odom_rot_sigma = o.odom_trans_sigma = o.meas_rot_sigma = o.meas_trans_sigma = o.distance_sigma = 0;
  return Simulate(o, seed);
}

double Worst(const SE3& a, const SE3& b) {
  return std::max((a.translation() - b.translation()).norm(), SO3::Distance(a.rotation(), b.rotation()));
}

// Every type (2 seeds), unit-weighted and weighted, and the committed sets (the MR.CLAM excerpt's
// real bearings and distances with its landmark sightings), unit-weighted.
struct Case {
  std::string name;
  MeasurementSet set;
  Weighting weighting = Weighting::kUnit;
};
// The size knob of the tests below (tests/CMakeLists.txt, "tiers"): the study size runs in
// Release, the reduced size is a unit test that the sanitizer pass runs too.
struct Size {
  int seeds;            // simulated sets per type, each unit-weighted and weighted
  int steps;            // steps of each simulated set
  bool committed_sets;  // also the goldens' pose, bearing and distance sets and the MR.CLAM excerpt
                        // (tiny always)
};
void PrintTo(const Size& z, std::ostream* os) { *os << z.seeds << "x" << z.steps; }  // seeds x steps
constexpr Size kStudySize{2, 40, true};
constexpr Size kReducedSize{1, 12, false};

std::vector<Case> Cases(const Size& z) {
  std::vector<Case> cases;
  for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(z.seeds); ++seed) {
    for (MeasurementType type : kAllMeasurementTypes) {
      MeasurementSet set = Sim(4, z.steps, seed);
      if (type != MeasurementType::kPose) set = ProjectMeasurementSet(set, type);
      const std::string name = std::string(ToString(type)) + " seed " + std::to_string(seed);
      cases.push_back({name, set, Weighting::kUnit});
      cases.push_back({name + " weighted", set, Weighting::kCovariance});
    }
  }
  const std::vector<std::string> committed = {"tiny", "golden/sets/pose", "golden/sets/bearing",
                                              "golden/sets/distance", "golden/sets/mrclam"};
  for (const std::string& rel : committed)
    if (z.committed_sets || rel == "tiny") cases.push_back({rel, ReadMeasurementSet(test::TestData(rel)), Weighting::kUnit});
  return cases;
}

// The steps k < n of a set (Dataset 7's excerpt at a reduced size).
MeasurementSet FirstSteps(MeasurementSet set, int n) {
  const auto late = [n](const auto& row) { return row.k >= n; };
  std::erase_if(set.inter_time, late);
  std::erase_if(set.inter_robot, late);
  std::erase_if(set.landmark_rows, late);
  set.truth.reset();
  set.outliers.reset();
  return set;
}

class RpgoIncremental : public ::testing::TestWithParam<Size> {};
class EpgoIncremental : public ::testing::TestWithParam<Size> {};
INSTANTIATE_TEST_SUITE_P(Study, RpgoIncremental, ::testing::Values(kStudySize));
INSTANTIATE_TEST_SUITE_P(Reduced, RpgoIncremental, ::testing::Values(kReducedSize));
INSTANTIATE_TEST_SUITE_P(Study, EpgoIncremental, ::testing::Values(kStudySize));
INSTANTIATE_TEST_SUITE_P(Reduced, EpgoIncremental, ::testing::Values(kReducedSize));

// Every step's estimate (the newest nodes of the minimizer of G(k)) equals the full LM re-solve's,
// on every type (2 seeds at the study size), unit-weighted and weighted, and on the committed sets
// (the MR.CLAM excerpt's real bearings and distances with its landmark sightings). Both stop at
// ε = 1e-10, so they differ by about ε/λ_min(H); worst seen 2.9e-9. Weighted, the newest
// covariances agree too.
// Protects against an incremental chain that drifts from the full re-solve (a stale block, a lost
// edge, a wrong kept sum).
TEST_P(RpgoIncremental, EqualsTheFullReSolveAtEveryStep) {
  const std::vector<Case> cases = Cases(GetParam());
  for (const auto& [name, set, weighting] : cases) {
    RpgoOptions full, inc;
    full.epsilon = inc.epsilon = 1e-10;
    full.weighting = inc.weighting = weighting;
    // Weighted: priors of σ = 1e-3 rather than 1e-6, whose 1e12 weights put the rounding floor of
    // ‖grad f‖ near 1e-3, where LM stops (levenberg_marquardt.h) while the chain goes on to β.
    full.known_prior_sigma = inc.known_prior_sigma = 1e-3;
    inc.solver = RpgoSolver::kIncremental;
    Rpgo a(full), b(inc);
    const RunResult ra = RunEstimator(a, set), rb = RunEstimator(b, set);
    ASSERT_EQ(ra.estimates.size(), rb.estimates.size()) << name;
    double worst = 0;
    for (const auto& [id, T] : ra.estimates) worst = std::max(worst, Worst(T, rb.estimates.at(id)));
    EXPECT_LT(worst, 1e-8) << name;
    for (const StepOutput& s : rb.steps) {
      ASSERT_EQ(s.solves.size(), 1u);
      EXPECT_NE(s.solves[0].termination, Termination::kMaxIterations) << name;
      EXPECT_NE(s.solves[0].termination, Termination::kNoProgress) << name;
    }
    if (weighting == Weighting::kCovariance) {
      ASSERT_EQ(ra.covariances.size(), rb.covariances.size()) << name;
      for (const auto& [id, P] : ra.covariances)
        EXPECT_LT((P - rb.covariances.at(id)).norm(), 1e-6 * P.norm()) << name << " k " << id.k;
    }
  }
}

// epgo's solver: incremental, the same chain over EPGO's quaternion cost (epgo_cost.h): every
// step's estimate equals the full LM re-solve's, on every type (2 seeds), unit-weighted and
// weighted, and on the committed sets, at every step where LM reaches ε = 1e-10 (its function
// tolerance off). Elsewhere (511 of 1,080 steps) LM stops at no progress, short of ε at its
// rounding floor (unit weights: ‖grad f‖ up to 9e-9, 1.2e-7 from the chain's estimate, whose
// ‖grad f‖ stays below 1e-9); the costs agree at every step.
TEST_P(EpgoIncremental, EqualsTheFullReSolveAtEveryStep) {
  const std::vector<Case> cases = Cases(GetParam());
  double worst = 0;
  int lm_short = 0, steps = 0;
  for (const auto& [name, set, weighting] : cases) {
    EpgoOptions full, inc;
    full.solver.epsilon = inc.solver.epsilon = 1e-10;
    full.solver.function_tolerance = inc.solver.function_tolerance = 0;  // off
    full.solver.max_iterations = 1000;
    full.weighting = inc.weighting = weighting;
    full.known_prior_sigma = inc.known_prior_sigma = 1e-3;  // as rpgo's test above
    inc.method = EpgoSolver::kIncremental;
    Epgo a(full), b(inc);
    const RunResult ra = RunEstimator(a, set), rb = RunEstimator(b, set);
    ASSERT_EQ(ra.estimates.size(), rb.estimates.size()) << name;
    ASSERT_EQ(ra.steps.size(), rb.steps.size()) << name;
    for (std::size_t k = 0; k < rb.steps.size(); ++k, ++steps) {
      const SolveSummary &sa = ra.steps[k].solves.at(0), &sb = rb.steps[k].solves.at(0);
      EXPECT_TRUE(sb.termination == Termination::kGradientTolerance || sb.termination == Termination::kStepTolerance)
          << name << " k " << k << ": " << ToString(sb.termination);
      // Weighted, the 1e6 weights put ‖grad f‖ at a step of β near 1e-6: the chain stops on β there.
      if (weighting == Weighting::kUnit) {
        EXPECT_LT(sb.final_gradient_norm, 1e-9) << name << " k " << k;
      }
      EXPECT_NEAR(sb.final_cost, sa.final_cost, 1e-9 * (1 + sa.final_cost)) << name << " k " << k;
      if (sa.termination != Termination::kGradientTolerance) {
        ++lm_short;
        continue;
      }
      for (const auto& [id, T] : ra.estimates)
        if (id.k == static_cast<int>(k)) worst = std::max(worst, Worst(T, rb.estimates.at(id)));
    }
  }
  EXPECT_LT(worst, 5e-8);  // seen 2.0e-8: ε/λ_min(H), EPGO's rotation curvature a quarter of rpgo's
  EXPECT_LT(lm_short, 0.6 * steps);  // seen 511 of 1,080 steps at the study size
  std::printf("worst difference from LM where LM reached ε: %.2g; LM short of ε at %d steps\n", worst, lm_short);
}

// The cost and ‖grad f‖ kept per block equal EPGO's cost of the whole G(k) evaluated from scratch
// (the sign rule applied at the warm start, where the chain applies it), and its gradient by
// central differences of Plus at epgo's values.
TEST(EpgoIncrementalChain, KeptCostAndGradientEqualAFreshEvaluation) {
  const MeasurementSet set = Sim(3, 30, 5);
  const auto steps = set.RowsByStep();
  EpgoOptions o;
  o.method = EpgoSolver::kIncremental;
  Epgo epgo(o);
  epgo.Reset({set.initial, set.initial_cov});
  for (int k = 0; k < static_cast<int>(steps.size()); ++k) {
    const SolveSummary s = epgo.Step({k, steps[k]}).solves.at(0);
    EpgoGraphCost g = BuildEpgoCost(epgo.graph(), o.Cost());
    std::vector<QuatPose> x(epgo.values().begin() + 1, epgo.values().end());  // node u is variable u − 1
    g.cost.AlignSigns(x);
    const double f = g.cost.Cost(x);
    EXPECT_NEAR(s.final_cost, f, 1e-12 * (1 + f)) << "k " << k;
    double grad_sq = 0;
    const double h = 1e-6;
    for (std::size_t v = 0; v < x.size(); ++v) {
      for (int j = 0; j < 6; ++j) {
        std::vector<QuatPose> plus = x, minus = x;
        plus[v] = Plus(x[v], h * Vec6::Unit(j));
        minus[v] = Plus(x[v], -h * Vec6::Unit(j));
        const double d = (g.cost.Cost(plus) - g.cost.Cost(minus)) / (2 * h);
        grad_sq += d * d;
      }
    }
    EXPECT_NEAR(s.final_gradient_norm, std::sqrt(grad_sq), 1e-6) << "k " << k;
    EXPECT_GE(s.initial_cost, s.final_cost - 1e-15) << "k " << k;
  }
}

// The size knob of the Dataset 7 tests: all 100 steps of the excerpt (study), or the first 35,
// past the first stationary points at k = 31 (reduced, also under the sanitizers).
class Dataset7 : public ::testing::TestWithParam<int> {};
INSTANTIATE_TEST_SUITE_P(Study, Dataset7, ::testing::Values(100));
INSTANTIATE_TEST_SUITE_P(Reduced, Dataset7, ::testing::Values(35));

// With epgo's defaults (function tolerance 1e-12 for both) on the first 100 steps of MR.CLAM
// Dataset 7 (tests/data/mrclam7_k100, landmarks gated at 0.5 rad): the chain stops as LM does, on
// the function tolerance (or ε), at every step, at LM's cost to 1e-10 relative and within 1e-4
// of its estimates. Without the function tolerance the chain runs to max_iterations there.
TEST_P(Dataset7, EpgoIncrementalStopsAsLmDoes) {
  const int n = GetParam();
  const MeasurementSet set = FirstSteps(ReadMeasurementSet(test::TestData("mrclam7_k100")), n);
  EpgoOptions full, inc;
  full.landmark_gate = inc.landmark_gate = 0.5;
  inc.method = EpgoSolver::kIncremental;
  Epgo a(full), b(inc);
  const RunResult ra = RunEstimator(a, set), rb = RunEstimator(b, set);
  ASSERT_EQ(rb.steps.size(), static_cast<std::size_t>(n));
  double worst_cost = 0, worst = 0;
  for (std::size_t k = 0; k < rb.steps.size(); ++k) {
    const SolveSummary &sa = ra.steps[k].solves.at(0), &sb = rb.steps[k].solves.at(0);
    EXPECT_TRUE(sb.termination == Termination::kFunctionTolerance ||
                sb.termination == Termination::kGradientTolerance)
        << "k " << k << ": " << ToString(sb.termination);
    worst_cost = std::max(worst_cost, std::abs(sb.final_cost - sa.final_cost) / (1 + sa.final_cost));
  }
  for (const auto& [id, T] : ra.estimates) worst = std::max(worst, Worst(T, rb.estimates.at(id)));
  std::printf("worst relative cost difference %.2g, estimate difference %.2g\n", worst_cost, worst);
  EXPECT_LT(worst_cost, 1e-10);  // seen 1.7e-13
  EXPECT_LT(worst, 1e-4);        // seen 3.4e-6: both stop short of ε on a flat G(k)
}

// The first 100 steps of MR.CLAM Dataset 7 (5 robots, real bearings and distances, 1,071 landmark
// sightings gated at 0.5 rad as configs/mrclam/estimators.yaml does; tests/data/mrclam7_k100).
// With the paper's unit weights G(k) is not convex there: from k = 31 to 91 the full LM re-solve
// stops at stationary points of higher cost than the chain's, the chain's among them saddle points
// that Gauss–Newton converges to and the damped exact Hessians leave. The chain converges at
// every step (before the damping, step 31 ran out of rounds), its cost is never above LM's, and
// where the two costs agree so do the estimates.
// Protects against the chain stopping at max_iterations or at a saddle point: before f2959f1's
// damping it ran out of rounds at k = 31, which the reduced size (35 steps) includes.
TEST_P(Dataset7, RpgoIncrementalConvergesOnEveryStep) {
  const int n = GetParam();
  const MeasurementSet set = FirstSteps(ReadMeasurementSet(test::TestData("mrclam7_k100")), n);
  RpgoOptions full, inc;
  full.epsilon = inc.epsilon = 1e-10;
  full.landmark_gate = inc.landmark_gate = 0.5;
  inc.solver = RpgoSolver::kIncremental;
  Rpgo a(full), b(inc);
  const RunResult ra = RunEstimator(a, set), rb = RunEstimator(b, set);
  ASSERT_EQ(ra.steps.size(), static_cast<std::size_t>(n));
  ASSERT_EQ(rb.steps.size(), static_cast<std::size_t>(n));
  std::vector<bool> equal_cost(static_cast<std::size_t>(n), false);
  for (std::size_t k = 0; k < rb.steps.size(); ++k) {
    const SolveSummary &sa = ra.steps[k].solves.at(0), &sb = rb.steps[k].solves.at(0);
    EXPECT_NE(sb.termination, Termination::kMaxIterations) << "k " << k;
    EXPECT_NE(sb.termination, Termination::kNoProgress) << "k " << k;
    const double tol = 1e-9 * (1 + sa.final_cost);
    EXPECT_LE(sb.final_cost, sa.final_cost + tol) << "k " << k;
    equal_cost[k] = std::abs(sb.final_cost - sa.final_cost) <= tol;
  }
  const auto equal = std::count(equal_cost.begin(), equal_cost.end(), true);
  double worst = 0;
  for (const auto& [id, T] : ra.estimates)
    if (equal_cost.at(static_cast<std::size_t>(id.k))) worst = std::max(worst, Worst(T, rb.estimates.at(id)));
  EXPECT_GE(equal, n == 100 ? 39 : 1);  // LM's stationary points above the chain's begin at k = 31
  EXPECT_LT(worst, 1e-8);
  std::printf("steps with LM's cost: %ld of %d, worst difference there %.2g\n", equal, n, worst);
}

// The cost and ‖grad f‖ the chain keeps per block (a tree of partial sums updated only where the
// estimate moved) equal those of the whole G(k) evaluated from scratch at rpgo's values, at every
// step; the initial cost equals f at the warm start.
TEST(RpgoIncrementalChain, KeptCostAndGradientEqualAFreshEvaluation) {
  const MeasurementSet set = ProjectMeasurementSet(Sim(3, 60, 5), MeasurementType::kBearing);
  const auto steps = set.RowsByStep();
  RpgoOptions o;
  o.solver = RpgoSolver::kIncremental;
  Rpgo rpgo(o);
  rpgo.Reset({set.initial, set.initial_cov});
  for (int k = 0; k < static_cast<int>(steps.size()); ++k) {
    const SolveSummary s = rpgo.Step({k, steps[k]}).solves.at(0);
    const GraphCost g = BuildCost(rpgo.graph());
    const std::vector<SE3> x(rpgo.values().begin() + 1, rpgo.values().end());  // node u is variable u − 1
    std::vector<Vec6> grad;
    const double f = g.cost.CostAndGradient(x, &grad);
    EXPECT_NEAR(s.final_cost, f, 1e-12 * (1 + f)) << "k " << k;
    EXPECT_NEAR(s.final_gradient_norm, GradientNorm(grad), 1e-12) << "k " << k;
    EXPECT_GE(s.initial_cost, s.final_cost - 1e-15) << "k " << k;
  }
}

// Noise-free measurements from a far start (0.3 rad and 0.5 m off per node, against the
// truth's dead reckoning): the chain recovers the truth, through backtracking where a
// Gauss–Newton step goes uphill.
TEST(IncrementalChain, RecoversANoiseFreeGraphFromAFarStart) {
  for (MeasurementType type : {MeasurementType::kPose, MeasurementType::kBearing, MeasurementType::kDistance}) {
    MeasurementSet set = Sim(3, 15, 9, /*noise=*/false);
    if (type != MeasurementType::kPose) set = ProjectMeasurementSet(set, type);
    const MeasurementGraph graph = BuildGraph(set, set.LastStep());
    const GraphCost g = BuildCost(graph);
    IncrementalChain chain(3);
    std::mt19937 rng(3);
    std::normal_distribution<double> n(0, 1);
    const IncrementalOptions o;
    // Edges by step: every edge's newest end decides its step (variable v: step v / 3).
    std::vector<std::vector<CostEdge>> by_step(set.LastStep() + 1);
    for (const CostEdge& e : g.cost.edges()) by_step[std::max(e.u, e.v) / 3].push_back(e);
    for (int k = 0; k <= set.LastStep(); ++k) {
      std::vector<SE3> warm;
      for (int i = 0; i < 3; ++i) {
        const SE3& T = set.truth->at({graph.nodes()[1 + 3 * k + i].robot, k});
        warm.push_back(Retract(T, Vec6(0.5 * n(rng), 0.5 * n(rng), 0, 0, 0, 0.3 * n(rng))));
      }
      const SolveSummary s = chain.AddStep(warm, by_step[k], o);
      EXPECT_EQ(s.termination, Termination::kGradientTolerance) << ToString(type) << " k " << k;
    }
    double worst = 0;
    for (int v = 0; v < 3 * (set.LastStep() + 1); ++v)
      worst = std::max(worst, Worst(chain.ValueOf(v), set.truth->at(graph.nodes()[v + 1])));
    EXPECT_LT(worst, 1e-7) << ToString(type);
  }
}

// What the chain refuses: an edge two steps back, one that skips the newest step, and a robot
// with no edge (its information is singular).
TEST(IncrementalChain, RefusesEdgesItCannotChainAndSingularSteps) {
  const std::vector<SE3> warm(2);
  const IncrementalOptions o;
  IncrementalChain chain(2);
  const CostEdge prior0{kGroundedIndex, 0, PoseMeasurement{SE3()}};
  const CostEdge prior1{kGroundedIndex, 1, PoseMeasurement{SE3()}};
  chain.AddStep(warm, std::vector<CostEdge>{prior0, prior1}, o);
  chain.AddStep(warm, std::vector<CostEdge>{{0, 2, PoseMeasurement{SE3()}}, {1, 3, PoseMeasurement{SE3()}}}, o);
  EXPECT_THROW(chain.AddStep(warm, std::vector<CostEdge>{{0, 4, PoseMeasurement{SE3()}}}, o), InputError);
  IncrementalChain lone(2);
  EXPECT_THROW(lone.AddStep(warm, std::vector<CostEdge>{prior0}, o), InputError);
  IncrementalOptions bad;
  bad.relinearize_threshold = 0;
  EXPECT_THROW(bad.Validate(), UsageError);
}

// The work per step does not grow with k. On the simulator's loops the robots drift apart and
// meet again every 250 steps (50 s), and each meeting moves the poses since the last one, as a
// loop closure does: the blocks eliminated per step rise and fall with that period. Over the
// third period they average no more than 1.5× the first's, while a full re-solve factors all
// 5(k + 1) nodes at every LM iteration (bench/BM_RpgoIncrementalStep times it to k = 4,000).
// Study: protects against an incremental step whose work grows with k (a full re-solve in disguise).
TEST(RpgoIncrementalStudy, WorkPerStepDoesNotGrowWithK) {
  const MeasurementSet set = Sim(5, 749, 1);
  const auto steps = set.RowsByStep();
  RpgoOptions o;
  o.solver = RpgoSolver::kIncremental;
  Rpgo rpgo(o);
  rpgo.Reset({set.initial, set.initial_cov});
  std::vector<long> per_period(3, 0);
  for (int k = 0; k < static_cast<int>(steps.size()); ++k) {
    rpgo.Step({k, steps[k]});
    per_period[k / 250] += rpgo.chain().stats().eliminated;
  }
  EXPECT_LT(per_period[2], 1.5 * static_cast<double>(per_period[0]));
  EXPECT_LT(per_period[2] / 250, 500);  // fewer than one factorization of G(500) (LM: 6–9 per step)
}

}  // namespace
}  // namespace mrloc
