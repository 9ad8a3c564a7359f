#include "estimate/solvers/robust.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "estimate/common/check.h"
#include "estimate/common/chi_square.h"
#include "estimate/common/error.h"

namespace mrloc {

void RobustOptions::Validate(const char* who) const {
  auto fail = [&](const char* what) { throw UsageError(std::string(who) + ": " + what); };
  if (!(robust_quantile > 0 && robust_quantile < 1)) fail("robust_quantile must be in (0, 1)");
  if (!(robust_scale > 0) || !std::isfinite(robust_scale)) fail("robust_scale must be > 0");
  if (!(gnc_factor > 1) || !std::isfinite(gnc_factor)) fail("gnc_factor must be > 1");
  if (robust_max_rounds < 1) fail("robust_max_rounds must be >= 1");
  if (!(weight_tolerance > 0)) fail("weight_tolerance must be > 0");
  if (robust_inner_iterations < 0) fail("robust_inner_iterations must be >= 0");
}

double RobustRho(RobustLoss loss, double s, double c2) {
  switch (loss) {
    case RobustLoss::kNone: return s;
    case RobustLoss::kHuber: return s <= c2 ? s : 2 * std::sqrt(c2 * s) - c2;
    case RobustLoss::kCauchy: return c2 * std::log1p(s / c2);
    case RobustLoss::kGncTls: return std::min(s, c2);
  }
  return s;
}

namespace {

// ‖r_e‖² (whitened where the edge is) at x.
double SquaredResidual(const CostEdge& e, std::span<const SE3> x) {
  EdgeResidual r;
  EvaluateEdge(e, ValueU(e, x), ValueV(e, x), false, &r);
  return r.r.head(r.dim).squaredNorm();
}

// w = ρ'(s) at u = s/c̄² for huber and cauchy.
double SoftWeight(RobustLoss loss, double u) {
  return loss == RobustLoss::kHuber ? (u <= 1 ? 1.0 : 1 / std::sqrt(u)) : 1 / (1 + u);
}

// The GNC-TLS weight at u for parameter μ (Yang et al. 2020, eq. (14) with c̄ = 1).
double GncWeight(double u, double mu) {
  if (u <= mu / (mu + 1)) return 1;
  if (u >= (mu + 1) / mu) return 0;
  return std::clamp(std::sqrt(mu * (mu + 1) / u) - mu, 0.0, 1.0);
}

}  // namespace

PoseGraphCost WeightedCost(const PoseGraphCost& cost, const std::vector<double>& w) {
  MRLOC_CHECK(w.size() == cost.edges().size(), w.size() << " weights for " << cost.edges().size() << " edges");
  std::vector<CostEdge> edges;
  edges.reserve(cost.edges().size());
  for (std::size_t e = 0; e < cost.edges().size(); ++e) {
    if (w[e] <= 0) continue;
    edges.push_back(w[e] < 1 ? ScaledEdge(cost.edges()[e], w[e]) : cost.edges()[e]);
  }
  return PoseGraphCost(cost.num_nodes(), std::move(edges));
}

CostEdge ScaledEdge(CostEdge c, double w) {
  if (c.whiten.size() == 0) {
    EdgeResidual r;
    EvaluateEdge(c, SE3::Identity(), SE3::Identity(), false, &r);  // for its dimension only
    c.whiten = Covariance::Identity(r.dim, r.dim);
  }
  c.whiten *= std::sqrt(w);
  return c;
}

std::vector<char> RobustMask(std::span<const Edge> edges, const RobustOptions& o) {
  std::vector<char> mask(edges.size(), 0);
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const EdgeKind kind = edges[e].kind;
    mask[e] = kind == EdgeKind::kInterRobot || kind == EdgeKind::kLandmark ||
              (o.robust_odometry && kind == EdgeKind::kInterTime);
  }
  return mask;
}

RejectedRow RejectedRowOf(const Edge& e, int k) {
  MRLOC_CHECK(e.kind == EdgeKind::kInterRobot || e.kind == EdgeKind::kLandmark,
              "a " << ToString(e.kind) << " edge is no row to reject");
  const bool landmark = e.kind == EdgeKind::kLandmark;
  return {landmark, e.line, k, e.from.robot, landmark ? e.landmark : e.to.robot, TypeOf(e.z)};
}

void AppendRejectedRows(std::span<const Edge> edges, const RobustResult& r, std::size_t first, int k,
                        std::vector<RejectedRow>* out) {
  for (std::size_t e = first; e < edges.size(); ++e)
    if (r.rejected[e] && edges[e].kind != EdgeKind::kInterTime) out->push_back(RejectedRowOf(edges[e], k));
}

double InlierThreshold::operator()(const CostEdge& e) {
  return Of(e.whiten.size() != 0, static_cast<int>(e.whiten.rows()));
}

double InlierThreshold::Of(bool whitened, int dim) {
  if (!whitened) return o_.robust_scale * o_.robust_scale;
  double& c2 = by_dim_.at(static_cast<std::size_t>(dim));
  if (c2 == 0) c2 = ChiSquareQuantile(o_.robust_quantile, static_cast<double>(dim));
  return c2;
}

double RobustCost(const PoseGraphCost& cost, std::span<const char> robust, std::span<const SE3> x,
                  const RobustOptions& o) {
  double f = 0;
  InlierThreshold threshold(o);
  for (std::size_t e = 0; e < cost.edges().size(); ++e) {
    const CostEdge& c = cost.edges()[e];
    const double s = SquaredResidual(c, x);
    f += 0.5 * (robust[e] ? RobustRho(o.robust_loss, s, threshold(c)) : s);
  }
  return f;
}

RobustResult MinimizeRobust(const PoseGraphCost& cost, std::span<const char> robust, std::vector<SE3>* x,
                            const RobustOptions& o, const WeightedSolve& solve) {
  const std::size_t n = cost.edges().size();
  MRLOC_CHECK(robust.size() == n, "robust mask of " << robust.size() << " for " << n << " edges");
  RobustProblem p{robust, std::vector<double>(n, 1), {}, {}};
  InlierThreshold threshold(o);
  for (std::size_t e = 0; e < n; ++e)
    if (robust[e]) p.c2[e] = threshold(cost.edges()[e]);
  p.squared_residual = [&](std::size_t e) { return SquaredResidual(cost.edges()[e], *x); };
  p.solve = [&](const std::vector<double>* w, int max_iterations) {
    return w ? solve(WeightedCost(cost, *w), x, max_iterations) : solve(cost, x, max_iterations);
  };
  return MinimizeRobustProblem(p, o);
}

RobustResult MinimizeRobustProblem(const RobustProblem& p, const RobustOptions& o) {
  const std::size_t n = p.robust.size();
  const std::span<const char> robust = p.robust;
  MRLOC_CHECK(p.c2.size() == n, p.c2.size() << " thresholds for " << n << " edges");
  RobustResult res;
  res.weights.assign(n, 1.0);
  res.rejected.assign(n, 0);
  int iterations = 0;
  double initial_cost = 0;
  auto run = [&](int max_iterations = 0) {
    res.summary = p.solve(res.rounds == 0 ? nullptr : &res.weights, max_iterations);
    if (res.rounds == 0) initial_cost = res.summary.initial_cost;
    iterations += res.summary.iterations;
    ++res.rounds;
  };
  run();  // the plain solution: GNC's convex start, IRLS's first iterate
  if (o.Active()) {
    std::vector<double> u(n, 0);
    auto residuals = [&] {
      double u_max = 0;
      for (std::size_t e = 0; e < n; ++e) {
        if (!robust[e]) continue;
        u[e] = p.squared_residual(e) / p.c2[e];
        u_max = std::max(u_max, u[e]);
      }
      return u_max;
    };
    const double u_max = residuals();
    if (o.robust_loss == RobustLoss::kGncTls) {
      if (u_max > 1) {  // else every residual is within its threshold: the plain solution is TLS's
        double mu = 1 / (2 * u_max - 1);
        bool binary = false;
        while (!binary && res.rounds < o.robust_max_rounds) {
          binary = true;
          for (std::size_t e = 0; e < n; ++e) {
            if (!robust[e]) continue;
            res.weights[e] = GncWeight(u[e], mu);
            binary = binary && (res.weights[e] == 0 || res.weights[e] == 1);
          }
          run();
          residuals();
          mu *= o.gnc_factor;
        }
        if (!binary) {  // out of rounds: round the weights and solve once more
          for (double& w : res.weights) w = w >= 0.5 ? 1 : 0;
          run();
        }
      }
      for (std::size_t e = 0; e < n; ++e) res.rejected[e] = res.weights[e] == 0;
    } else {
      const int inner = o.robust_inner_iterations;
      bool converged = false;
      while (res.rounds < o.robust_max_rounds) {
        double change = 0;
        for (std::size_t e = 0; e < n; ++e) {
          if (!robust[e]) continue;
          const double w = SoftWeight(o.robust_loss, u[e]);
          change = std::max(change, std::abs(w - res.weights[e]));
          res.weights[e] = w;
        }
        // A capped solve that stopped at its cap has not reached its minimum: go on.
        converged = change <= o.weight_tolerance && (inner == 0 || res.summary.termination != Termination::kMaxIterations);
        if (converged) break;
        run(inner);
        residuals();
      }
      if (inner > 0 && !converged) {
        run();  // out of rounds: the final weights' minimum
        residuals();
      }
      for (std::size_t e = 0; e < n; ++e) res.rejected[e] = robust[e] && u[e] > 1;
    }
  }
  res.summary.initial_cost = initial_cost;
  res.summary.iterations = iterations;
  return res;
}

}  // namespace mrloc
