// Robust pose-graph solves (docs/estimators.md, "Outlier rejection"): a loss ρ on the squared
// residual of the edges that may be outliers (inter-robot and landmark rows; inter-time edges
// too with robust_odometry), so that the cost is Σ_e ½ρ_e(‖r_e‖²) with r_e the (whitened)
// residual of cost.h. The papers' cost is ρ(s) = s ("none", the default).
//
// Every edge has an inlier threshold c̄_e: with covariance weighting c̄_e² = χ²_d(quantile), d the
// dimension of its residual; with unit weights c̄_e = scale (the paper's residual, m and rad). With
// u = s/c̄² the losses and their weights w = ρ'(s) are
//   huber    ρ = s for u ≤ 1, 2c̄√s − c̄² beyond          w = min(1, 1/√u)
//   cauchy   ρ = c̄² ln(1 + u)                            w = 1/(1 + u)
//   gnc_tls  truncated least squares ρ = min(s, c̄²), reached by graduated non-convexity
//            (Yang, Antonante, Tzoumas & Carlone, RA-L 2020, Sec. IV–V): the surrogate with
//            parameter μ has the weights w = 1 for u ≤ μ/(μ+1), 0 for u ≥ (μ+1)/μ and
//            √(μ(μ+1)/u) − μ between; μ starts at 1/(2u_max − 1) (the surrogate is then convex
//            over the residuals) and grows by gnc_factor until every weight is 0 or 1.
// Huber and Cauchy are concave in s, so iteratively reweighted least squares (solve with w fixed,
// then w = ρ'(s)) is a majorize–minimize scheme: the robust cost never rises, and its fixed point
// is a stationary point of Σ½ρ. Each weighted solve is the estimator's own (LM or Algorithm 1),
// warm-started from the last; an edge of weight w has its residual scaled by √w, and an edge of
// weight 0 is left out. With robust_inner_iterations = n > 0 (huber, cauchy) each weighted solve
// stops after n iterations instead: the weights follow every step, as Ceres applies a loss
// function. The surrogate still never rises (each step lowers it), and the loop ends only at
// unchanged weights after a solve that converged; out of rounds, one last solve runs to
// convergence, so the values returned always minimize their final weighted cost.
//
// An inter-robot or landmark edge counts as rejected (StepOutput::rejected; inter-time edges
// rejected under robust_odometry are not listed) when it is left out of the final solve (gnc_tls: weight 0) or, for
// huber and cauchy, which never leave an edge out, when its final u exceeds 1.
#pragma once

#include <array>
#include <functional>
#include <span>
#include <string_view>
#include <vector>

#include "estimate/common/fields.h"
#include "estimate/estimator.h"
#include "estimate/graph/cost.h"
#include "estimate/graph/graph.h"

namespace mrloc {

enum class RobustLoss { kNone, kHuber, kCauchy, kGncTls };
inline constexpr std::string_view kRobustLossNames[] = {"none", "huber", "cauchy", "gnc_tls"};
inline std::span<const std::string_view> EnumNames(RobustLoss) { return kRobustLossNames; }

struct RobustOptions {
  RobustLoss robust_loss = RobustLoss::kNone;  // none (the papers' cost) | huber | cauchy | gnc_tls
  int robust_max_rounds = 200;    // reweighting rounds (IRLS or GNC) per solve
  double robust_quantile = 0.99;  // covariance weighting: c̄² = χ²_d(this), d the residual's dimension
  double robust_scale = 0.1;      // unit weighting: c̄ = this, on ‖r‖ of the paper's residual (m, rad)
  double gnc_factor = 1.4;        // gnc_tls: μ ← μ·this per round (Yang et al. 2020)
  double weight_tolerance = 1e-9; // huber, cauchy: stop when no weight changes by more
  bool robust_odometry = false;   // false: inter-time edges are known inliers, never down-weighted
  // huber, cauchy: solver iterations per reweighting; 0 (default): each weighted solve to its
  // convergence; n > 0: reweight after every n iterations (faster at high outlier rates)
  int robust_inner_iterations = 0;

  // Throws UsageError naming the first bad field; `who` names the estimator.
  void Validate(const char* who) const;
  void VisitFields(FieldVisitor& v) {
    v("robust_loss", robust_loss);
    v("robust_quantile", robust_quantile);
    v("robust_scale", robust_scale);
    v("gnc_factor", gnc_factor);
    v("robust_max_rounds", robust_max_rounds);
    v("weight_tolerance", weight_tolerance);
    v("robust_odometry", robust_odometry);
    v("robust_inner_iterations", robust_inner_iterations);
  }
  bool Active() const { return robust_loss != RobustLoss::kNone; }
};

// ρ(s) of edge threshold c2 = c̄² (the table above; gnc_tls: the truncated loss itself).
double RobustRho(RobustLoss loss, double s, double c2);

// The inlier threshold c̄² of a cost edge: χ²_d(quantile) if it is whitened, scale² if not. The
// quantile is computed once per residual dimension d.
class InlierThreshold {
 public:
  explicit InlierThreshold(const RobustOptions& o) : o_(o) {}
  double operator()(const CostEdge& e);
  // Of a residual of dimension `dim` (noise.h's TangentDim), whitened or not.
  double Of(bool whitened, int dim);

 private:
  const RobustOptions& o_;
  std::array<double, 7> by_dim_{};  // 0: not computed yet
};

// Σ_e ½ρ_e(‖r_e‖²) at x, with ρ the identity on the edges not marked robust.
double RobustCost(const PoseGraphCost& cost, std::span<const char> robust, std::span<const SE3> x,
                  const RobustOptions& o);

// The cost with edge e's residual scaled by √w[e]: edges of weight 0 left out, of weight 1 as they
// are (so that weights of 1 give back `cost` exactly).
PoseGraphCost WeightedCost(const PoseGraphCost& cost, const std::vector<double>& w);

// Edge c with its residual scaled by √w (a whitening of √w·I where it had none); w = 0 keeps the
// edge with a zero residual.
CostEdge ScaledEdge(CostEdge c, double w);

// Which edges may be outliers: inter-robot and landmark edges, and inter-time edges with
// robust_odometry. Prior edges never are.
std::vector<char> RobustMask(std::span<const Edge> edges, const RobustOptions& o);

// The row behind an inter-robot or landmark edge (its line, ends and type), rejected at step k.
RejectedRow RejectedRowOf(const Edge& e, int k);

// One weighted solve of `cost` from *x (the estimator's solver), of at most max_iterations
// iterations when that is > 0 (else the solver's own limit).
using WeightedSolve = std::function<SolveSummary(const PoseGraphCost& cost, std::vector<SE3>* x, int max_iterations)>;

struct RobustResult;
// The inter-robot and landmark rows among edges[first..] that robust solve r rejected, appended
// to *out as rejected at step k (inter-time edges rejected under robust_odometry are not rows).
void AppendRejectedRows(std::span<const Edge> edges, const RobustResult& r, std::size_t first, int k,
                        std::vector<RejectedRow>* out);

struct RobustResult {
  SolveSummary summary;         // of the last weighted solve; iterations summed over all of them
  int rounds = 0;               // weighted solves
  std::vector<double> weights;  // final weight of every edge (1 for those not robust)
  std::vector<char> rejected;   // per edge (the rule above)
};

// The reweighting loop itself, for any cost of n edges (pose-graph or EPGO): c2[e] is edge e's
// inlier threshold c̄² (read where robust[e] != 0), squared_residual(e) its ‖r_e‖² at the current
// values, and solve(w, n) one solve from them with the edges weighted by w (nullptr: unweighted)
// of at most n iterations (0: the solver's own limit), which updates the values.
struct RobustProblem {
  std::span<const char> robust;
  std::vector<double> c2;
  std::function<double(std::size_t e)> squared_residual;
  std::function<SolveSummary(const std::vector<double>* w, int max_iterations)> solve;
};
RobustResult MinimizeRobustProblem(const RobustProblem& p, const RobustOptions& o);

// Minimizes the robust cost of `cost` from *x. robust[e] != 0 marks edge e as a possible outlier.
// With robust_loss none it is one plain solve.
RobustResult MinimizeRobust(const PoseGraphCost& cost, std::span<const char> robust, std::vector<SE3>* x,
                            const RobustOptions& o, const WeightedSolve& solve);

}  // namespace mrloc
