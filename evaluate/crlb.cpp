#include "evaluate/crlb.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include <Eigen/Cholesky>

#include "estimate/common/error.h"
#include "estimate/graph/linearization.h"

namespace mrloc {

namespace {

// The true value of every variable of c, the cost of g.
std::vector<SE3> TruthValues(const MeasurementGraph& g, const GraphCost& c, const PoseTable& truth) {
  std::vector<SE3> x(c.cost.num_nodes());
  for (std::size_t u = 0; u < c.variable.size(); ++u) {
    if (c.variable[u] == kGroundedIndex) continue;
    const auto it = truth.find(g.nodes()[u]);
    if (it == truth.end())
      throw InputError("crlb: no truth for robot " + std::to_string(g.nodes()[u].robot) + " at step " +
                       std::to_string(g.nodes()[u].k) + " (truth.csv must cover every node)");
    x[c.variable[u]] = it->second;
  }
  return x;
}

CrlbRow Row(const PoseId& id, const Mat6& P) {
  return {id, std::sqrt(P.topLeftCorner<3, 3>().trace()), std::sqrt(P.bottomRightCorner<3, 3>().trace()), P};
}

// The marginal covariances of `ids` in G (at the truth).
std::vector<CrlbRow> Marginals(const MeasurementGraph& g, const PoseTable& truth, const std::vector<PoseId>& ids,
                               const CostOptions& cost_options) {
  const GraphCost c = BuildCost(g, cost_options);
  std::vector<int> vars;
  for (const PoseId& id : ids) vars.push_back(c.variable[g.IndexOf(id)]);
  const std::vector<Mat6> P = MarginalCovariances(c.cost, TruthValues(g, c, truth), vars);
  std::vector<CrlbRow> rows;
  for (std::size_t i = 0; i < ids.size(); ++i) rows.push_back(Row(ids[i], P[i]));
  return rows;
}

// The information of graph g at the truth (dense, both triangles), and each node's variable.
struct Information {
  Eigen::MatrixXd H;
  GraphCost cost;
};
Information InformationAtTruth(const MeasurementGraph& g, const PoseTable& truth, const CostOptions& co) {
  Information info{Eigen::MatrixXd(), BuildCost(g, co)};
  NormalEquations ne(info.cost.cost, NormalEquations::Storage::kDense);
  ne.Build(TruthValues(g, info.cost, truth));
  info.H = ne.HDense().selfadjointView<Eigen::Lower>();
  return info;
}

// The block of M over the variables `rows` × `cols` (6 rows and columns per variable).
Eigen::MatrixXd Gather(const Eigen::MatrixXd& M, const std::vector<int>& rows, const std::vector<int>& cols) {
  Eigen::MatrixXd out(6 * rows.size(), 6 * cols.size());
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < cols.size(); ++j)
      out.block<6, 6>(6 * static_cast<long>(i), 6 * static_cast<long>(j)) = M.block<6, 6>(6 * rows[i], 6 * cols[j]);
  return out;
}

// Cholesky of a symmetric positive definite information matrix, with MarginalCovariances's
// ridge of 1e-12 of the largest diagonal entry where the information spans more than double
// precision resolves (a known prior at 1e12 against weak directions).
Eigen::LLT<Eigen::MatrixXd> Factor(const Eigen::MatrixXd& M) {
  Eigen::LLT<Eigen::MatrixXd> llt(M);
  if (llt.info() != Eigen::Success) {
    Eigen::MatrixXd A = M;
    A.diagonal().array() += 1e-12 * A.diagonal().maxCoeff();
    llt.compute(A);
  }
  if (llt.info() != Eigen::Success) throw InternalError("crlb: information matrix not positive definite");
  return llt;
}

// The filtering bound by the information recursion over the steps (Tichavský, Muravchik and
// Nehorai 1998): G(k) joins step k to the earlier nodes only through the step-(k−1) nodes, so
// the marginal information of step k is Λ_k = A_cc − A_cp (Λ_{k−1} + A_pp)⁻¹ A_pc, where A is
// the information of step k's own edges over the nodes of steps k−1 (p) and k (c). Exactly the
// marginal of G(k)'s information, at O(N³) per step instead of a factorization of all of G(k).
std::vector<CrlbRow> FilteringCrlb(const MeasurementSet& set, const CostOptions& co,
                                   const std::function<void(int, int)>& progress) {
  const auto steps = set.RowsByStep();
  const int K = static_cast<int>(steps.size()) - 1;
  std::vector<CrlbRow> rows;
  Eigen::MatrixXd Lambda;  // over the step-(k−1) nodes, in robot order
  for (int k = 0; k <= K; ++k) {
    MeasurementGraph g;
    if (k > 0) {
      g.AddNode(kGroundedNode);
      for (const auto& [robot, T] : set.initial) g.AddNode({robot, k - 1});
    }
    GrowGraph(set.initial, steps[k], &g, set.initial_cov);
    const Information info = InformationAtTruth(g, *set.truth, co);
    std::vector<int> prev, cur;
    for (const auto& [robot, T] : set.initial) {
      cur.push_back(info.cost.variable[g.IndexOf({robot, k})]);
      if (k > 0) prev.push_back(info.cost.variable[g.IndexOf({robot, k - 1})]);
    }
    const Eigen::MatrixXd Acc = Gather(info.H, cur, cur);
    if (k == 0) {
      Lambda = Acc;
    } else {
      const Eigen::MatrixXd Apc = Gather(info.H, prev, cur);
      const Eigen::LLT<Eigen::MatrixXd> M = Factor(Lambda + Gather(info.H, prev, prev));
      Lambda = Acc - Apc.transpose() * M.solve(Apc);
      Lambda = 0.5 * (Lambda + Lambda.transpose()).eval();
    }
    const Eigen::MatrixXd P_delta = Factor(Lambda).solve(Eigen::MatrixXd::Identity(Lambda.rows(), Lambda.cols()));
    int i = 0;
    for (const auto& [robot, T] : set.initial) {
      rows.push_back(Row({robot, k}, XiCovariance(set.truth->at({robot, k}), P_delta.block<6, 6>(6 * i, 6 * i))));
      ++i;
    }
    if (progress) progress(k, K);
  }
  return rows;
}

}  // namespace

std::vector<CrlbRow> Crlb(const MeasurementSet& set, const CrlbOptions& options,
                          const std::function<void(int, int)>& progress) {
  if (!set.truth) throw InputError(set.source / "truth.csv", 0, "crlb needs the true poses");
  CostOptions co;
  co.weighting = Weighting::kCovariance;
  co.known_prior_sigma = options.known_prior_sigma;
  if (!options.smoothed) return FilteringCrlb(set, co, progress);
  const auto steps = set.RowsByStep();
  const int K = static_cast<int>(steps.size()) - 1;
  MeasurementGraph g;
  for (int k = 0; k <= K; ++k) {
    GrowGraph(set.initial, steps[k], &g, set.initial_cov);
    if (progress) progress(k, K);
  }
  std::vector<PoseId> ids;
  for (const PoseId& id : g.nodes())
    if (id.robot != 0) ids.push_back(id);
  std::vector<CrlbRow> rows = Marginals(g, *set.truth, ids, co);
  std::sort(rows.begin(), rows.end(), [](const CrlbRow& a, const CrlbRow& b) { return a.id < b.id; });
  return rows;
}

}  // namespace mrloc
