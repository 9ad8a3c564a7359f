#include "estimate/graph/certified_graph.h"

#include <cmath>
#include <limits>

#include "estimate/common/check.h"
#include "estimate/common/error.h"
#include "estimate/graph/chordal.h"

namespace mrloc {
namespace {

constexpr std::string_view kWho = "rpgo's solver certified (SE-Sync's relaxation)";

// A prior known exactly under covariance weighting: no wider than known_prior_sigma on any axis.
bool KnownExactly(const Edge& e, const CostOptions& options) {
  if (e.kind != EdgeKind::kPrior || options.weighting != Weighting::kCovariance) return false;
  const double s2 = options.known_prior_sigma * options.known_prior_sigma;
  return WeightingCovariance(e, options).diagonal().maxCoeff() <= s2 * (1 + 1e-9);
}

bool Planar(const SE3& T) {
  const Mat3& R = T.rotation().matrix();
  const Vec3& t = T.translation();
  constexpr double tol = 1e-9;
  return std::abs(R(0, 2)) <= tol && std::abs(R(1, 2)) <= tol && std::abs(R(2, 0)) <= tol &&
         std::abs(R(2, 1)) <= tol && R(2, 2) > 0 && std::abs(t(2)) <= tol * std::max(1.0, t.norm());
}

}  // namespace

GraphSync BuildSync(const MeasurementGraph& graph, const CostOptions& options) {
  const std::size_t N = graph.nodes().size();
  GraphSync gs;
  gs.node.assign(N, -1);
  gs.offset.assign(N, SE3::Identity());
  const int grounded = graph.IndexOf({0, 0});
  MRLOC_CHECK(grounded >= 0, "a measurement graph has its grounded node");
  gs.node[static_cast<std::size_t>(grounded)] = 0;
  bool planar = true;
  for (const Edge& e : graph.edges()) {
    const PoseMeasurement& z = PoseEdgeOf(e, kWho);
    planar = planar && Planar(z.T_ij);
    if (KnownExactly(e, options) && graph.IndexOf(e.from) == grounded) {
      const auto to = static_cast<std::size_t>(graph.IndexOf(e.to));
      gs.node[to] = 0;
      gs.offset[to] = z.T_ij;
    }
  }
  gs.n = 1;
  for (std::size_t u = 0; u < N; ++u)
    if (gs.node[u] < 0) gs.node[u] = gs.n++;
  gs.d = planar ? 2 : 3;
  const long d = gs.d;
  for (const Edge& e : graph.edges()) {
    const PoseMeasurement& z = PoseEdgeOf(e, kWho);
    const ChordalWeights w = ChordalWeightsOf(e, options);
    const auto u = static_cast<std::size_t>(graph.IndexOf(e.from)), v = static_cast<std::size_t>(graph.IndexOf(e.to));
    const Mat3& Ra = gs.offset[u].rotation().matrix();
    const Mat3& Rb = gs.offset[v].rotation().matrix();
    const Mat3 R = Ra * z.T_ij.rotation().matrix() * Rb.transpose();
    const Vec3 t = gs.offset[u].translation() + Ra * z.T_ij.translation();
    const Vec3& s = gs.offset[v].translation();
    if (gs.node[u] == gs.node[v]) {  // both ends merged: R_g(…) has a constant norm
      gs.constant += w.kappa * (Rb - Ra * z.T_ij.rotation().matrix()).squaredNorm() + w.tau * (s - t).squaredNorm();
      continue;
    }
    SyncEdge se;
    se.i = gs.node[u];
    se.j = gs.node[v];
    se.R = R.topLeftCorner(d, d);
    se.t = t.head(d);
    if (s.squaredNorm() > 0) se.s = s.head(d);
    se.kappa = w.kappa;
    se.tau = w.tau;
    gs.edges.push_back(std::move(se));
  }
  return gs;
}

std::vector<SE3> SolveGraphCertified(const MeasurementGraph& graph, const std::vector<SE3>& start,
                                     const CostOptions& cost, const CertifiedOptions& options,
                                     CertifiedResult* result) {
  MRLOC_CHECK(start.size() == graph.nodes().size(), "start values not aligned with the graph");
  const GraphSync gs = BuildSync(graph, cost);
  const long d = gs.d;
  std::vector<SE3> out(graph.nodes().size());
  *result = CertifiedResult{};
  if (gs.n < 2) {  // every node known exactly
    for (std::size_t u = 0; u < out.size(); ++u) out[u] = gs.offset[u];
    result->objective = result->initial_objective = result->relaxation = result->lower_bound = gs.constant;
    result->certified = true;
    return out;
  }
  const SyncProblem problem(gs.n, gs.d, gs.edges);
  Eigen::MatrixXd Rt0 = Eigen::MatrixXd::Zero(d * gs.n, d);
  Rt0.topRows(d).setIdentity();
  for (std::size_t u = 0; u < out.size(); ++u)
    if (gs.node[u] > 0) Rt0.middleRows(d * gs.node[u], d) = start[u].rotation().matrix().topLeftCorner(d, d).transpose();
  if (d == 2)  // a planar start may still be off the plane: keep its yaw
    for (long q = 1; q < gs.n; ++q) {
      const Eigen::Matrix2d B = Rt0.middleRows(2 * q, 2);
      const double yaw = std::atan2(B(0, 1) - B(1, 0), B(0, 0) + B(1, 1));  // of R = Bᵀ
      Rt0.middleRows(2 * q, 2) << std::cos(yaw), std::sin(yaw), -std::sin(yaw), std::cos(yaw);
    }
  *result = SolveCertified(problem, Rt0, options);
  result->initial_objective += gs.constant;
  result->objective += gs.constant;
  result->relaxation += gs.constant;
  if (result->certified) result->lower_bound += gs.constant;
  for (std::size_t u = 0; u < out.size(); ++u) {
    const long q = gs.node[u];
    Mat3 R = Mat3::Identity();
    Vec3 t = Vec3::Zero();
    R.topLeftCorner(d, d) = result->Rt.middleRows(d * q, d).transpose();
    t.head(d) = result->t.row(q).transpose();
    out[u] = SE3(SO3::FromMatrix(R), t) * gs.offset[u];
  }
  return out;
}

double SyncObjectiveOf(const MeasurementGraph& graph, const std::vector<SE3>& values, const CostOptions& options) {
  MRLOC_CHECK(values.size() == graph.nodes().size(), "values not aligned with the graph");
  double F = 0;
  for (const Edge& e : graph.edges()) {
    const PoseMeasurement& z = PoseEdgeOf(e, kWho);
    const ChordalWeights w = ChordalWeightsOf(e, options);
    const SE3& Tu = values[static_cast<std::size_t>(graph.IndexOf(e.from))];
    const SE3& Tv = values[static_cast<std::size_t>(graph.IndexOf(e.to))];
    const Mat3 Ru = Tu.rotation().matrix();
    F += w.kappa * (Tv.rotation().matrix() - Ru * z.T_ij.rotation().matrix()).squaredNorm() +
         w.tau * (Tv.translation() - Tu.translation() - Ru * z.T_ij.translation()).squaredNorm();
  }
  return F;
}

}  // namespace mrloc
