#include "evaluate/crlb.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include "estimate/common/error.h"
#include "estimate/graph/linearization.h"

namespace mrloc {

namespace {

// The marginal covariances of `ids` in G (at the truth).
std::vector<CrlbRow> Marginals(const MeasurementGraph& g, const PoseTable& truth, const std::vector<PoseId>& ids,
                               const CostOptions& cost_options) {
  const GraphCost c = BuildCost(g, cost_options);
  std::vector<SE3> x(c.cost.num_nodes());
  for (std::size_t u = 0; u < c.variable.size(); ++u) {
    if (c.variable[u] == kGroundedIndex) continue;
    const auto it = truth.find(g.nodes()[u]);
    if (it == truth.end())
      throw InputError("crlb: no truth for robot " + std::to_string(g.nodes()[u].robot) + " at step " +
                       std::to_string(g.nodes()[u].k) + " (truth.csv must cover every node)");
    x[c.variable[u]] = it->second;
  }
  std::vector<int> vars;
  for (const PoseId& id : ids) vars.push_back(c.variable[g.IndexOf(id)]);
  const std::vector<Mat6> P = MarginalCovariances(c.cost, x, vars);
  std::vector<CrlbRow> rows;
  for (std::size_t i = 0; i < ids.size(); ++i)
    rows.push_back({ids[i], std::sqrt(P[i].topLeftCorner<3, 3>().trace()), std::sqrt(P[i].bottomRightCorner<3, 3>().trace()),
                    P[i]});
  return rows;
}

}  // namespace

std::vector<CrlbRow> Crlb(const MeasurementSet& set, const CrlbOptions& options,
                          const std::function<void(int, int)>& progress) {
  if (!set.truth) throw InputError(set.source / "truth.csv", 0, "crlb needs the true poses");
  CostOptions co;
  co.weighting = Weighting::kCovariance;
  co.known_prior_sigma = options.known_prior_sigma;
  const auto steps = set.RowsByStep();
  const int K = static_cast<int>(steps.size()) - 1;
  MeasurementGraph g;
  std::vector<CrlbRow> rows;
  for (int k = 0; k <= K; ++k) {
    GrowGraph(set.initial, steps[k], &g, set.initial_cov);
    if (!options.smoothed) {
      std::vector<PoseId> ids;
      for (const auto& [robot, T] : set.initial) ids.push_back({robot, k});
      for (CrlbRow& r : Marginals(g, *set.truth, ids, co)) rows.push_back(r);
    }
    if (progress) progress(k, K);
  }
  if (options.smoothed) {
    std::vector<PoseId> ids;
    for (const PoseId& id : g.nodes())
      if (id.robot != 0) ids.push_back(id);
    rows = Marginals(g, *set.truth, ids, co);
    std::sort(rows.begin(), rows.end(), [](const CrlbRow& a, const CrlbRow& b) { return a.id < b.id; });
  }
  return rows;
}

}  // namespace mrloc
