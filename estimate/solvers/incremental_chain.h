// Incremental Gauss–Newton for a pose graph that grows one step at a time, as G(k) does
// (Knuth & Barooah Sec. 2): rpgo's and epgo's `solver: incremental` (docs/estimators.md). One
// template over the cost (RpgoChainModel: eq. (3)–(4) on SE(3); EpgoChainModel: Sec. 5.1's
// quaternion cost, epgo_cost.h), which only evaluates edges and retracts; the rest is shared.
//
// G(k)'s variables come in blocks, one per step t (the r robots' nodes (i, t)), and every edge
// joins a block with itself (prior, inter-robot, landmark edges) or with the block before it
// (inter-time edges). Eliminating the blocks oldest first therefore never fills in: the
// Gauss–Newton system H δ = −g at a linearization point θ factors into a chain of conditionals
// δ_t = −A_t⁻¹(a_t + C_tᵀ δ_{t+1}) and the newest block's marginal A_k δ_k = −a_k, where
//   A_t = Λ_t + U_t + P_{t+1},  Λ_{t+1} = N_{t+1} − C_t A_t⁻¹ C_tᵀ,  η_{t+1} = n_{t+1} − C_t A_t⁻¹ a_t
// (U: block t's own edges; P, C, N: the t-end, cross and (t+1)-end blocks of the edges into
// t+1; Λ, η: what eliminating blocks < t left on δ_t). This is the Bayes tree of iSAM2
// (Kaess et al., IJRR 2012) for a graph whose tree is a chain, with the same two savings:
// - a new step re-eliminates only the newest block, and a block whose step from θ exceeds the
//   relinearization threshold β is relinearized, which re-eliminates from it to the newest;
// - back-substitution stops at the first block whose successor's step changed by less than the
//   wildfire threshold since the block was last solved.
// Its cost per step is set by how far back the new measurements move the estimate by more than
// β, not by k. The exact cost and gradient of G(k) at the estimate are kept per block, in a
// tree of partial sums (O(log k) per changed block), so every step reports the same ‖grad f‖ a
// full re-solve would stop on; it is a Gauss–Newton fixed point, the minimizer the full re-solve reaches, to within
// β (tests/estimate/test_incremental_chain.cpp compares them step by step).
// A Gauss–Newton step that raises f (large residuals, a far warm start) is backtracked along
// the segment from the previous estimate, and the blocks it moved are relinearized: the cost
// never increases within a step, so the iteration cannot cycle. When Gauss–Newton stalls (two
// rounds in a row that fail to halve ‖grad f‖: large residuals, where JᵀJ misses Σ rᵢ∇²rᵢ), the
// blocks relinearized for the rest of the step use each edge's exact Hessian (linearization.h),
// as the full solver does (levenberg_marquardt.h). (Exact Hessians for the large-residual edges
// only, above 1e-3, took more rounds on MR.CLAM and were slower; AddSecondOrderTerms, which
// leaves out O(‖r_R‖²), was 4× faster there but missed the negative curvature of saddle points
// and stopped at them.)
// Levenberg–Marquardt damping, as the full solver's, where Gauss–Newton alone fails on real runs
// (MR.CLAM's unit-weighted bearings and distances, whose G(k) is not convex):
// - a step that had to be backtracked raises λ (A_t += λ·diag(A_t) on the blocks re-eliminated
//   next), a full step lowers it, down to 0;
// - exact Hessians that make a block indefinite go back to JᵀJ the first time in a step; the
//   next time (negative curvature again: a saddle point nearby) they are damped until positive
//   definite, up to λ = 1, before they go back to JᵀJ; the damped step from there is then
//   extended, α = 2, 4, …, while f falls, which leaves the saddle point in a few rounds instead
//   of dozens;
// - steps below β that were damped do not stop the step: it is solved again undamped, with
//   JᵀJ, and no damped factor is left when AddStep returns.
// EPGO has no exact Hessians here (epgo's LM uses JᵀJ only): its chain damps, backtracks and
// re-solves undamped as above, without the exact-Hessian rounds. Its quaternion signs (epgo_cost.h)
// are aligned once per edge, at the values when the edge is added, and kept.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <limits>
#include <map>
#include <span>
#include <vector>

#include "estimate/common/check.h"
#include "estimate/common/fields.h"
#include "estimate/estimator.h"
#include "estimate/graph/cost.h"
#include "estimate/graph/epgo_cost.h"

namespace mrloc {

struct IncrementalOptions {
  double epsilon = 1e-9;        // stop relinearizing once ‖grad f‖ of the whole G(k) ≤ ε
  // m and rad (∞-norm): relinearize a block whose Gauss–Newton step from its linearization
  // point exceeds this; also the stop when ‖grad f‖ > ε (then Termination::kStepTolerance)
  double relinearize_threshold = 1e-9;
  // m and rad (∞-norm): back-substitution stops below a block whose successor's step changed
  // by less than this since the block was last solved
  double wildfire_threshold = 1e-10;
  int max_iterations = 50;      // relinearization rounds per step
  // > 0: also stop when a round that was not backtracked lowers f by ≤ this·f
  // (Termination::kFunctionTolerance), as epgo's LM does (its function_tolerance); 0: rpgo's, off
  double function_tolerance = 0;
  // Exact edge Hessians when Gauss–Newton stalls (header comment); as in
  // LevenbergMarquardtOptions, not a config key: weighted callers turn it off.
  bool exact_hessian_fallback = true;

  void Validate() const;
  void VisitFields(FieldVisitor& v) {
    v("epsilon", epsilon);
    v("relinearize_threshold", relinearize_threshold);
    v("wildfire_threshold", wildfire_threshold);
    v("max_iterations", max_iterations);
    v("function_tolerance", function_tolerance);
  }
};

// Work done by the last AddStep, for benchmarks and tests.
struct IncrementalStats {
  long eliminated = 0;    // block eliminations (each a Cholesky of a 6r-square matrix)
  long substituted = 0;   // blocks back-substituted
  long relinearized = 0;  // blocks relinearized
  long backtracks = 0;    // Gauss–Newton steps that raised f and were backtracked
  long exact_rounds = 0;  // rounds relinearized with exact Hessians
  long reverted = 0;      // eliminations that failed with exact Hessians and went back to JᵀJ
  long damped_eliminations = 0;  // eliminations retried with a larger λ (indefinite exact Hessians)
  long damped_rounds = 0;   // rounds after which λ was raised (a backtracked step)
  long extrapolations = 0;  // steps extended past a saddle point (α > 1)
  int oldest_relinearized = -1;  // the oldest block relinearized (-1: none)
};

// What the chain needs of a cost (the evaluation overloads are in incremental_chain.cpp).
struct RpgoChainModel {
  using Value = SE3;
  using Edge = CostEdge;
  using Residual = EdgeResidual;
  static constexpr bool kExactHessian = true;  // linearization.h's ExactEdgeHessian
};
struct EpgoChainModel {
  using Value = QuatPose;
  using Edge = EpgoEdge;
  using Residual = EpgoResidual;
  static constexpr bool kExactHessian = false;
};

namespace incremental_detail {
// Per-block sums at the estimate, kept in a binary tree of partial sums so that updating one
// block and reading the total cost O(log k) and never drift: the cost of block t's own and
// cross edges with its rounding bound (cost.h), and ‖grad f‖² over its nodes.
struct Sums {
  double cost = 0, cost_rounding = 0, grad_sq = 0;
};
class SumTree {
 public:
  void Set(int i, const Sums& s);
  Sums Total() const { return tree_.size() > 1 ? tree_[1] : Sums{}; }

 private:
  int capacity_ = 0;
  std::vector<Sums> tree_;  // node n holds the sum of 2n and 2n + 1; leaves from capacity_
};
}  // namespace incremental_detail

template <class Model>
class IncrementalChainT {
 public:
  using Value = typename Model::Value;
  using Edge = typename Model::Edge;
  using Residual = typename Model::Residual;

  // Blocks of `block_nodes` variables each: variable v is node v % block_nodes of block
  // v / block_nodes.
  explicit IncrementalChainT(int block_nodes);

  // Adds block t = steps(): `warm` holds its nodes' starting values, `edges` the edges new at
  // step t, numbered as above; each joins block t with itself, with block t − 1 or with a fixed
  // frame (an InputError otherwise). Then solves G(t) as described in the header comment.
  // An InputError if a block's information is not positive definite (a node without edges).
  SolveSummary AddStep(std::span<const Value> warm, std::span<const Edge> edges,
                       const IncrementalOptions& options);

  int steps() const { return static_cast<int>(blocks_.size()); }
  int block_nodes() const { return r_; }
  // The estimate θ ⊕ δ of variable v.
  Value ValueOf(int v) const;
  // The blocks whose estimates the last AddStep changed: [first_changed(), steps()).
  int first_changed() const { return first_changed_; }
  // The newest block's marginal information (6r-square, local coordinates [δ_t; δ_R] per node)
  // at its linearization point: H⁻¹'s newest diagonal block is its inverse.
  const Eigen::MatrixXd& NewestInformation() const { return newest_information_; }
  // ‖grad f‖ of the whole graph at the estimate, from the per-block sums.
  double GradientNorm() const;
  const IncrementalStats& stats() const { return stats_; }

 private:
  // An edge between blocks t − 1 and t, linearized at θ: its Hessian blocks and gradient at the
  // (t − 1)-end (prev) and the t-end (cur), in local coordinates.
  struct CrossEdge {
    Edge edge;
    int prev = 0, cur = 0;  // local node of each end
    bool prev_is_u = true;  // edge.u is the (t − 1)-end
    Mat66 H_prev = Mat66::Zero(), H_cur = Mat66::Zero(), H_cur_prev = Mat66::Zero();
    Vec6 g_prev = Vec6::Zero(), g_cur = Vec6::Zero();
  };
  struct Block {
    std::vector<Value> theta;        // linearization points
    std::vector<Value> x;            // the estimate θ ⊕ δ
    Eigen::VectorXd delta;           // the Gauss–Newton step from θ
    Eigen::VectorXd next_used;       // δ_{t+1} when δ_t was last solved
    std::vector<Edge> own;           // edges within block t or to a fixed frame
    std::vector<CrossEdge> cross;    // edges from block t − 1
    Eigen::MatrixXd U;               // own edges' H at θ
    Eigen::VectorXd u;               // own edges' g at θ
    Eigen::MatrixXd Lambda;          // Λ_t
    Eigen::VectorXd eta;             // η_t
    Eigen::LLT<Eigen::MatrixXd> llt; // A_t
    Eigen::VectorXd a;               // a_t
    bool exact = false;              // own and cross edges linearized with their exact Hessians
  };
  using Sums = incremental_detail::Sums;

  const Value& Theta(int v) const { return blocks_[v / r_].theta[v % r_]; }
  const Value& X(int v) const { return blocks_[v / r_].x[v % r_]; }
  // Block t's cross edges at θ and, with `own`, U_t and u_t (exact: see Block).
  void Linearize(int t, bool own = true);
  // Blocks from..newest; false if a block's A_t is not positive definite.
  bool Eliminate(int from);
  // Relinearizes the exactly linearized blocks with JᵀJ; returns the block to eliminate from
  // (steps() if there were none).
  int RevertExact();
  // Eliminate(from); on failure it is retried with λ raised, up to kMaxExactLambda (not the first
  // time in a step), then with the exactly linearized blocks back at JᵀJ.
  void EliminateOrFallBack(int from);
  // Solves the newest block, then older ones: every block ≥ from, and below it while the
  // successor's step moved by more than `wildfire`. Returns the oldest block solved; each
  // solved block's previous δ goes to *previous, newest first.
  int BackSubstitute(int from, double wildfire, std::vector<Eigen::VectorXd>* previous);
  void SetX(Block& b) const;      // x = θ ⊕ δ
  void UpdateSums(int t);         // block t's Sums at the estimate

  static constexpr int kNoneDamped = std::numeric_limits<int>::max();
  static constexpr double kInitialLambda = 1e-4, kMaxLambda = 1e8;  // relative to diag(A_t)
  static constexpr double kMaxExactLambda = 1;  // the largest λ tried before exact Hessians go back to JᵀJ
  static constexpr int kMaxExtrapolations = 20;  // α up to 2^20 along a step past a saddle point
  int r_ = 0;
  int d_ = 0;  // 6r
  double lambda_ = 0;                // damping of the blocks eliminated next
  bool indefinite_ = false;          // the last EliminateOrFallBack had to damp exact Hessians
  int damped_from_ = kNoneDamped;    // the oldest block whose factor is damped
  std::vector<Block> blocks_;
  Eigen::MatrixXd newest_information_;
  incremental_detail::SumTree sums_;
  std::vector<int> exact_blocks_;  // blocks linearized with exact Hessians
  int first_changed_ = 0;
  IncrementalStats stats_;
};

using IncrementalChain = IncrementalChainT<RpgoChainModel>;      // rpgo's
using EpgoIncrementalChain = IncrementalChainT<EpgoChainModel>;  // epgo's

// Step graph.step() of an estimator of G(k) (rpgo, epgo) on its chain, whose variable v is the
// graph's node v + 1 (node 0 is grounded): the edges from old_edges on, made the chain's by
// to_edge(edge, u, v), and `warm`, the new nodes' start values by robot. Then AddStep, and the
// changed estimates copied to *values (aligned with the graph's nodes).
template <class Chain, class ToEdge>
SolveSummary AddGraphStep(Chain& chain, const MeasurementGraph& graph, std::size_t old_edges,
                          const std::map<int, typename Chain::Value>& warm, ToEdge to_edge,
                          const IncrementalOptions& options, std::vector<typename Chain::Value>* values) {
  const int k = graph.step();
  const int r = chain.block_nodes();
  auto var = [&](PoseId id) { return id.robot == 0 ? kGroundedIndex : graph.IndexOf(id) - 1; };
  std::vector<typename Chain::Edge> edges;
  for (std::size_t e = old_edges; e < graph.edges().size(); ++e) {
    const Edge& edge = graph.edges()[e];
    edges.push_back(to_edge(edge, var(edge.from), var(edge.to)));
  }
  std::vector<typename Chain::Value> start;
  int i = 0;
  for (const auto& [robot, x] : warm) {
    MRLOC_CHECK(var({robot, k}) == k * r + i++, "node order of step " << k);
    start.push_back(x);
  }
  const SolveSummary s = chain.AddStep(start, edges, options);
  for (int v = chain.first_changed() * r; v < (k + 1) * r; ++v) (*values)[v + 1] = chain.ValueOf(v);
  return s;
}

}  // namespace mrloc
