// The certified solver (solvers/sync_problem.h, solvers/certified.h, graph/certified_graph.h;
// SE-Sync, Rosen et al., IJRR 2019): the objective's three forms agree and the eliminated
// translations are optimal; the Riemannian gradient and Hessian match finite differences; a
// noise-free graph is certified at its truth; a deliberately non-optimal critical point (a ring
// wound once around the circle) fails the certificate and the staircase escapes it to the
// certified optimum; on low-noise 2-D and 3-D graphs the certified estimate is the local
// solver's (to O(σ²): the two objectives agree to second order under isotropic covariances) and
// never worse in F; non-pose edges and option clashes are refused; rpgo reports the certificate.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "common/test_util.h"
#include "estimate/common/error.h"
#include "estimate/estimators/rpgo.h"
#include "estimate/graph/certified_graph.h"
#include "estimate/graph/chordal.h"
#include "estimate/solvers/certified.h"
#include "estimate/solvers/sync_problem.h"
#include "datasets/sim/simulator.h"

namespace mrloc {
namespace {

Eigen::MatrixXd RandomRotation(int d, std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  if (d == 2) {
    const double a = n(rng);
    return (Eigen::Matrix2d() << std::cos(a), -std::sin(a), std::sin(a), std::cos(a)).finished();
  }
  return SO3::Exp(Vec3(n(rng), n(rng), n(rng))).matrix();
}

// A random connected problem on n nodes with some s̃ offsets (merged ends).
std::vector<SyncEdge> RandomEdges(int n, int d, std::mt19937& rng) {
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> w(0.5, 3);
  std::vector<SyncEdge> edges;
  auto add = [&](int i, int j, bool with_s) {
    SyncEdge e;
    e.i = i;
    e.j = j;
    e.R = RandomRotation(d, rng);
    e.t = Eigen::VectorXd::NullaryExpr(d, [&] { return g(rng); });
    if (with_s) e.s = Eigen::VectorXd::NullaryExpr(d, [&] { return g(rng); });
    e.kappa = w(rng);
    e.tau = w(rng);
    edges.push_back(e);
  };
  for (int i = 0; i + 1 < n; ++i) add(i, i + 1, i % 3 == 0);
  add(n - 1, 0, false);
  add(1, n - 2, true);
  return edges;
}

// A random point of St(d, r)ⁿ (blocks with orthonormal rows) and a random tangent vector there.
Eigen::MatrixXd RandomPoint(const SyncProblem& p, int r, std::mt19937& rng) {
  std::normal_distribution<double> g(0, 1);
  const Eigen::MatrixXd A = Eigen::MatrixXd::NullaryExpr(p.d() * p.n(), r, [&] { return g(rng); });
  return p.Retract(A, Eigen::MatrixXd::Zero(A.rows(), r));
}

TEST(SyncProblem, TheObjectivesFormsAgreeAndTheTranslationsAreOptimal) {
  std::mt19937 rng(3);
  for (const int d : {2, 3}) {
    const std::vector<SyncEdge> edges = RandomEdges(7, d, rng);
    const SyncProblem p(7, d, edges);
    Eigen::MatrixXd Rt(d * 7, d);
    for (int i = 0; i < 7; ++i) Rt.middleRows(d * i, d) = RandomRotation(d, rng).transpose();
    const Eigen::MatrixXd t = p.Translations(Rt);
    const double F = SyncObjective(edges, Rt, t);
    EXPECT_NEAR(p.Objective(Rt), F, 1e-10 * F) << "d " << d;
    EXPECT_NEAR((Rt.transpose() * p.QProduct(Rt)).trace(), F, 1e-10 * F) << "d " << d;
    EXPECT_EQ(t.row(0).norm(), 0);
    // ∂F/∂t = 0 at the eliminated translations (central differences).
    for (int i = 1; i < 7; ++i)
      for (int a = 0; a < d; ++a) {
        Eigen::MatrixXd tp = t, tm = t;
        tp(i, a) += 1e-5;
        tm(i, a) -= 1e-5;
        EXPECT_NEAR((SyncObjective(edges, Rt, tp) - SyncObjective(edges, Rt, tm)) / 2e-5, 0, 1e-6);
      }
  }
}

TEST(SyncProblem, GradientAndHessianMatchFiniteDifferences) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0, 1);
  for (const int d : {2, 3}) {
    const SyncProblem p(6, d, RandomEdges(6, d, rng));
    for (const int r : {d, 5}) {
      const Eigen::MatrixXd X = RandomPoint(p, r, rng);
      const Eigen::MatrixXd V = p.Project(X, Eigen::MatrixXd::NullaryExpr(X.rows(), r, [&] { return g(rng); }));
      EXPECT_LT((p.Project(X, V) - V).norm(), 1e-12);  // a projection
      const Eigen::MatrixXd QX = p.QProduct(X);
      const Eigen::MatrixXd grad = p.Gradient(X, QX);
      const double h = 1e-6;
      // ⟨grad f, V⟩ = d/dt f(R(X, tV)).
      const double fd = (p.Objective(p.Retract(X, h * V)) - p.Objective(p.Retract(X, -h * V))) / (2 * h);
      EXPECT_NEAR((grad.array() * V.array()).sum(), fd, 1e-6 * std::max(1.0, std::abs(fd))) << d << " " << r;
      // Hess f[V] = P_X(d/dt grad f(R(X, tV))).
      const Eigen::MatrixXd Xp = p.Retract(X, h * V), Xm = p.Retract(X, -h * V);
      const Eigen::MatrixXd dgrad = p.Project(X, (p.Gradient(Xp, p.QProduct(Xp)) - p.Gradient(Xm, p.QProduct(Xm))) / (2 * h));
      const Eigen::MatrixXd H = p.Hessian(X, p.Lambda(X, QX), V);
      EXPECT_LT((H - dgrad).norm(), 1e-5 * std::max(1.0, H.norm())) << d << " " << r;
      // The retraction: on the manifold, and X + tV to first order.
      const Eigen::MatrixXd Y = p.Retract(X, 1e-4 * V);
      for (int i = 0; i < p.n(); ++i)
        EXPECT_LT((Y.middleRows(d * i, d) * Y.middleRows(d * i, d).transpose() - Eigen::MatrixXd::Identity(d, d)).norm(), 1e-12);
      EXPECT_LT((Y - X - 1e-4 * V).norm(), 1e-6 * V.norm());
    }
  }
}

// A graph over `robots` robots and `steps` steps: exact priors at k = 0, odometry chains, and a
// ring of inter-robot poses at every step, each edge with covariance σ²I and noise of σ (planar:
// in x, y and yaw only; σ = 0: no noise, covariances of 1e-3²I); the priors without covariance
// (known exactly: merged) or with prior_sigma²I. truth aligned with the graph's nodes.
struct Built {
  MeasurementGraph graph;
  std::vector<SE3> truth;
};
Built MakeGraph(bool planar, double sigma, int robots, int steps, unsigned seed, double prior_sigma = 0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 1);
  auto pose = [&](double scale) {
    Vec6 xi;
    xi << scale * n(rng), scale * n(rng), planar ? 0 : scale * n(rng), planar ? 0 : 0.3 * n(rng),
        planar ? 0 : 0.3 * n(rng), n(rng);
    return SE3::Exp(xi);
  };
  auto noise = [&] {
    Vec6 xi;
    xi << sigma * n(rng), sigma * n(rng), planar ? 0 : sigma * n(rng), planar ? 0 : sigma * n(rng),
        planar ? 0 : sigma * n(rng), sigma * n(rng);
    return SE3::Exp(xi);
  };
  Built b;
  b.graph.AddNode(kGroundedNode);
  b.truth.push_back(SE3());
  std::map<PoseId, SE3> T;
  for (int k = 0; k <= steps; ++k)
    for (int r = 1; r <= robots; ++r) {
      T[{r, k}] = k == 0 ? pose(3) : T[{r, k - 1}] * pose(0.5);
      b.graph.AddNode({r, k});
      b.truth.push_back(T[{r, k}]);
    }
  const double s = std::max(sigma, 1e-3);  // a noise-free graph's covariances: σ = 1e-3
  const Mat6 cov = s * s * Mat6::Identity();
  auto add = [&](PoseId a, PoseId c, EdgeKind kind) {
    Edge e{a, c, PoseMeasurement{T[a].Inverse() * T[c] * noise()}, kind};
    e.cov = cov;
    b.graph.AddEdge(e);
  };
  for (int r = 1; r <= robots; ++r) {
    Edge prior{kGroundedNode, {r, 0}, PoseMeasurement{T[{r, 0}]}, EdgeKind::kPrior};
    if (prior_sigma > 0) prior.cov = prior_sigma * prior_sigma * Mat6::Identity();
    b.graph.AddEdge(prior);
  }
  for (int k = 0; k <= steps; ++k)
    for (int r = 1; r <= robots; ++r) {
      if (k > 0) add({r, k - 1}, {r, k}, EdgeKind::kInterTime);
      add({r, k}, {r % robots + 1, k}, EdgeKind::kInterRobot);
    }
  return b;
}

CostOptions Weighted() {
  CostOptions c;
  c.weighting = Weighting::kCovariance;
  return c;
}

double MaxError(const std::vector<SE3>& a, const std::vector<SE3>& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    m = std::max({m, (a[i].translation() - b[i].translation()).norm(), SO3::Distance(a[i].rotation(), b[i].rotation())});
  return m;
}

TEST(Certified, ANoiseFreeGraphIsCertifiedAtItsTruth) {
  for (const bool planar : {true, false}) {
    const Built b = MakeGraph(planar, 0, 3, 4, 7);
    Built noisy_start = MakeGraph(planar, 0.2, 3, 4, 7);  // the same truth; its chordal start is off
    const GraphSync gs = BuildSync(b.graph, Weighted());
    EXPECT_EQ(gs.d, planar ? 2 : 3);
    EXPECT_EQ(gs.n, 1 + 3 * 4);  // the three k = 0 nodes merged into the grounded one
    CostOptions unit;
    CertifiedResult r;
    const std::vector<SE3> x =
        SolveGraphCertified(b.graph, ChordalValues(noisy_start.graph, unit), unit, {}, &r);
    EXPECT_TRUE(r.certified);
    EXPECT_LT(r.objective, 1e-16);
    EXPECT_LT(MaxError(x, b.truth), 1e-8) << "planar " << planar;
    EXPECT_TRUE(r.converged);
    // The certificate matrix at the truth is positive semidefinite: positive with any δ > 0.
    const SyncProblem p(gs.n, gs.d, gs.edges);
    Eigen::MatrixXd Rt(gs.d * gs.n, gs.d);
    for (std::size_t u = 0; u < b.truth.size(); ++u)
      if (gs.node[u] > 0 || u == 0)
        Rt.middleRows(gs.d * gs.node[u], gs.d) = b.truth[u].rotation().matrix().topLeftCorner(gs.d, gs.d).transpose();
    const CertificateTest test = p.TestCertificate(p.Lambda(Rt, p.QProduct(Rt)), 1e-13 * p.DataNorm());
    EXPECT_TRUE(test.positive);
    EXPECT_GT(test.min_pivot, 0);
  }
}

// A ring of n nodes with R̃ = I and t̃ = 0 wound once around the circle (θ_k = 2πk/n) is a critical
// point of rotation synchronization (each node's neighbours are symmetric about it) with
// f = 2n‖R(2π/n) − I‖², while every node equal has f = 0.
TEST(Certified, TheCertificateFailsAtANonOptimalCriticalPointAndTheStaircaseEscapes) {
  const int n = 8;
  std::vector<SyncEdge> edges;
  for (int k = 0; k < n; ++k) edges.push_back({k, (k + 1) % n, Eigen::Matrix2d::Identity(), Eigen::Vector2d::Zero(), {}, 1, 1});
  const SyncProblem p(n, 2, edges);
  Eigen::MatrixXd X(2 * n, 2);
  for (int k = 0; k < n; ++k) {
    const double a = 2 * std::numbers::pi * k / n;
    X.middleRows(2 * k, 2) << std::cos(a), std::sin(a), -std::sin(a), std::cos(a);  // R(a)ᵀ
  }
  const Eigen::MatrixXd QX = p.QProduct(X);
  EXPECT_LT(p.Gradient(X, QX).norm(), 1e-12);  // critical
  const Eigen::Matrix2d step = X.middleRows(2, 2).transpose();
  EXPECT_NEAR(p.Objective(X), n * 1.0 * (step - Eigen::Matrix2d::Identity()).squaredNorm(), 1e-12);
  const CertificateTest test = p.TestCertificate(p.Lambda(X, QX), 1e-9);
  EXPECT_FALSE(test.positive);
  EXPECT_LT(test.min_pivot, 0);
  EXPECT_LT(test.curvature, -1e-3);  // vᵀSv < 0 with ‖v‖ = 1: a direction of descent one rank up
  EXPECT_NEAR(test.v.norm(), 1, 1e-12);
  // From that point at rank 2, the staircase escapes to rank 3 and certifies f = 0.
  CertifiedOptions o;
  o.rank = 2;
  const CertifiedResult r = SolveCertified(p, X, o);
  EXPECT_GE(r.escapes, 1);
  EXPECT_GE(r.rank, 3);
  EXPECT_TRUE(r.certified);
  EXPECT_LT(r.objective, 1e-14);
  for (int k = 0; k < n; ++k) EXPECT_LT((r.Rt.middleRows(2 * k, 2) - Eigen::Matrix2d::Identity()).norm(), 1e-7) << k;
  // Without the staircase (max_rank 2) the same start is reported uncertified.
  o.max_rank = 2;
  const CertifiedResult stuck = SolveCertified(p, X, o);
  EXPECT_FALSE(stuck.certified);
  EXPECT_LT(stuck.curvature, 0);
  EXPECT_TRUE(std::isinf(stuck.suboptimality_bound));
}

TEST(Certified, OnLowNoiseGraphsItIsTheLocalSolversEstimate) {
  for (const bool planar : {true, false}) {
    // Priors with covariances, so that both solvers minimize over the same variables (with exact
    // priors rpgo's LM holds the k = 0 nodes only to 1e-6, MergingExactPriorsKeepsTheObjective).
    const Built b = MakeGraph(planar, 1e-3, 4, 6, planar ? 21 : 22, 1e-3);
    EXPECT_EQ(BuildSync(b.graph, Weighted()).d, planar ? 2 : 3);
    CertifiedResult r;
    const std::vector<SE3> certified = SolveGraphCertified(b.graph, ChordalValues(b.graph, Weighted()), Weighted(), {}, &r);
    ASSERT_TRUE(r.certified);
    // The bound: δ·dn with δ at its rounding floor 1e-13‖K‖∞ (‖K‖∞ ≈ 1e8 with σ = 1e-3).
    EXPECT_LT(r.suboptimality_bound, 1e-5 * r.objective);
    EXPECT_TRUE(r.converged);
    EXPECT_NEAR(r.objective, SyncObjectiveOf(b.graph, certified, Weighted()), 1e-9 * r.objective);
    RpgoOptions lm;
    lm.weighting = Weighting::kCovariance;
    lm.epsilon = 1e-12;
    std::vector<SE3> local = b.truth;
    SolveGraph(b.graph, &local, lm);
    EXPECT_LT(MaxError(certified, local), 1e-5) << "planar " << planar;
    EXPECT_GT(MaxError(certified, b.truth), 1e-4);  // the noise moved it: not a trivial comparison
    // Global: no estimate has a lower F, the local solver's included.
    EXPECT_LE(r.objective, SyncObjectiveOf(b.graph, local, Weighted()) * (1 + 1e-9));
    EXPECT_GE(SyncObjectiveOf(b.graph, local, Weighted()), r.lower_bound);
  }
}

TEST(Certified, MergingExactPriorsKeepsTheObjective) {
  const Built b = MakeGraph(false, 0.05, 3, 3, 5);
  const GraphSync gs = BuildSync(b.graph, Weighted());
  const SyncProblem p(gs.n, gs.d, gs.edges);
  // The truth's values expressed in the problem's nodes: F over the problem plus the constant is
  // F over the graph.
  Eigen::MatrixXd Rt(3 * gs.n, 3), t(gs.n, 3);
  Rt.topRows(3).setIdentity();
  t.row(0).setZero();
  for (std::size_t u = 0; u < b.truth.size(); ++u)
    if (gs.node[u] > 0) {
      Rt.middleRows(3 * gs.node[u], 3) = b.truth[u].rotation().matrix().transpose();
      t.row(gs.node[u]) = b.truth[u].translation().transpose();
    }
  // The merged nodes' truth is their prior: the graph's F at the truth with those.
  std::vector<SE3> values = b.truth;
  for (std::size_t u = 0; u < values.size(); ++u)
    if (gs.node[u] == 0) values[u] = gs.offset[u];
  EXPECT_NEAR(SyncObjective(gs.edges, Rt, t) + gs.constant, SyncObjectiveOf(b.graph, values, Weighted()), 1e-9);
}

TEST(Certified, RefusesNonPoseEdgesAndClashingOptions) {
  Built b = MakeGraph(false, 0.01, 2, 1, 9);
  b.graph.AddEdge({{1, 1}, {2, 1}, BearingMeasurement{Vec3(1, 0, 0)}, EdgeKind::kInterRobot});
  CertifiedResult r;
  try {
    SolveGraphCertified(b.graph, b.truth, {}, {}, &r);
    ADD_FAILURE() << "a bearing edge was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pose edges only"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bearing"), std::string::npos) << e.what();
  }
  RpgoOptions o;
  o.solver = RpgoSolver::kCertified;
  o.pcm = 0.99;
  EXPECT_THROW(o.Validate(), UsageError);
  o.pcm = 0;
  o.certified_rank = 12;  // above max_rank
  EXPECT_THROW(o.Validate(), UsageError);
  o.certified_rank = 5;
  o.certificate_tolerance = 0;
  EXPECT_THROW(o.Validate(), UsageError);
}

// rpgo with solver: certified on a simulated pose set with covariances: every step certified,
// the summary's objective SE-Sync's F of the estimate, the estimates those of LM's rpgo to O(σ²).
TEST(Certified, RpgoReportsTheCertificateOfEveryStep) {
  SimOptions so;
  so.robots = 3;
  so.steps = 6;
  so.odom_rot_sigma = so.odom_trans_sigma = so.meas_rot_sigma = so.meas_trans_sigma = 1e-3;
  const MeasurementSet set = Simulate(so, 4);
  RpgoOptions o;
  o.solver = RpgoSolver::kCertified;
  o.weighting = Weighting::kCovariance;
  o.init = RpgoInit::kChordal;
  Rpgo rpgo(o);
  const RunResult run = RunEstimator(rpgo, set);
  for (std::size_t k = 0; k < run.steps.size(); ++k) {
    ASSERT_EQ(run.steps[k].solves.size(), 1u);
    const SolveSummary& s = run.steps[k].solves[0];
    ASSERT_TRUE(s.certificate);
    EXPECT_TRUE(s.certificate->certified) << "k " << k;
    EXPECT_LE(s.certificate->lower_bound, s.final_cost);
  }
  EXPECT_EQ(run.covariances.size(), 3u * run.steps.size());  // covariance weighting: as with LM
  const SolveSummary& last = run.steps.back().solves[0];
  EXPECT_NEAR(last.final_cost, SyncObjectiveOf(rpgo.graph(), rpgo.values(), Weighted()), 1e-9 * last.final_cost);
  RpgoOptions lm;
  lm.weighting = Weighting::kCovariance;
  Rpgo local(lm);
  const RunResult l = RunEstimator(local, set);
  for (const auto& [id, T] : run.estimates) {
    EXPECT_LT((T.translation() - l.estimates.at(id).translation()).norm(), 1e-4) << id.robot << " " << id.k;
    EXPECT_LT(SO3::Distance(T.rotation(), l.estimates.at(id).rotation()), 1e-4) << id.robot << " " << id.k;
  }
}

}  // namespace
}  // namespace mrloc
