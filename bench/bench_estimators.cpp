// Issue targets for the estimators: the mean time of one D-RPGO local solve (Algorithm 1 on
// G_i(k)) and one D-EPGO local solve (EPGO's LM) on identical G_i(k) with 1–4 neighbours, one
// `epgo` and one `mrpt` step at k = 50, 100, 200, one `iekf` step for 2 and 5 robots, and of one `rpgo` step (a warm-started re-solve of G(k)) at
// k = 50, 100 and 200, unit-weighted and weighted, on the simple simulator's 5-robot loops with
// pose measurements; and one `dmap` solve of a K = 10 window for 5, 10 and 18 robots in the
// distributed MAP paper's setting.
#include <benchmark/benchmark.h>

#include <random>

#include "datasets/sim/simulator.h"
#include "estimate/estimators/dmap.h"
#include "estimate/estimators/drpgo.h"
#include "estimate/estimators/epgo.h"
#include "estimate/estimators/iekf.h"
#include "estimate/estimators/mrpt.h"
#include "estimate/graph/epgo_cost.h"
#include "estimate/graph/graph.h"
#include "estimate/solvers/epgo_levenberg_marquardt.h"
#include "estimate/solvers/levenberg_marquardt.h"
#include "estimate/estimators/rpgo.h"
#include "estimate/graph/cost.h"
#include "estimate/graph/linearization.h"

namespace mrloc {
namespace {

// G_i(k) for robot i with N neighbours, as DrpgoAgent::Solve builds it: a pose prior per node
// and one pose measurement i → j per neighbour, all with the default simulator's noise. The
// start values (the priors) go to *x, in variable order.
MeasurementGraph LocalGraphOf(int neighbours, std::vector<SE3>* x, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0, 0.05);
  auto noise = [&] { return (Vec6() << n(rng), n(rng), n(rng), n(rng), n(rng), n(rng)).finished(); };
  std::vector<SE3> truth{SE3()};
  for (int j = 1; j <= neighbours; ++j) {
    truth.emplace_back(SO3::Exp(Vec3(0, 0, 0.7 * j)), Vec3(2.0 * j, std::sin(j), 0.3 * j));
  }
  MeasurementGraph g;
  g.AddNode(kGroundedNode);
  x->clear();
  for (int v = 0; v <= neighbours; ++v) {
    g.AddNode({v + 1, 0});
    x->push_back(Retract(truth[v], noise()));  // the prior T̂_0j(k), also the start
    g.AddEdge({kGroundedNode, {v + 1, 0}, PoseMeasurement{x->back()}, EdgeKind::kPrior});
  }
  for (int j = 1; j <= neighbours; ++j) {
    g.AddEdge({{1, 0}, {j + 1, 0}, PoseMeasurement{Retract(truth[0].Inverse() * truth[j], noise())}});
  }
  return g;
}

// One local solve of G_i(k) from the priors, by Arg 1: 0 Algorithm 1 (local_solver:
// gradient_descent), 1 Levenberg–Marquardt as drpgo runs it (levenberg_marquardt.h: unit
// weights, so with the second-order terms and the exact-Hessian fallback), 2 the same LM on JᵀJ
// alone (Gauss–Newton's model, before the second-order terms), all at the same ε.
void BM_DrpgoLocalSolve(benchmark::State& state) {
  const int neighbours = static_cast<int>(state.range(0));
  const bool lm = state.range(1) >= 1;
  std::vector<std::vector<SE3>> starts(16);
  std::vector<PoseGraphCost> costs;
  for (int s = 0; s < 16; ++s) costs.push_back(BuildCost(LocalGraphOf(neighbours, &starts[s], s)).cost);
  const GradientDescentOptions options = DrpgoOptions{}.descent;
  LevenbergMarquardtOptions lmo;
  lmo.epsilon = options.epsilon;
  lmo.second_order = state.range(1) == 1;
  long iterations = 0, solves = 0;
  for (auto _ : state) {
    const int s = static_cast<int>(solves++ % 16);
    std::vector<SE3> x = starts[s];
    iterations += lm ? MinimizeLevenbergMarquardt(costs[s], &x, lmo).iterations
                     : MinimizeGradientDescent(costs[s], &x, options).iterations;
    benchmark::DoNotOptimize(x);
  }
  state.counters["iterations"] = static_cast<double>(iterations) / static_cast<double>(solves);
}
BENCHMARK(BM_DrpgoLocalSolve)->ArgsProduct({{1, 2, 3, 4}, {0, 1, 2}})->Unit(benchmark::kMicrosecond);

// EPGO's Levenberg–Marquardt (depgo) on the same G_i(k): the paper's "comparable" time.
void BM_DepgoLocalSolve(benchmark::State& state) {
  const int neighbours = static_cast<int>(state.range(0));
  std::vector<std::vector<QuatPose>> starts(16);
  std::vector<EpgoCost> costs;
  for (int s = 0; s < 16; ++s) {
    std::vector<SE3> x;
    costs.push_back(BuildEpgoCost(LocalGraphOf(neighbours, &x, s), {}).cost);
    for (const SE3& T : x) starts[s].push_back(QuatPose::FromSE3(T));
  }
  long iterations = 0, solves = 0;
  for (auto _ : state) {
    const int s = static_cast<int>(solves++ % 16);
    std::vector<QuatPose> x = starts[s];
    EpgoCost cost = costs[s];
    iterations += MinimizeEpgo(&cost, &x, {}).iterations;
    benchmark::DoNotOptimize(x);
  }
  state.counters["lm_iterations"] = static_cast<double>(iterations) / static_cast<double>(solves);
}
BENCHMARK(BM_DepgoLocalSolve)->DenseRange(1, 4)->Unit(benchmark::kMicrosecond);

// The default simulator's 5-robot loops with pose measurements, steps 0..K.
MeasurementSet SimulatedLoops(int K) {
  SimOptions o;
  o.steps = K;
  return Simulate(o, 1);
}

// rpgo with options `ro` after steps 0..k − 1 of `set`.
Rpgo RpgoBefore(const RpgoOptions& ro, const MeasurementSet& set, const std::vector<StepRows>& steps, int k) {
  Rpgo rpgo(ro);
  rpgo.Reset({set.initial, set.initial_cov});
  for (int s = 0; s < k; ++s) rpgo.Step({s, steps[s]});
  return rpgo;
}

// Arg 1: 0 the paper's unit weights, 1 weighting: covariance (the simulator's covariances; LM
// without the exact-Hessian fallback, levenberg_marquardt.h).
void BM_RpgoStep(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const MeasurementSet set = SimulatedLoops(k);
  const auto steps = set.RowsByStep();
  RpgoOptions ro;
  if (state.range(1) == 1) ro.weighting = Weighting::kCovariance;
  const Rpgo before = RpgoBefore(ro, set, steps, k);
  long iterations = 0, runs = 0;
  for (auto _ : state) {
    state.PauseTiming();
    Rpgo rpgo = before;  // G(k−1) solved; time only step k
    state.ResumeTiming();
    const StepOutput out = rpgo.Step({k, steps[k]});
    iterations += out.solves[0].iterations;
    ++runs;
  }
  state.counters["nodes"] = 5.0 * (k + 1);
  state.counters["lm_iterations"] = static_cast<double>(iterations) / static_cast<double>(runs);
}
BENCHMARK(BM_RpgoStep)->ArgsProduct({{50, 100, 200}, {0, 1}})->Unit(benchmark::kMillisecond);

// One `rpgo` step with solver: incremental, averaged over the 250 steps after k = 200, 1,000 and
// 4,000 (one period of the loops, on which the robots drift apart and meet again: the work per
// step rises and falls with it), unit-weighted and weighted, on BM_RpgoStep's runs; arg 2 is the
// relinearization threshold's exponent (β = 10^-arg). Counters: blocks eliminated, solved and
// relinearized per step.
void BM_RpgoIncrementalStep(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  constexpr int kSteps = 250;
  const MeasurementSet set = SimulatedLoops(k + kSteps);
  const auto steps = set.RowsByStep();
  RpgoOptions ro;
  ro.solver = RpgoSolver::kIncremental;
  if (state.range(1) == 1) ro.weighting = Weighting::kCovariance;
  ro.relinearize_threshold = std::pow(10.0, -static_cast<double>(state.range(2)));
  Rpgo rpgo = RpgoBefore(ro, set, steps, k);
  long eliminated = 0, solved = 0, relinearized = 0, runs = 0;
  double gradient = 0;
  for (auto _ : state) {
    const StepOutput out = rpgo.Step({k + static_cast<int>(runs), steps[k + runs]});
    gradient = std::max(gradient, out.solves[0].final_gradient_norm);
    eliminated += rpgo.chain().stats().eliminated;
    solved += rpgo.chain().stats().substituted;
    relinearized += rpgo.chain().stats().relinearized;
    ++runs;
  }
  const auto per_step = [&](long n) { return static_cast<double>(n) / static_cast<double>(runs); };
  state.counters["eliminated"] = per_step(eliminated);
  state.counters["solved"] = per_step(solved);
  state.counters["relinearized"] = per_step(relinearized);
  state.counters["max_gradient"] = gradient;
}
BENCHMARK(BM_RpgoIncrementalStep)
    ->ArgsProduct({{200, 1000, 4000}, {0, 1}, {9, 6}})
    ->Iterations(250)
    ->Unit(benchmark::kMillisecond);

// One `epgo` step with solver: incremental, as BM_RpgoIncrementalStep (unit-weighted and
// weighted, β = 1e-9), on the same runs: the chain over EPGO's quaternion cost.
void BM_EpgoIncrementalStep(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  constexpr int kSteps = 250;
  const MeasurementSet set = SimulatedLoops(k + kSteps);
  const auto steps = set.RowsByStep();
  EpgoOptions eo;
  eo.method = EpgoSolver::kIncremental;
  if (state.range(1) == 1) eo.weighting = Weighting::kCovariance;
  Epgo epgo(eo);
  epgo.Reset({set.initial, set.initial_cov});
  for (int s = 0; s < k; ++s) epgo.Step({s, steps[s]});
  long eliminated = 0, relinearized = 0, runs = 0;
  double gradient = 0;
  for (auto _ : state) {
    const StepOutput out = epgo.Step({k + static_cast<int>(runs), steps[k + runs]});
    gradient = std::max(gradient, out.solves[0].final_gradient_norm);
    eliminated += epgo.chain().stats().eliminated;
    relinearized += epgo.chain().stats().relinearized;
    ++runs;
  }
  const auto per_step = [&](long n) { return static_cast<double>(n) / static_cast<double>(runs); };
  state.counters["eliminated"] = per_step(eliminated);
  state.counters["relinearized"] = per_step(relinearized);
  state.counters["max_gradient"] = gradient;
}
BENCHMARK(BM_EpgoIncrementalStep)
    ->ArgsProduct({{200, 1000, 4000}, {0, 1}})
    ->Iterations(250)
    ->Unit(benchmark::kMillisecond);

// One `epgo` step with the default solver (LM on all of G(k)), as BM_RpgoFullStepLong: G(k − 1)
// solved incrementally, then step k's LM re-solve from the same warm start as Epgo::Step's.
void BM_EpgoFullStepLong(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const MeasurementSet set = SimulatedLoops(k);
  const auto steps = set.RowsByStep();
  EpgoOptions eo;
  eo.method = EpgoSolver::kIncremental;
  Epgo before(eo);
  before.Reset({set.initial, set.initial_cov});
  for (int s = 0; s < k; ++s) before.Step({s, steps[s]});
  MeasurementGraph graph = before.graph();
  std::vector<QuatPose> warm = before.values();
  GrowGraph(set.initial, steps[k], &graph, set.initial_cov);
  const auto odometry = OdometryOf(StepInput{k, steps[k]}, set.initial);
  for (const auto& [robot, T] : set.initial)
    warm.push_back(Compose(warm[before.graph().IndexOf({robot, k - 1})], *odometry.at(robot)));
  const EpgoGraphCost g = BuildEpgoCost(graph, EpgoCostOptions{});
  std::vector<QuatPose> x0(g.cost.num_nodes());
  for (std::size_t u = 0; u < g.variable.size(); ++u)
    if (g.variable[u] != kGroundedIndex) x0[g.variable[u]] = warm[u];
  long iterations = 0, runs = 0;
  for (auto _ : state) {
    state.PauseTiming();
    EpgoCost cost = g.cost;
    std::vector<QuatPose> x = x0;
    state.ResumeTiming();
    iterations += MinimizeEpgo(&cost, &x, EpgoSolverOptions{}).iterations;
    ++runs;
  }
  state.counters["lm_iterations"] = static_cast<double>(iterations) / static_cast<double>(runs);
}
BENCHMARK(BM_EpgoFullStepLong)->Arg(200)->Arg(1000)->Arg(4000)->Iterations(3)->Unit(benchmark::kMillisecond);

// One `rpgo` step with the default solver (the full LM re-solve of G(k)) at k = 200, 1,000 and
// 4,000 on BM_RpgoIncrementalStep's run, unit-weighted: G(k − 1) is solved incrementally (a
// full run to k = 4,000 would take hours), then step k is the LM re-solve that Rpgo::Step does,
// from the same warm start (the step k − 1 solution and dead reckoning from it).
void BM_RpgoFullStepLong(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const MeasurementSet set = SimulatedLoops(k);
  const auto steps = set.RowsByStep();
  RpgoOptions ro;
  ro.solver = RpgoSolver::kIncremental;
  const Rpgo before = RpgoBefore(ro, set, steps, k);
  MeasurementGraph graph = before.graph();
  std::vector<SE3> warm = before.values();
  GrowGraph(set.initial, steps[k], &graph, set.initial_cov);
  const auto odometry = OdometryOf(StepInput{k, steps[k]}, set.initial);
  for (const auto& [robot, T] : set.initial)
    warm.push_back(warm[before.graph().IndexOf({robot, k - 1})] * *odometry.at(robot));
  long iterations = 0, runs = 0;
  for (auto _ : state) {
    state.PauseTiming();
    std::vector<SE3> values = warm;
    state.ResumeTiming();
    iterations += SolveGraph(graph, &values, RpgoOptions{}).iterations;
    ++runs;
  }
  state.counters["lm_iterations"] = static_cast<double>(iterations) / static_cast<double>(runs);
}
BENCHMARK(BM_RpgoFullStepLong)->Arg(200)->Arg(1000)->Arg(4000)->Iterations(3)->Unit(benchmark::kMillisecond);

// One epgo or mrpt step (a warm-started re-solve of G(k)), as BM_RpgoStep's unit-weighted case.
template <typename E>
void CentralizedStep(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  SimOptions o;
  o.steps = k;
  const MeasurementSet set = Simulate(o, 1);
  const auto steps = set.RowsByStep();
  E before;
  before.Reset({set.initial, set.initial_cov});
  for (int s = 0; s < k; ++s) before.Step({s, steps[s]});
  long iterations = 0, runs = 0;
  for (auto _ : state) {
    state.PauseTiming();
    E e = before;
    state.ResumeTiming();
    const StepOutput out = e.Step({k, steps[k]});
    iterations += out.solves[0].iterations;
    ++runs;
  }
  state.counters["nodes"] = 5.0 * (k + 1);
  state.counters["lm_iterations"] = static_cast<double>(iterations) / static_cast<double>(runs);
}
void BM_EpgoStep(benchmark::State& state) { CentralizedStep<Epgo>(state); }
void BM_MrptStep(benchmark::State& state) { CentralizedStep<Mrpt>(state); }
BENCHMARK(BM_MrptStep)->Arg(50)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EpgoStep)->Arg(50)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond);

// One IEKF step (prediction and every update of the step) for a team of 2 or 5 robots, on the
// simulator's covariances, averaged over steps 50–99; the filter's cost does not grow with k.
void BM_IekfStep(benchmark::State& state) {
  SimOptions o;
  o.robots = static_cast<int>(state.range(0));
  o.steps = 100;
  o.range = 100;  // every pair in range: 75 % of the pairs measured each step
  const MeasurementSet set = Simulate(o, 1);
  const auto steps = set.RowsByStep();
  Iekf f;
  f.Reset({set.initial, set.initial_cov});
  std::vector<Iekf> before;  // the filter before step 50 + i
  for (int s = 0; s < 100; ++s) {
    if (s >= 50) before.push_back(f);
    f.Step({s, steps[s]});
  }
  long updates = 0, runs = 0;
  for (auto _ : state) {
    const int s = 50 + static_cast<int>(runs % 50);
    state.PauseTiming();
    Iekf g = before[s - 50];
    state.ResumeTiming();
    benchmark::DoNotOptimize(g.Step({s, steps[s]}));
    updates += static_cast<long>(steps[s].inter_robot.size());
    ++runs;
  }
  state.counters["updates"] = static_cast<double>(updates) / static_cast<double>(runs);
}
BENCHMARK(BM_IekfStep)->Arg(2)->Arg(5)->Unit(benchmark::kMicrosecond);

// The paper's setting (configs/nerurkar2009/fig5.yaml) for N robots, shortened to the window.
SimOptions Nerurkar2009(int robots) {
  SimOptions o;
  o.robots = robots;
  o.steps = 9;
  o.dt = 0.05;
  o.path = SimPath::kSinusoid;
  o.speed = 4;
  o.spacing = 1.2;
  o.climb = 0;
  o.period = 10;
  o.range = 1000;
  o.drop_fraction = 0;
  o.both_directions = true;
  o.type = MeasurementType::kBearing;
  o.with_distance = true;
  o.odom_speed_fraction = 0.02;
  o.odom_yaw_rate_sigma = 0.0174533;
  o.odom_trans_sigma = 1e-3;
  o.odom_rot_sigma = 1e-4;
  o.meas_rot_sigma = 0.0174533;
  o.distance_sigma = 0;
  o.distance_fraction = 0.02;
  return o;
}

// One dmap solve (Alg. 1 with the DCG) of a full window of K = 10 steps from dead reckoning, for
// N = 5, 10, 18 robots; second argument 0: the paper's CG to 1e-12, 1: block Jacobi to 1e-8
// (the reproduction's), 2: N iterations (dmap-approx). Counters: LM and DCG iterations, and the
// operations and numbers sent per robot (the paper's O(K²N²) per robot).
void BM_DmapSolve(benchmark::State& state) {
  const int N = static_cast<int>(state.range(0));
  const MeasurementSet set = Simulate(Nerurkar2009(N), 1);
  const auto steps = set.RowsByStep();
  DmapOptions o;
  o.window = 0;
  if (state.range(1) == 1) {
    o.cg_preconditioner = DcgPreconditioner::kBlockJacobi;
    o.cg_tolerance = 1e-8;
  } else if (state.range(1) == 2) {
    o.cg_iterations = -1;
  }
  DmapWindow base(o, {set.initial, set.initial_cov});
  for (int k = 0; k < 10; ++k) base.AddStep({k, steps[static_cast<std::size_t>(k)]});
  base.team().TakeOperations();
  base.TakeSent();
  double lm = 0, cg = 0, ops = 0, numbers = 0, runs = 0;
  for (auto _ : state) {
    state.PauseTiming();
    DmapWindow w = base;
    state.ResumeTiming();
    const SolveSummary s = w.Solve();
    state.PauseTiming();
    lm += s.iterations;
    cg += static_cast<double>(s.linear_iterations);
    for (const auto& [robot, n] : w.team().TakeOperations()) ops += static_cast<double>(n) / N;
    for (const auto& [robot, c] : w.TakeSent()) numbers += static_cast<double>(c.numbers) / N;
    ++runs;
    state.ResumeTiming();
  }
  state.counters["lm_iterations"] = lm / runs;
  state.counters["dcg_iterations"] = cg / runs;
  state.counters["ops_per_robot"] = ops / runs;
  state.counters["numbers_per_robot"] = numbers / runs;
}
BENCHMARK(BM_DmapSolve)->ArgsProduct({{5, 10, 18}, {0, 1, 2}})->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace mrloc
