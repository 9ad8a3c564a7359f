// One file for the chain: its elimination, back-substitution, sums and AddStep's round loop share
// the blocks' invariants (θ, δ, factors, damping), which a split would spread over files.
#include "estimate/solvers/incremental_chain.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "estimate/common/check.h"
#include "estimate/common/error.h"
#include "estimate/graph/linearization.h"

namespace mrloc {

void IncrementalOptions::Validate() const {
  auto fail = [](const std::string& what) { throw UsageError("incremental: " + what); };
  if (!(epsilon >= 0) || !std::isfinite(epsilon)) fail("epsilon must be >= 0");
  if (!(relinearize_threshold > 0) || !std::isfinite(relinearize_threshold))
    fail("relinearize_threshold must be > 0");
  if (!(wildfire_threshold >= 0) || !std::isfinite(wildfire_threshold)) fail("wildfire_threshold must be >= 0");
  if (max_iterations < 1) fail("max_iterations must be >= 1");
  if (!(function_tolerance >= 0) || !std::isfinite(function_tolerance)) fail("function_tolerance must be >= 0");
}

namespace {
using incremental_detail::Sums;

double InfNorm(const Eigen::VectorXd& v) { return v.lpNorm<Eigen::Infinity>(); }

Sums Add(const Sums& a, const Sums& b) {
  return {a.cost + b.cost, a.cost_rounding + b.cost_rounding, a.grad_sq + b.grad_sq};
}

// The two costs the chain is instantiated for (incremental_chain.h): res at (x_u, x_v) with its
// Jacobians, rows past res.dim zero; the retraction; the residual scale of the rounding bound
// (cost.h); and the quaternion sign rule (epgo_cost.h), applied once when an edge is added.
void Evaluate(const CostEdge& e, const SE3& x_u, const SE3& x_v, EdgeResidual* res) {
  EvaluateEdge(e, x_u, x_v, true, res);
  res->r.tail(6 - res->dim).setZero();  // rows past dim are zero in the Jacobians too
}
void Evaluate(const EpgoEdge& e, const QuatPose& x_u, const QuatPose& x_v, EpgoResidual* res) {
  EvaluateEpgoEdge(e, x_u, x_v, true, res);  // zero past dim
}
SE3 RetractValue(const SE3& x, const Vec6& delta) { return Retract(x, delta); }
QuatPose RetractValue(const QuatPose& x, const Vec6& delta) { return Plus(x, delta); }
double Scale(const CostEdge& e, const SE3& x_u, const SE3& x_v) { return ResidualScale(e, x_u, x_v); }
double Scale(const EpgoEdge& e, const QuatPose& x_u, const QuatPose& x_v) { return EpgoResidualScale(e, x_u, x_v); }
void Align(CostEdge*, const SE3&, const SE3&) {}
void Align(EpgoEdge* e, const QuatPose& x_u, const QuatPose& x_v) { AlignSign(e, x_u, x_v); }

}  // namespace

namespace incremental_detail {

void SumTree::Set(int i, const Sums& s) {
  if (i >= capacity_) {  // grow to a power of two, keeping the leaves
    int capacity = std::max(capacity_, 64);
    while (capacity <= i) capacity *= 2;
    std::vector<Sums> tree(2 * static_cast<std::size_t>(capacity));
    for (int j = 0; j < capacity_; ++j) tree[capacity + j] = tree_[capacity_ + j];
    tree_.swap(tree);
    capacity_ = capacity;
    for (int n = capacity_ - 1; n >= 1; --n) {
      const Sums &a = tree_[2 * n], &b = tree_[2 * n + 1];
      tree_[n] = Add(a, b);
    }
  }
  int n = capacity_ + i;
  tree_[n] = s;
  for (n /= 2; n >= 1; n /= 2) {
    const Sums &a = tree_[2 * n], &b = tree_[2 * n + 1];
    tree_[n] = Add(a, b);
  }
}

}  // namespace incremental_detail

template <class M>
IncrementalChainT<M>::IncrementalChainT(int block_nodes) : r_(block_nodes), d_(6 * block_nodes) {
  MRLOC_CHECK(block_nodes > 0, "incremental: a block needs a node");
}

template <class M>
typename M::Value IncrementalChainT<M>::ValueOf(int v) const {
  MRLOC_CHECK(v >= 0 && v / r_ < steps(), "incremental: no variable " << v);
  return X(v);
}

template <class M>
double IncrementalChainT<M>::GradientNorm() const { return std::sqrt(std::max(0.0, sums_.Total().grad_sq)); }

template <class M>
void IncrementalChainT<M>::Linearize(int t, bool own) {
  Block& b = blocks_[t];
  Residual res;
  Mat66 H_uu, H_vv, H_vu;  // H_vu = ∂²c/∂v∂u
  // res at (x_u, x_v), and H_uu, H_vv, H_vu: JᵀJ, or the exact Hessian with b.exact.
  auto linearize = [&](const Edge& e, const Value& x_u, const Value& x_v) {
    Evaluate(e, x_u, x_v, &res);
    bool exact = false;
    if constexpr (M::kExactHessian) {
      if (b.exact) {
        ExactEdgeHessian(e, x_u, x_v, &H_uu, &H_vv, &H_vu);
        exact = true;
      }
    }
    if (!exact) {
      H_uu.noalias() = res.J_u.transpose() * res.J_u;
      H_vv.noalias() = res.J_v.transpose() * res.J_v;
      H_vu.noalias() = res.J_v.transpose() * res.J_u;
    }
  };
  Eigen::MatrixXd& U = b.U;
  Eigen::VectorXd& u = b.u;
  if (own) {
    U.setZero(d_, d_);
    u.setZero(d_);
  }
  for (const Edge& e : own ? std::span<const Edge>(b.own) : std::span<const Edge>()) {
    const bool free_u = e.u != kGroundedIndex, free_v = e.v != kGroundedIndex;
    linearize(e, free_u ? Theta(e.u) : e.fixed, free_v ? Theta(e.v) : e.fixed);
    const int pu = free_u ? 6 * (e.u % r_) : 0, pv = free_v ? 6 * (e.v % r_) : 0;
    if (free_u) {
      U.block<6, 6>(pu, pu) += H_uu;
      u.segment<6>(pu).noalias() += res.J_u.transpose() * res.r;
    }
    if (free_v) {
      U.block<6, 6>(pv, pv) += H_vv;
      u.segment<6>(pv).noalias() += res.J_v.transpose() * res.r;
    }
    if (free_u && free_v) {
      U.block<6, 6>(pv, pu) += H_vu;
      U.block<6, 6>(pu, pv) += H_vu.transpose();
    }
  }
  for (CrossEdge& c : b.cross) {
    linearize(c.edge, Theta(c.edge.u), Theta(c.edge.v));
    const auto& J_prev = c.prev_is_u ? res.J_u : res.J_v;
    const auto& J_cur = c.prev_is_u ? res.J_v : res.J_u;
    c.H_prev = c.prev_is_u ? H_uu : H_vv;
    c.H_cur = c.prev_is_u ? H_vv : H_uu;
    c.H_cur_prev = c.prev_is_u ? H_vu : Mat66(H_vu.transpose());
    c.g_prev.noalias() = J_prev.transpose() * res.r;
    c.g_cur.noalias() = J_cur.transpose() * res.r;
  }
  if (b.exact) exact_blocks_.push_back(t);
}

template <class M>
int IncrementalChainT<M>::RevertExact() {
  if (exact_blocks_.empty()) return steps();
  std::sort(exact_blocks_.begin(), exact_blocks_.end());
  exact_blocks_.erase(std::unique(exact_blocks_.begin(), exact_blocks_.end()), exact_blocks_.end());
  const std::vector<int> exact = std::move(exact_blocks_);
  exact_blocks_.clear();
  for (int b : exact) {
    blocks_[b].exact = false;
    Linearize(b);
  }
  return std::max(exact.front() - 1, 0);
}

template <class M>
void IncrementalChainT<M>::EliminateOrFallBack(int from) {
  indefinite_ = false;
  if (Eliminate(from)) return;
  if (!exact_blocks_.empty()) {
    // Exact Hessians can be indefinite away from the minimizer. The first time in a step they go
    // back to JᵀJ, after which Gauss–Newton usually converges (on the simulator's runs, 1.6×
    // fewer eliminations than damping); after that, when it has stalled again, they are damped as
    // LM does, and go back to JᵀJ only if that does not help.
    const double undamped = lambda_;
    if (stats_.reverted > 0) {
      for (lambda_ = std::max(10 * lambda_, kInitialLambda); lambda_ <= kMaxExactLambda; lambda_ *= 10) {
        ++stats_.damped_eliminations;
        if (Eliminate(from)) {
          indefinite_ = true;
          return;
        }
      }
    }
    lambda_ = undamped;
    ++stats_.reverted;
    from = std::min(from, RevertExact());
    if (Eliminate(from)) return;
  }
  throw InputError("incremental: the information of a step is not positive definite "
                   "(a robot without odometry or measurements?)");
}

template <class M>
bool IncrementalChainT<M>::Eliminate(int from) {
  const int n = steps();
  // Blocks ≥ from get factors damped by λ, or undamped ones (then none is damped if from is at
  // or below the oldest damped block).
  if (lambda_ > 0) {
    damped_from_ = std::min(damped_from_, from);
  } else if (from <= damped_from_) {
    damped_from_ = kNoneDamped;
  }
  Eigen::MatrixXd A, C, N, W;
  Eigen::VectorXd a, nv, w;
  for (int t = from; t < n; ++t) {
    Block& b = blocks_[t];
    A = b.Lambda + b.U;
    Eigen::VectorXd& ba = b.a;
    ba = b.eta + b.u;
    const bool last = t + 1 == n;
    if (!last) {
      for (const CrossEdge& c : blocks_[t + 1].cross) {
        A.block<6, 6>(6 * c.prev, 6 * c.prev) += c.H_prev;
        ba.segment<6>(6 * c.prev) += c.g_prev;
      }
    }
    if (last) newest_information_ = A;  // undamped: H⁻¹'s newest block is its inverse
    if (lambda_ > 0) A.diagonal() += lambda_ * A.diagonal().cwiseMax(1e-12);  // as NormalEquations::Damped
    b.llt.compute(A);
    if (b.llt.info() != Eigen::Success) return false;
    ++stats_.eliminated;
    if (last) continue;
    // Λ_{t+1} = N − C A⁻¹ Cᵀ = N − WᵀW and η_{t+1} = n − Wᵀw, with W = L⁻¹Cᵀ, w = L⁻¹a.
    C.setZero(d_, d_);
    N.setZero(d_, d_);
    nv.setZero(d_);
    for (const CrossEdge& c : blocks_[t + 1].cross) {
      C.block<6, 6>(6 * c.cur, 6 * c.prev) += c.H_cur_prev;
      N.block<6, 6>(6 * c.cur, 6 * c.cur) += c.H_cur;
      nv.segment<6>(6 * c.cur) += c.g_cur;
    }
    W = b.llt.matrixL().solve(C.transpose());
    w = b.llt.matrixL().solve(b.a);
    Block& next = blocks_[t + 1];
    next.Lambda = N;
    next.Lambda.noalias() -= W.transpose() * W;
    next.eta = nv;
    next.eta.noalias() -= W.transpose() * w;
  }
  return true;
}

template <class M>
void IncrementalChainT<M>::SetX(Block& b) const {
  const Eigen::VectorXd& delta = b.delta;
  for (int i = 0; i < r_; ++i) b.x[i] = RetractValue(b.theta[i], delta.segment<6>(6 * i));
}

template <class M>
int IncrementalChainT<M>::BackSubstitute(int from, double wildfire, std::vector<Eigen::VectorXd>* previous) {
  const int n = steps();
  previous->clear();
  Block& newest = blocks_[n - 1];
  previous->push_back(newest.delta);
  newest.delta = -newest.llt.solve(newest.a);
  SetX(newest);
  ++stats_.substituted;
  int oldest = n - 1;
  Eigen::VectorXd rhs;
  for (int t = n - 2; t >= 0; --t) {
    Block& b = blocks_[t];
    const Eigen::VectorXd& next_delta = blocks_[t + 1].delta;
    if (t < from && (next_delta - b.next_used).cwiseAbs().maxCoeff() <= wildfire) break;
    rhs = b.a;  // a_t + C_tᵀ δ_{t+1}
    for (const CrossEdge& c : blocks_[t + 1].cross)
      rhs.segment<6>(6 * c.prev).noalias() += c.H_cur_prev.transpose() * next_delta.segment<6>(6 * c.cur);
    previous->push_back(b.delta);
    b.delta = -b.llt.solve(rhs);
    b.next_used = next_delta;
    SetX(b);
    ++stats_.substituted;
    oldest = t;
  }
  return oldest;
}

template <class M>
void IncrementalChainT<M>::UpdateSums(int t) {
  const Block& b = blocks_[t];
  Sums s;
  Eigen::VectorXd g = Eigen::VectorXd::Zero(d_);
  Residual res;
  const double eps = std::numeric_limits<double>::epsilon();
  auto add = [&](const Edge& e, bool cost) {
    const bool free_u = e.u != kGroundedIndex, free_v = e.v != kGroundedIndex;
    const Value& x_u = free_u ? X(e.u) : e.fixed;
    const Value& x_v = free_v ? X(e.v) : e.fixed;
    Evaluate(e, x_u, x_v, &res);
    if (cost) {
      const double c = 0.5 * res.r.squaredNorm();
      s.cost += c;
      s.cost_rounding += 16 * eps * (res.r.norm() * Scale(e, x_u, x_v) + c);  // as NormalEquations::Build
    }
    if (free_u && e.u / r_ == t) g.segment<6>(6 * (e.u % r_)).noalias() += res.J_u.transpose() * res.r;
    if (free_v && e.v / r_ == t) g.segment<6>(6 * (e.v % r_)).noalias() += res.J_v.transpose() * res.r;
  };
  for (const Edge& e : b.own) add(e, true);
  for (const CrossEdge& c : b.cross) add(c.edge, true);
  if (t + 1 < steps()) {
    for (const CrossEdge& c : blocks_[t + 1].cross) add(c.edge, false);
  }
  s.grad_sq = g.squaredNorm();
  sums_.Set(t, s);
}

template <class M>
SolveSummary IncrementalChainT<M>::AddStep(std::span<const Value> warm, std::span<const Edge> edges,
                                           const IncrementalOptions& o) {
  MRLOC_CHECK(static_cast<int>(warm.size()) == r_, "incremental: " << warm.size() << " warm values for " << r_);
  stats_ = {};
  const int t = steps();
  Block nb;
  nb.theta.assign(warm.begin(), warm.end());
  nb.x = nb.theta;
  nb.delta.setZero(d_);
  nb.next_used.setZero(d_);
  nb.Lambda.setZero(d_, d_);
  nb.eta.setZero(d_);
  for (Edge e : edges) {
    const int bu = e.u == kGroundedIndex ? t : e.u / r_;
    const int bv = e.v == kGroundedIndex ? t : e.v / r_;
    if (std::max(bu, bv) != t || std::min(bu, bv) < t - 1 || std::min(e.u, e.v) < kGroundedIndex)
      throw InputError("incremental: an edge of step " + std::to_string(t) + " joins variables " +
                       std::to_string(e.u) + " and " + std::to_string(e.v) +
                       ": each edge must join a step with itself or with the step before it");
    const auto start = [&](int v, int block) -> const Value& {
      return v == kGroundedIndex ? e.fixed : block == t ? warm[static_cast<std::size_t>(v % r_)] : X(v);
    };
    Align(&e, start(e.u, bu), start(e.v, bv));
    if (bu == bv) {
      nb.own.push_back(e);
    } else {
      CrossEdge c;
      c.edge = e;
      c.prev_is_u = bu == t - 1;
      c.prev = (c.prev_is_u ? e.u : e.v) % r_;
      c.cur = (c.prev_is_u ? e.v : e.u) % r_;
      nb.cross.push_back(std::move(c));
    }
  }
  blocks_.push_back(std::move(nb));
  Linearize(t);
  // f at the warm start: block t's edges and block t − 1's gradient, which its new cross edges
  // change.
  UpdateSums(t);
  if (t > 0) UpdateSums(t - 1);
  SolveSummary s;
  s.initial_cost = sums_.Total().cost;
  s.termination = Termination::kMaxIterations;
  int from = std::max(t - 1, 0);
  first_changed_ = t;
  lambda_ = 0;
  EliminateOrFallBack(from);
  bool exact = false;  // relinearize with exact Hessians (header comment)
  int slow_rounds = 0;
  double last_gradient = std::numeric_limits<double>::infinity();
  std::vector<int> marked;
  std::vector<Eigen::VectorXd> previous;
  double f = s.initial_cost;
  while (true) {
    const int oldest = BackSubstitute(from, o.wildfire_threshold, &previous);
    first_changed_ = std::min(first_changed_, oldest);
    auto update = [&] {
      for (int b = std::max(oldest - 1, 0); b <= t; ++b) UpdateSums(b);
      return sums_.Total();
    };
    Sums total = update();
    const auto uphill = [&](const Sums& at) {
      return at.cost > f + at.cost_rounding + 64 * std::numeric_limits<double>::epsilon() * std::abs(f);
    };
    bool backtracked = false, extrapolated = false;
    std::vector<Eigen::VectorXd> step;
    // x = θ ⊕ (δ_old + α(δ − δ_old)) on the blocks just solved.
    const auto move_to = [&](double alpha) {
      if (step.empty()) {
        step.resize(previous.size());
        for (std::size_t j = 0; j < previous.size(); ++j) step[j] = blocks_[t - j].delta - previous[j];
      }
      for (std::size_t j = 0; j < previous.size(); ++j) {
        Block& b = blocks_[t - j];
        b.delta = previous[j] + alpha * step[j];
        SetX(b);
      }
      return update();
    };
    if (uphill(total)) {
      // Backtrack: α = ½, ¼, …
      double alpha = 1;
      for (int h = 0; h < 40 && uphill(total); ++h) {
        alpha *= 0.5;
        total = move_to(alpha);
      }
      if (uphill(total)) {  // no decrease along the step: keep the previous estimate
        for (std::size_t j = 0; j < previous.size(); ++j) {
          Block& b = blocks_[t - j];
          b.delta = previous[j];
          SetX(b);
        }
        total = update();
        s.termination = Termination::kNoProgress;
        break;
      }
      backtracked = true;
      ++stats_.backtracks;
    } else if (indefinite_) {
      // The exact Hessian had negative curvature (damped until positive definite): near a saddle
      // point the damped step is short along it, so it is extended, α = 2, 4, …, while f falls.
      double alpha = 1;
      for (int h = 0; h < kMaxExtrapolations; ++h) {
        const Sums further = move_to(2 * alpha);
        if (!(further.cost < total.cost - further.cost_rounding)) {
          total = move_to(alpha);  // back from the trial that did not lower f
          break;
        }
        alpha *= 2;
        total = further;
      }
      if (alpha > 1) {
        extrapolated = true;
        ++stats_.extrapolations;
      }
    }
    // Levenberg–Marquardt damping of the blocks re-eliminated next: raised after a step that had
    // to be backtracked (Gauss–Newton's quadratic model overshot), lowered after a full step.
    if (backtracked) {
      lambda_ = lambda_ > 0 ? std::min(10 * lambda_, kMaxLambda) : kInitialLambda;
      ++stats_.damped_rounds;
    } else if (lambda_ > 0) {
      lambda_ = lambda_ / 10 < kInitialLambda ? 0 : lambda_ / 10;
    }
    const double decrease = f - total.cost;
    f = total.cost;
    const double gradient = std::sqrt(std::max(0.0, total.grad_sq));
    // ε alone: where rounding keeps ‖grad f‖ above ε (covariance weighting's 1/σ² = 1e12 priors),
    // the steps still fall below β, and stopping there leaves every θ within β of the estimate.
    if (gradient <= o.epsilon) {
      s.termination = Termination::kGradientTolerance;
      break;
    }
    if (o.function_tolerance > 0 && !backtracked && decrease <= o.function_tolerance * f) {
      s.termination = Termination::kFunctionTolerance;
      break;
    }
    slow_rounds = gradient > 0.5 * last_gradient ? slow_rounds + 1 : 0;
    last_gradient = gradient;
    if (slow_rounds >= 2 && o.exact_hessian_fallback) exact = true;
    marked.clear();
    // After backtracking δ no longer solves the linear system: every moved block is relinearized.
    for (int b = oldest; b <= t; ++b)
      if (backtracked || extrapolated || InfNorm(blocks_[b].delta) > o.relinearize_threshold)
        marked.push_back(b);
    if (marked.empty() && damped_from_ == kNoneDamped) {
      s.termination = Termination::kStepTolerance;
      break;
    }
    if (s.iterations >= o.max_iterations) break;
    if (marked.empty()) {
      // Damped steps below β are not Gauss–Newton's: solve again with JᵀJ, undamped, which the
      // stop above then tests.
      ++s.iterations;
      lambda_ = 0;
      exact = false;
      slow_rounds = 0;
      from = std::min(damped_from_, RevertExact());
      EliminateOrFallBack(from);
      continue;
    }
    ++s.iterations;
    if (exact) ++stats_.exact_rounds;
    if (stats_.oldest_relinearized < 0 || marked.front() < stats_.oldest_relinearized)
      stats_.oldest_relinearized = marked.front();
    for (int b : marked) {  // θ ← θ ⊕ δ, δ ← 0: the estimate is unchanged, the system is rebuilt
      Block& blk = blocks_[b];
      blk.theta = blk.x;
      blk.delta.setZero();
      ++stats_.relinearized;
    }
    for (int b : marked) {
      blocks_[b].exact = exact;
      Linearize(b);
      // Block b + 1's own edges do not involve θ_b: only its cross edges are relinearized.
      if (b + 1 <= t && !std::binary_search(marked.begin(), marked.end(), b + 1)) Linearize(b + 1, false);
    }
    from = std::max(marked.front() - 1, 0);
    EliminateOrFallBack(from);
  }
  if (damped_from_ != kNoneDamped) {  // leave undamped factors and newest information
    lambda_ = 0;
    EliminateOrFallBack(damped_from_);
  }
  const Sums total = sums_.Total();
  s.final_cost = total.cost;
  s.final_gradient_norm = std::sqrt(std::max(0.0, total.grad_sq));
  return s;
}

template class IncrementalChainT<RpgoChainModel>;
template class IncrementalChainT<EpgoChainModel>;

}  // namespace mrloc
