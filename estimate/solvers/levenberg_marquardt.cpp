#include "estimate/solvers/levenberg_marquardt.h"

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "estimate/common/check.h"
#include "estimate/common/error.h"
#include "estimate/solvers/gradient_descent.h"

namespace mrloc {

void LevenbergMarquardtOptions::Validate() const {
  auto fail = [](const char* what) { throw UsageError(std::string("levenberg-marquardt: ") + what); };
  if (!(epsilon >= 0) || !std::isfinite(epsilon)) fail("epsilon must be >= 0");
  if (max_iterations < 0) fail("max_iterations must be >= 0");
  if (!(initial_lambda > 0) || !std::isfinite(initial_lambda)) fail("initial_lambda must be > 0");
}

namespace {

// The edge cost's gradient [g_u; g_v] pulled back through the retraction at δ (eq. (6)): the
// rotation part of the perturbed node's local gradient times Jr(δ_R)ᵀ.
Eigen::Matrix<double, 12, 1> PulledBackGradient(const CostEdge& e, const SE3& x_u, const SE3& x_v,
                                                int j, double h) {
  Vec6 d = Vec6::Zero();
  d[j % 6] = h;
  const bool on_u = j < 6;
  const SE3 yu = on_u ? Retract(x_u, d) : x_u;
  const SE3 yv = on_u ? x_v : Retract(x_v, d);
  EdgeResidual res;
  EvaluateEdge(e, yu, yv, true, &res);
  const auto r = res.r.head(res.dim);
  Eigen::Matrix<double, 12, 1> g;
  g.head<6>() = res.J_u.topRows(res.dim).transpose() * r;
  g.tail<6>() = res.J_v.topRows(res.dim).transpose() * r;
  auto rot = g.segment<3>(on_u ? 3 : 9);
  rot = SO3::RightJacobian(d.tail<3>()).transpose() * Vec3(rot);
  return g;
}

// Hessian blocks of one edge's cost in local coordinates, by 4th-order central differences of
// its analytic gradient (error ~h⁴ + ε/h ≈ 1e-11 relative), symmetrized. A fixed end (the
// grounded node, a landmark) has no block.
void ExactEdgeHessian(const CostEdge& e, const SE3& x_u, const SE3& x_v, Mat66* Huu, Mat66* Hvv,
                      Mat66* Hvu) {
  constexpr double h = 1e-3;
  Eigen::Matrix<double, 12, 12> H = Eigen::Matrix<double, 12, 12>::Zero();
  for (int j = (e.u == kGroundedIndex ? 6 : 0); j < (e.v == kGroundedIndex ? 6 : 12); ++j) {
    H.col(j) = (-PulledBackGradient(e, x_u, x_v, j, 2 * h) + 8 * PulledBackGradient(e, x_u, x_v, j, h) -
                8 * PulledBackGradient(e, x_u, x_v, j, -h) + PulledBackGradient(e, x_u, x_v, j, -2 * h)) /
               (12 * h);
  }
  if (e.u == kGroundedIndex) H.topRows<6>().setZero();
  if (e.v == kGroundedIndex) H.bottomRows<6>().setZero();
  H = 0.5 * (H + H.transpose()).eval();
  *Huu = H.topLeftCorner<6, 6>();
  *Hvv = H.bottomRightCorner<6, 6>();
  *Hvu = H.bottomLeftCorner<6, 6>();
}

// The Gauss–Newton system H = JᵀJ (lower triangle, compressed column), g = Jᵀr of a fixed graph.
// The sparsity pattern and, for every edge, where its 6×6 blocks live in H's value array are
// computed once; each iteration only writes values.
class NormalEquations {
 public:
  explicit NormalEquations(const PoseGraphCost& cost) : cost_(cost) {
    const int n = cost.num_nodes();
    std::vector<Eigen::Triplet<double>> trip;
    auto pattern = [&](int a, int b) {
      for (int c = 0; c < 6; ++c) {
        for (int r = (a == b ? c : 0); r < 6; ++r) trip.emplace_back(6 * a + r, 6 * b + c, 0.0);
      }
    };
    for (int u = 0; u < n; ++u) pattern(u, u);
    for (const CostEdge& e : cost.edges()) {
      if (e.u != kGroundedIndex && e.v != kGroundedIndex) pattern(std::max(e.u, e.v), std::min(e.u, e.v));
    }
    H_.resize(6 * n, 6 * n);
    H_.setFromTriplets(trip.begin(), trip.end());  // duplicates summed: zeros
    H_.makeCompressed();
    slots_.reserve(cost.edges().size());
    for (const CostEdge& e : cost.edges()) {
      EdgeSlots s;
      if (e.v != kGroundedIndex) s.vv = Slot(e.v, e.v);
      if (e.u != kGroundedIndex) s.uu = Slot(e.u, e.u);
      if (e.u != kGroundedIndex && e.v != kGroundedIndex) s.uv = Slot(std::max(e.u, e.v), std::min(e.u, e.v));
      slots_.push_back(s);
    }
    diag_.resize(6 * n);
    for (int i = 0; i < 6 * n; ++i) diag_[i] = Find(i, i);
  }

  // Fills H and g at x; returns the cost. rounding() then bounds its rounding error (cost.h).
  // With `exact`, H is the Hessian of the pullback f∘Retract_x at 0 instead of JᵀJ: each edge's
  // 12×12 block comes from central differences of its analytic gradient (ExactEdgeHessian).
  double Build(const std::vector<SE3>& x, bool exact = false) {
    double noise = 0;
    std::fill(H_.valuePtr(), H_.valuePtr() + H_.nonZeros(), 0.0);
    g_.setZero(H_.rows());
    double f = 0;
    EdgeResidual res;
    for (std::size_t i = 0; i < cost_.edges().size(); ++i) {
      const CostEdge& e = cost_.edges()[i];
      const SE3& x_u = ValueU(e, x);
      const SE3& x_v = ValueV(e, x);
      EvaluateEdge(e, x_u, x_v, true, &res);
      const int d = res.dim;
      const auto r = res.r.head(d);
      f += 0.5 * r.squaredNorm();
      noise += r.norm() * ResidualScale(e, x_u, x_v);
      const auto Jv = res.J_v.topRows(d);
      const auto Ju = res.J_u.topRows(d);
      const bool free_u = e.u != kGroundedIndex, free_v = e.v != kGroundedIndex;
      if (free_v) g_.segment<6>(6 * e.v) += Jv.transpose() * r;
      if (free_u) g_.segment<6>(6 * e.u) += Ju.transpose() * r;
      Mat66 Huu, Hvv, Hvu;  // Hvu = ∂²c/∂v∂u
      if (exact) {
        ExactEdgeHessian(e, x_u, x_v, &Huu, &Hvv, &Hvu);
      } else {
        Hvv = Jv.transpose() * Jv;
        Huu = Ju.transpose() * Ju;
        Hvu = Jv.transpose() * Ju;
      }
      if (free_v) Add(slots_[i].vv, Hvv, true);
      if (free_u) Add(slots_[i].uu, Huu, true);
      // Block (max, min): rows of the larger index.
      if (free_u && free_v) Add(slots_[i].uv, e.u > e.v ? Mat66(Hvu.transpose()) : Hvu, false);
    }
    rounding_ = 16 * std::numeric_limits<double>::epsilon() * (noise + f);
    return f;
  }
  double rounding() const { return rounding_; }

  // A = H + λ·diag(max(H_ii, 1e-12)), same pattern as H.
  void Damped(double lambda, Eigen::SparseMatrix<double>* A) const {
    if (A->nonZeros() != H_.nonZeros()) *A = H_;
    std::copy(H_.valuePtr(), H_.valuePtr() + H_.nonZeros(), A->valuePtr());
    for (int slot : diag_) A->valuePtr()[slot] += lambda * std::max(H_.valuePtr()[slot], 1e-12);
  }

  const Eigen::SparseMatrix<double>& H() const { return H_; }
  const Eigen::VectorXd& g() const { return g_; }

 private:
  using BlockSlot = std::array<int, 6>;  // value index of the block's first stored row, per column
  struct EdgeSlots {
    BlockSlot vv{}, uu{}, uv{};
  };

  int Find(int row, int col) const {
    const int* b = H_.innerIndexPtr() + H_.outerIndexPtr()[col];
    const int* e = H_.innerIndexPtr() + H_.outerIndexPtr()[col + 1];
    const int* it = std::lower_bound(b, e, row);
    MRLOC_CHECK(it != e && *it == row, "pattern misses (" << row << "," << col << ")");
    return static_cast<int>(it - H_.innerIndexPtr());
  }
  BlockSlot Slot(int a, int b) const {
    BlockSlot s;
    for (int c = 0; c < 6; ++c) s[c] = Find(6 * a + (a == b ? c : 0), 6 * b + c);
    return s;
  }
  // Adds B at a block; a diagonal block stores rows c..5 of column c.
  void Add(const BlockSlot& s, const Mat66& B, bool diagonal) {
    double* v = H_.valuePtr();
    for (int c = 0; c < 6; ++c) {
      for (int r = diagonal ? c : 0, k = 0; r < 6; ++r, ++k) v[s[c] + k] += B(r, c);
    }
  }

  const PoseGraphCost& cost_;
  Eigen::SparseMatrix<double> H_;
  Eigen::VectorXd g_;
  std::vector<EdgeSlots> slots_;
  std::vector<int> diag_;
  double rounding_ = 0;
};

}  // namespace

SolveSummary MinimizeLevenbergMarquardt(const PoseGraphCost& cost, std::vector<SE3>* x,
                                        const LevenbergMarquardtOptions& o) {
  SolveSummary s;
  const int n = cost.num_nodes();
  NormalEquations ne(cost);
  double f = ne.Build(*x);
  s.initial_cost = f;
  s.termination = Termination::kMaxIterations;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> ldlt;
  Eigen::SparseMatrix<double> A;
  bool analyzed = false;
  double lambda = o.initial_lambda;
  double nu = 2;
  // Gauss–Newton until it stalls (two accepted steps in a row that fail to halve ‖grad f‖, as
  // on large-residual graphs where JᵀJ misses Σ rᵢ∇²rᵢ), then the exact Hessian.
  bool exact = false;
  int slow_steps = 0;
  std::vector<SE3> trial(x->size());
  std::vector<Vec6> grad_new;
  int solves = 0;
  while (true) {
    const double gnorm = ne.g().norm();
    if (gnorm <= o.epsilon) {
      s.termination = Termination::kGradientTolerance;
      break;
    }
    if (solves >= o.max_iterations) break;
    ++solves;
    ne.Damped(lambda, &A);
    if (!analyzed) {
      ldlt.analyzePattern(A);  // the pattern is the same at every iteration (same graph)
      analyzed = true;
    }
    ldlt.factorize(A);
    bool accepted = false;
    if (ldlt.info() == Eigen::Success) {
      const Eigen::VectorXd delta = ldlt.solve(-ne.g());
      for (int u = 0; u < n; ++u) trial[u] = Retract((*x)[u], delta.segment<6>(6 * u));
      if (solver_detail::SameValues(*x, trial)) {
        s.termination = Termination::kNoProgress;  // below the resolution of the values
        break;
      }
      const double f_new = cost.Cost(trial);
      // Decrease predicted by the Gauss–Newton model f + gᵀδ + ½δᵀHδ.
      const Eigen::VectorXd Hd = ne.H().selfadjointView<Eigen::Lower>() * delta;
      const double predicted = -(ne.g().dot(delta) + 0.5 * delta.dot(Hd));
      if (solver_detail::WithinRounding(f, f_new, ne.rounding())) {
        // f cannot resolve this step: f − f_new ≈ −½δᵀ(g + g_new) (gradient_descent.h).
        cost.CostAndGradient(trial, &grad_new);
        double decrease = 0;
        for (int u = 0; u < n; ++u) {
          decrease -= 0.5 * delta.segment<6>(6 * u).dot(ne.g().segment<6>(6 * u) + grad_new[u]);
        }
        accepted = decrease > 0 && predicted > 0;
        if (accepted) {
          // A good step the cost could not measure: relax the damping as for ρ ≈ 1, so that
          // weakly constrained directions are not left to crawl at rate λD/(λD + λ_min).
          lambda = std::max(lambda / 3, 1e-12);
          nu = 2;
        }
      } else if (f_new < f && predicted > 0) {
        accepted = true;
        const double rho = (f - f_new) / predicted;
        lambda *= std::max(1.0 / 3, 1 - std::pow(2 * rho - 1, 3));
        nu = 2;
      }
    }
    if (accepted) {
      x->swap(trial);
      f = ne.Build(*x, exact);
      ++s.iterations;
      slow_steps = ne.g().norm() > 0.5 * gnorm ? slow_steps + 1 : 0;
      if (!exact && slow_steps >= 2) {
        exact = true;
        f = ne.Build(*x, exact);
      }
    } else {
      lambda *= nu;
      nu *= 2;
      if (lambda > 1e16) {
        s.termination = Termination::kNoProgress;
        break;
      }
    }
  }
  s.final_cost = f;
  s.final_gradient_norm = ne.g().norm();
  return s;
}

}  // namespace mrloc
