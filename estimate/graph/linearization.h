// The linearized system of a pose-graph cost (cost.h) in local coordinates [δ_t; δ_R] per node:
// the Gauss–Newton normal equations H = JᵀJ, g = Jᵀr, assembled from the edge Jacobians of
// EvaluateEdge, or the exact Hessian of the pullback f∘Retract_x at 0. Used by the LM solver and
// by any estimator that needs H and g (Schur complements, information matrices, filters).
// tests/estimate/test_linearization.cpp checks g and H against finite differences.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <limits>
#include <span>
#include <vector>

#include "estimate/common/check.h"
#include "estimate/graph/cost.h"

namespace mrloc {

// Hessian blocks of one edge's cost c_e in local coordinates, by 4th-order central differences of
// its analytic gradient (error ~h⁴ + ε/h ≈ 1e-11 relative), symmetrized: Huu = ∂²c/∂u², Hvv,
// Hvu = ∂²c/∂v∂u. A fixed end (the grounded node, a landmark) has a zero block.
void ExactEdgeHessian(const CostEdge& e, const SE3& x_u, const SE3& x_v, Mat66* Huu, Mat66* Hvv,
                      Mat66* Hvu);

// Adds Σ_k r_k ∇²r_k of an unweighted edge (the part of its Hessian that JᵀJ leaves out), in the
// same local coordinates, to Huu, Hvv and Hvu, given res = EvaluateEdge at (x_u, x_v). Exact for
// position, distance and the paper's bearing residuals; for rotation residuals r_R it keeps the
// cross term ½ R_uv [r_R]× of ∂²/∂φ_u∂φ_v and leaves out O(‖r_R‖²) (docs/estimators.md). Whitened
// and angle-bearing edges add nothing. Checked against ExactEdgeHessian (test_linearization.cpp).
void AddSecondOrderTerms(const CostEdge& e, const SE3& x_u, const SE3& x_v, const EdgeResidual& res, Mat66* Huu,
                         Mat66* Hvv, Mat66* Hvu);

// The covariance of ξ in x·Exp(ξ), ξ = [ρ; φ], from that of the cost's local coordinates
// δ = [δ_t; δ_R] at x (δ_t = Rρ, δ_R = φ), symmetrized.
Mat6 XiCovariance(const SE3& x, const Mat6& P_delta);

// The covariances of variables `vars` of a weighted cost at x: the diagonal 6×6 blocks of
// H⁻¹ (H = JᵀJ, the Fisher information of whitened residuals at x), each converted from the
// cost's local coordinates [δ_t; δ_R] to ξ = [ρ; φ] of T·Exp(ξ) (δ_t = Rρ, δ_R = φ). H must be
// positive definite (the priors fix the gauge): an InternalError otherwise.
std::vector<Mat6> MarginalCovariances(const PoseGraphCost& cost, const std::vector<SE3>& x,
                                      const std::vector<int>& vars);

// The covariance (of ξ in T·Exp(ξ)) of variable `var`'s estimate at x, the minimizer of a weighted
// cost whose edges' errors are independent except within and across the groups group[e] >= 0,
// whose correlations are unknown (covariance intersection of a sum). With A_e the whitened edge
// Jacobian, M = (H⁻¹)'s rows of `var` and S_g = Σ_{e∈g} A_eᵀA_e, the estimate's error is
// M Σ_e A_eᵀ w_e, so for any ω_g > 0 with Σ ω_g = 1
//   Cov ⪯ Σ_g M S_g Mᵀ/ω_g + Σ_{e∉groups} M A_eᵀA_e Mᵀ,
// and ω_g ∝ √tr(M S_g Mᵀ) minimizes the trace. With each group a single independent edge and
// ω_g = 1 this is H⁻¹'s block (the sandwich H⁻¹ H H⁻¹); *omega receives the ω_g in increasing
// group order. `given`, if not empty, is used instead (one ω per group, in that order).
Mat6 CiMarginalCovariance(const PoseGraphCost& cost, const std::vector<SE3>& x, int var,
                          const std::vector<int>& group, std::vector<double>* omega = nullptr,
                          std::span<const double> given = {});

// The Gauss–Newton system H = JᵀJ (lower triangle, compressed column), g = Jᵀr of a fixed graph.
// The sparsity pattern and, for every edge, where its 6×6 blocks live in H's value array are
// computed once; each iteration only writes values.
class NormalEquations {
 public:
  // kDense keeps H as a dense matrix (its lower triangle): for graphs of a few nodes (a D-RPGO
  // local graph), where building the sparse pattern costs more than the dense arithmetic.
  enum class Storage { kSparse, kDense };
  explicit NormalEquations(const PoseGraphCost& cost, Storage storage = Storage::kSparse)
      : cost_(cost), dense_(storage == Storage::kDense) {
    const int n = cost.num_nodes();
    if (dense_) {
      H_dense_.setZero(6 * n, 6 * n);
      g_.setZero(6 * n);
      return;
    }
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
    g_.setZero(6 * n);
  }

  // Fills H and g at x; returns the cost. rounding() then bounds its rounding error (cost.h).
  // With `exact`, H is the Hessian of the pullback f∘Retract_x at 0 instead of JᵀJ: each edge's
  // 12×12 block comes from central differences of its analytic gradient (ExactEdgeHessian).
  // With `second_order` (and not `exact`), H = JᵀJ + AddSecondOrderTerms: nearly the exact
  // Hessian of unweighted edges, at the cost of a few 3×3 products per edge.
  double Build(const std::vector<SE3>& x, bool exact = false, bool second_order = false) {
    double noise = 0, grad_noise = 0;
    if (dense_) {
      H_dense_.setZero();
    } else {
      std::fill(H_.valuePtr(), H_.valuePtr() + H_.nonZeros(), 0.0);
    }
    g_.setZero();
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
      const double scale = ResidualScale(e, x_u, x_v);
      noise += r.norm() * scale;
      // Rows past d are zero (EvaluateEdge), so the fixed-size 6×6 products equal the d-row ones.
      res.r.tail(6 - d).setZero();
      const Mat66& Jv = res.J_v;
      const Mat66& Ju = res.J_u;
      grad_noise += (Ju.norm() + Jv.norm()) * scale;
      const bool free_u = e.u != kGroundedIndex, free_v = e.v != kGroundedIndex;
      if (free_v) g_.segment<6>(6 * e.v).noalias() += Jv.transpose() * res.r;
      if (free_u) g_.segment<6>(6 * e.u).noalias() += Ju.transpose() * res.r;
      Mat66 Huu, Hvv, Hvu;  // Hvu = ∂²c/∂v∂u
      if (exact) {
        ExactEdgeHessian(e, x_u, x_v, &Huu, &Hvv, &Hvu);
      } else {
        // Only the blocks of free ends (a prior or landmark edge has one).
        if (free_v) Hvv.noalias() = Jv.transpose() * Jv;
        if (free_u) Huu.noalias() = Ju.transpose() * Ju;
        if (free_u && free_v) Hvu.noalias() = Jv.transpose() * Ju;
        if (second_order) {
          if (!free_u) Huu.setZero();
          if (!free_v) Hvv.setZero();
          if (!free_u || !free_v) Hvu.setZero();
          AddSecondOrderTerms(e, x_u, x_v, res, &Huu, &Hvv, &Hvu);
        }
      }
      if (dense_) {
        if (free_v) H_dense_.block<6, 6>(6 * e.v, 6 * e.v) += Hvv;
        if (free_u) H_dense_.block<6, 6>(6 * e.u, 6 * e.u) += Huu;
        if (free_u && free_v) {
          if (e.u > e.v) H_dense_.block<6, 6>(6 * e.u, 6 * e.v) += Hvu.transpose();
          else H_dense_.block<6, 6>(6 * e.v, 6 * e.u) += Hvu;
        }
        continue;
      }
      if (free_v) Add(slots_[i].vv, Hvv, true);
      if (free_u) Add(slots_[i].uu, Huu, true);
      // Block (max, min): rows of the larger index.
      if (free_u && free_v) Add(slots_[i].uv, e.u > e.v ? Mat66(Hvu.transpose()) : Hvu, false);
    }
    rounding_ = 16 * std::numeric_limits<double>::epsilon() * (noise + f);
    grad_rounding_ = std::numeric_limits<double>::epsilon() * grad_noise;
    return f;
  }
  double rounding() const { return rounding_; }
  // A bound on the rounding error of ‖g‖ (PoseGraphCost::CostAndGradient).
  double gradient_rounding() const { return grad_rounding_; }

  // A = H + λ·diag(max(H_ii, 1e-12)), same pattern as H. Sparse storage only.
  void Damped(double lambda, Eigen::SparseMatrix<double>* A) const {
    MRLOC_CHECK(!dense_, "Damped: dense storage");
    if (A->nonZeros() != H_.nonZeros()) *A = H_;
    std::copy(H_.valuePtr(), H_.valuePtr() + H_.nonZeros(), A->valuePtr());
    for (int slot : diag_) A->valuePtr()[slot] += lambda * std::max(H_.valuePtr()[slot], 1e-12);
  }

  bool dense() const { return dense_; }
  // H, lower triangle: H() with sparse storage, HDense() with dense storage.
  const Eigen::SparseMatrix<double>& H() const {
    MRLOC_CHECK(!dense_, "H(): dense storage");
    return H_;
  }
  const Eigen::MatrixXd& HDense() const {
    MRLOC_CHECK(dense_, "HDense(): sparse storage");
    return H_dense_;
  }
  // H·v from the lower triangle, either storage.
  Eigen::VectorXd HTimes(const Eigen::VectorXd& v) const {
    if (dense_) return H_dense_.selfadjointView<Eigen::Lower>() * v;
    return H_.selfadjointView<Eigen::Lower>() * v;
  }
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
  bool dense_ = false;
  Eigen::MatrixXd H_dense_;  // dense storage: H's lower triangle (the upper is left zero)
  Eigen::SparseMatrix<double> H_;
  Eigen::VectorXd g_;
  std::vector<EdgeSlots> slots_;
  std::vector<int> diag_;
  double rounding_ = 0;
  double grad_rounding_ = 0;
};

}  // namespace mrloc
