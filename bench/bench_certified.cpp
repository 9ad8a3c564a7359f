// Issue 21's benchmark: on the SE-Sync benchmark graphs (parking-garage.g2o, sphere2500.g2o and
// torus3D.g2o, as SE-Sync distributes them, in the directory $MRLOC_G2O_DIR), the time of
//   - BM_Certified: the certified solve (chordal start, Riemannian staircase, certificate,
//     rounding: certified_graph.h), the default `rpgo` `solver: certified` path;
//   - BM_LmChordal and BM_LmOdometry: rpgo's Levenberg–Marquardt (weighting: covariance) from the
//     chordal estimate and from odometry (the edges between consecutive vertex ids composed);
//   - BM_Ceres (when libceres-dev is installed): Ceres' Levenberg–Marquardt as its pose_graph_3d
//     example sets it up (quaternion manifold, residual [p̂_ab − p_ab; 2 vec(δq)] whitened by the
//     square root of the edge's information, the first vertex held constant, sparse normal
//     Cholesky, at most 200 iterations) from the file's vertex values: the reference;
// each with SE-Sync's objective F reached (counter F), and for the certified solve whether it was
// certified and its suboptimality bound. The graphs are imported as `mrloc import g2o` does.
// Arg: 0 garage, 1 sphere2500, 2 torus3D. Timings are comparable only within one run.
#include <benchmark/benchmark.h>
#ifdef MRLOC_HAVE_CERES
#include <ceres/ceres.h>
#endif

#include <cstdlib>
#include <map>

#include "datasets/io/g2o_io.h"
#include "estimate/estimators/rpgo.h"
#include "estimate/graph/certified_graph.h"
#include "estimate/graph/chordal.h"

namespace mrloc {
namespace {

constexpr const char* kFiles[] = {"parking-garage.g2o", "sphere2500.g2o", "torus3D.g2o"};

struct Loaded {
  MeasurementGraph graph;
  std::vector<SE3> odometry;
};

CostOptions Weighted() {
  CostOptions c;
  c.weighting = Weighting::kCovariance;
  return c;
}

// $MRLOC_G2O_DIR (the graphs are not part of the repository).
std::filesystem::path G2oDir() { return std::getenv("MRLOC_G2O_DIR"); }
// False, with the benchmark skipped, when $MRLOC_G2O_DIR is not set.
bool HaveGraphs(benchmark::State& state) {
  const char* env = std::getenv("MRLOC_G2O_DIR");
  if (env && *env) return true;
  state.SkipWithError("set MRLOC_G2O_DIR to the directory of parking-garage.g2o, sphere2500.g2o and torus3D.g2o");
  return false;
}

const Loaded& Load(long which) {
  static std::map<long, Loaded> cache;
  if (auto it = cache.find(which); it != cache.end()) return it->second;
  const G2oGraph g2o = ReadG2o(G2oDir() / kFiles[which]);
  const G2oImport imp = G2oToMeasurementSet(g2o);
  Loaded l;
  l.graph = BuildGraph(imp.set, 0);
  // Odometry: robot r is vertex ids[r − 1]; compose the edges between consecutive ids.
  std::map<std::pair<long, long>, SE3> edge;
  for (const G2oEdge& e : g2o.edges) edge.emplace(std::pair{e.from, e.to}, e.T_from_to);
  std::map<long, SE3> T;
  T[imp.ids.front()] = imp.set.initial.at(1);
  for (std::size_t r = 1; r < imp.ids.size(); ++r) {
    const long a = imp.ids[r - 1], b = imp.ids[r];
    if (auto f = edge.find({a, b}); f != edge.end()) {
      T[b] = T[a] * f->second;
    } else if (auto bk = edge.find({b, a}); bk != edge.end()) {
      T[b] = T[a] * bk->second.Inverse();
    } else {
      T[b] = imp.set.initial.at(static_cast<int>(r) + 1);  // no odometry edge: the file's value
    }
  }
  l.odometry.resize(l.graph.nodes().size());
  for (std::size_t u = 0; u < l.graph.nodes().size(); ++u) {
    const int robot = l.graph.nodes()[u].robot;
    l.odometry[u] = robot == 0 ? SE3() : T.at(imp.ids[static_cast<std::size_t>(robot - 1)]);
  }
  return cache.emplace(which, std::move(l)).first->second;
}

void BM_Certified(benchmark::State& state) {
  if (!HaveGraphs(state)) return;
  const Loaded& l = Load(state.range(0));
  CertifiedResult r;
  for (auto _ : state) {
    const std::vector<SE3> start = ChordalValues(l.graph, Weighted());
    benchmark::DoNotOptimize(SolveGraphCertified(l.graph, start, Weighted(), {}, &r));
  }
  state.SetLabel(kFiles[state.range(0)]);
  state.counters["F"] = r.objective;
  state.counters["certified"] = r.certified;
  state.counters["relative_bound"] = r.suboptimality_bound / r.objective;
  state.counters["rank"] = r.rank;
  state.counters["iterations"] = r.iterations;
  state.counters["cg_iterations"] = static_cast<double>(r.inner_iterations);
}

void RunLm(benchmark::State& state, bool chordal) {
  if (!HaveGraphs(state)) return;
  const Loaded& l = Load(state.range(0));
  RpgoOptions o;
  o.weighting = Weighting::kCovariance;
  std::vector<SE3> x;
  SolveSummary s;
  for (auto _ : state) {
    x = chordal ? ChordalValues(l.graph, Weighted()) : l.odometry;
    s = SolveGraph(l.graph, &x, o);
  }
  state.SetLabel(kFiles[state.range(0)]);
  state.counters["F"] = SyncObjectiveOf(l.graph, x, Weighted());
  state.counters["iterations"] = s.iterations;
  state.counters["gradient_norm"] = s.final_gradient_norm;
}

void BM_LmChordal(benchmark::State& state) { RunLm(state, true); }
void BM_LmOdometry(benchmark::State& state) { RunLm(state, false); }

#ifdef MRLOC_HAVE_CERES
struct ErrorTerm {
  Eigen::Vector3d p_ab;
  Eigen::Quaterniond q_ab;
  Mat6 sqrt_information;
  template <typename T>
  bool operator()(const T* pa, const T* qa, const T* pb, const T* qb, T* out) const {
    Eigen::Map<const Eigen::Matrix<T, 3, 1>> p_a(pa), p_b(pb);
    Eigen::Map<const Eigen::Quaternion<T>> q_a(qa), q_b(qb);
    const Eigen::Quaternion<T> q_a_inv = q_a.conjugate();
    const Eigen::Quaternion<T> q_ab_est = q_a_inv * q_b;
    const Eigen::Matrix<T, 3, 1> p_ab_est = q_a_inv * (p_b - p_a);
    const Eigen::Quaternion<T> dq = q_ab.template cast<T>() * q_ab_est.conjugate();
    Eigen::Map<Eigen::Matrix<T, 6, 1>> r(out);
    r.template head<3>() = p_ab_est - p_ab.template cast<T>();
    r.template tail<3>() = T(2.0) * dq.vec();
    r.applyOnTheLeft(sqrt_information.template cast<T>());
    return true;
  }
};

void BM_Ceres(benchmark::State& state) {
  if (!HaveGraphs(state)) return;
  const G2oGraph g2o = ReadG2o(G2oDir() / kFiles[state.range(0)]);
  std::map<long, std::size_t> index;
  for (const G2oVertex& v : g2o.vertices) index.emplace(v.id, index.size());
  std::vector<Eigen::Vector3d> p(g2o.vertices.size());
  std::vector<Eigen::Quaterniond> q(g2o.vertices.size());
  ceres::Solver::Summary summary;
  for (auto _ : state) {
    for (std::size_t k = 0; k < g2o.vertices.size(); ++k) {
      p[k] = g2o.vertices[k].T_0v.translation();
      q[k] = Eigen::Quaterniond(g2o.vertices[k].T_0v.rotation().matrix());
    }
    ceres::Problem problem;
    ceres::Manifold* quaternion = new ceres::EigenQuaternionManifold;
    for (const G2oEdge& e : g2o.edges) {
      const std::size_t a = index.at(e.from), b = index.at(e.to);
      const Mat6 L = e.information.llt().matrixL().transpose();
      auto* cost = new ceres::AutoDiffCostFunction<ErrorTerm, 6, 3, 4, 3, 4>(
          new ErrorTerm{e.T_from_to.translation(), Eigen::Quaterniond(e.T_from_to.rotation().matrix()), L});
      problem.AddResidualBlock(cost, nullptr, p[a].data(), q[a].coeffs().data(), p[b].data(), q[b].coeffs().data());
      problem.SetManifold(q[a].coeffs().data(), quaternion);
      problem.SetManifold(q[b].coeffs().data(), quaternion);
    }
    problem.SetParameterBlockConstant(p[0].data());
    problem.SetParameterBlockConstant(q[0].coeffs().data());
    ceres::Solver::Options options;
    options.max_num_iterations = 200;
    options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    ceres::Solve(options, &problem, &summary);
  }
  // SE-Sync's F of the result (κ, τ from each edge's information, as G2oToMeasurementSet's
  // covariances give them to certified_graph.h).
  double F = 0;
  for (const G2oEdge& e : g2o.edges) {
    const std::size_t a = index.at(e.from), b = index.at(e.to);
    const Mat6 S = e.information.inverse();
    const double kappa = 3 / (2 * S.bottomRightCorner<3, 3>().trace()), tau = 3 / S.topLeftCorner<3, 3>().trace();
    const Mat3 Ra = q[a].normalized().toRotationMatrix(), Rb = q[b].normalized().toRotationMatrix();
    F += kappa * (Rb - Ra * e.T_from_to.rotation().matrix()).squaredNorm() +
         tau * (p[b] - p[a] - Ra * e.T_from_to.translation()).squaredNorm();
  }
  state.SetLabel(kFiles[state.range(0)]);
  state.counters["F"] = F;
  state.counters["iterations"] = static_cast<double>(summary.iterations.size());
  state.counters["converged"] = summary.termination_type == ceres::CONVERGENCE;
}

BENCHMARK(BM_Ceres)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->Iterations(1);
#endif

BENCHMARK(BM_Certified)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_LmChordal)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_LmOdometry)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace mrloc
