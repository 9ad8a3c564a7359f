// The rank-r relaxation of pose-graph optimization with translations eliminated (SE-Sync: Rosen,
// Carlone, Bandeira and Leonard, IJRR 38(2–3), 2019, Sec. 4), as data and products only; the
// solver is certified.h.
//
// Edges e = (i, j, R̃, t̃, s̃, κ, τ) over n nodes in dimension d ∈ {2, 3}. The objective is SE-Sync's
//   F(R, t) = Σ_e κ ‖R_j − R_i R̃‖²_F + τ ‖t_j + R_j s̃ − t_i − R_i t̃‖²      (no factor ½)
// with s̃ = 0 in SE-Sync; s̃ ≠ 0 when end j stands for a frame rigidly attached to node j at s̃
// (a node merged into another, certified_graph.h). The translational residuals stay linear in
// (t, R), so the elimination below is unchanged; only Σ̃ gains off-diagonal blocks.
// Minimizing over t for fixed R leaves F = tr(X ᵀ Q X), X ∈ R^{dn×d} stacking the blocks X_i = R_iᵀ,
//   Q = C − Ṽᵀ L_τ⁺ Ṽ,   C = L(G̃ρ) + Σ̃,
// the generalized Schur complement of the sparse data matrix M = [L_τ Ṽ; Ṽᵀ C]. With the
// residual written t·a_e − R·b_e (a_e = e_j − e_i; b_e holds t̃ in block i and −s̃ in block j):
//   L_τ = Σ τ a aᵀ,  Ṽ = Σ τ a bᵀ,  Σ̃ = Σ τ b bᵀ,
// and the connection Laplacian L(G̃ρ): κI on blocks ii and jj, −κR̃ on block ij, −κR̃ᵀ on ji.
// Q is dense, so it is never formed: Q·V solves L_τ with node 0's translation held at 0 (Ṽ's
// columns sum to zero, so any solution of L_τ z = ṼV gives the same Ṽᵀz).
//
// The relaxation replaces each X_i by a d×r matrix with orthonormal rows (a point of the Stiefel
// manifold St(d, r), transposed): X ∈ R^{dn×r}. Its certificate matrix is
//   S(X) = Q − Λ(X),  Λ = BlockDiag_i Sym((QX)_i X_iᵀ),
// and X is a global minimizer of the semidefinite relaxation iff S(X) ⪰ 0 (SE-Sync Thm. 7).
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Sparse>

namespace mrloc {

class SchurFactor;

struct SyncEdge {
  int i = 0, j = 0;   // nodes, 0 ≤ i, j < n, i ≠ j
  Eigen::MatrixXd R;  // R̃, d×d rotation of j relative to i
  Eigen::VectorXd t;  // t̃, d
  Eigen::VectorXd s;  // s̃, d, or empty for 0 (SE-Sync's edges)
  double kappa = 1;   // κ > 0
  double tau = 1;     // τ > 0
};

// F(R, t) of the edges, term by term (the independent form of tr(XᵀQX)); R_i = blocks of Rt
// transposed (Rt: dn×d, block i = R_iᵀ), t: n×d (row i = t_iᵀ).
double SyncObjective(const std::vector<SyncEdge>& edges, const Eigen::MatrixXd& Rt, const Eigen::MatrixXd& t);

// The result of testing S(X) + δI ≻ 0 by a sparse LDLᵀ of [L_τ' Ṽ'; Ṽ'ᵀ C − Λ + δI] (' : node 0's
// translation removed), whose Schur complement is S + δI: positive pivots iff S + δI ≻ 0 — no
// eigensolver tolerance. Otherwise each negative pivot D_kk gives x = P⁻¹L⁻ᵀe_k with
// xᵀKx = D_kk < 0, whose rotation part v has vᵀ(S + δI)v ≤ D_kk: a direction of negative curvature,
// refined by Lanczos (Spectra) into the eigenvector of λ_min(S) where that converges.
struct CertificateTest {
  bool positive = false;   // S + δI ≻ 0
  double min_pivot = 0;    // the smallest pivot D_kk
  Eigen::VectorXd v;       // not positive: the found direction of most negative curvature, ‖v‖ = 1
  double curvature = 0;    // not positive: vᵀSv (λ_min(S) where Lanczos converged, else an upper bound on it)
};

class SyncProblem {
 public:
  // An InputError when an edge is malformed or the graph is not connected.
  SyncProblem(int n, int d, std::vector<SyncEdge> edges);
  ~SyncProblem();
  SyncProblem(const SyncProblem&) = delete;
  SyncProblem& operator=(const SyncProblem&) = delete;

  int n() const { return n_; }
  int d() const { return d_; }
  const std::vector<SyncEdge>& edges() const { return edges_; }

  Eigen::MatrixXd QProduct(const Eigen::MatrixXd& V) const;  // Q·V, V: dn×c
  // f(X) = tr(XᵀQX) as the sum of its edges' squared residuals (with the optimal translations):
  // free of the cancellation in tr(XᵀQX) when the weights are large (parking-garage's reach 10⁶),
  // which would otherwise hide the last digits the trust region's ratio test needs.
  double Objective(const Eigen::MatrixXd& X) const;
  // The tangent-space projection at X: V_i − Sym(V_i X_iᵀ) X_i.
  Eigen::MatrixXd Project(const Eigen::MatrixXd& X, const Eigen::MatrixXd& V) const;
  // grad f = P_X(2QX), given QX.
  Eigen::MatrixXd Gradient(const Eigen::MatrixXd& X, const Eigen::MatrixXd& QX) const { return Project(X, 2 * QX); }
  // Λ(X)'s blocks Sym((QX)_i X_iᵀ), stacked: dn×d.
  Eigen::MatrixXd Lambda(const Eigen::MatrixXd& X, const Eigen::MatrixXd& QX) const;
  // Hess f(X)[V] = 2 P_X(QV − ΛV) for tangent V (Λ from Lambda()).
  Eigen::MatrixXd Hessian(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Lam, const Eigen::MatrixXd& V) const;
  // S(X)·V.
  Eigen::MatrixXd SProduct(const Eigen::MatrixXd& Lam, const Eigen::MatrixXd& V) const;
  // The preconditioner: P_X applied to the rotation block of (K + λI)⁻¹[0; V], K the data
  // matrix with node 0's translation removed and λ = ‖K‖∞ / (10⁶ − 1), so cond(K + λI) ≤ 10⁶
  // (SE-Sync's regularized Cholesky). SPD on the tangent space.
  Eigen::MatrixXd Precondition(const Eigen::MatrixXd& X, const Eigen::MatrixXd& V) const;
  // The retraction: each block of X + V replaced by its nearest matrix with orthonormal rows
  // (the polar factor (AAᵀ)^{-1/2}A).
  Eigen::MatrixXd Retract(const Eigen::MatrixXd& X, const Eigen::MatrixXd& V) const;

  CertificateTest TestCertificate(const Eigen::MatrixXd& Lam, double delta) const;
  // [L_τ' Ṽ'; Ṽ'ᵀ C − Λ + δI] (' : node 0's translation removed), whose Schur complement onto
  // the rotation block is S + δI; always with full d×d diagonal blocks, so that every such
  // matrix has one sparsity pattern (a factorization's analysis is reused).
  Eigen::SparseMatrix<double> CertificateMatrix(const Eigen::MatrixXd& Lam, double delta) const {
    return Kernel(&Lam, 0, delta);
  }

  // Rounds X (dn×r) to rotations (SE-Sync Alg. 2): the best rank-d approximation of XXᵀ, its
  // determinant sign chosen to make most blocks proper, each block projected to SO(d). dn×d.
  Eigen::MatrixXd Round(const Eigen::MatrixXd& X) const;
  // The optimal translations for rotations Rt (dn×d), node 0 at 0: n×d.
  Eigen::MatrixXd Translations(const Eigen::MatrixXd& Rt) const;
  // ‖K‖∞ (the largest absolute row sum of the data matrix): the scale of δ.
  double DataNorm() const { return data_norm_; }

 private:
  // L_τ'⁻¹(Ṽ'V) as the full n×c solution with row 0 = 0.
  Eigen::MatrixXd SolveTranslations(const Eigen::MatrixXd& VV) const;
  // The data matrix K (Λ null) or the certificate matrix, plus `shift` on the whole diagonal and
  // `rotation_shift` on the rotation block's.
  Eigen::SparseMatrix<double> Kernel(const Eigen::MatrixXd* Lam, double shift, double rotation_shift = 0) const;

  int n_, d_;
  std::vector<SyncEdge> edges_;
  Eigen::SparseMatrix<double> C_;      // dn×dn
  Eigen::SparseMatrix<double> V_;      // Ṽ without row 0: (n−1)×dn
  Eigen::SparseMatrix<double> Lred_;   // L_τ without node 0: (n−1)×(n−1)
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> Lred_factor_;
  std::unique_ptr<SchurFactor> precond_;  // of K + λI
  double data_norm_ = 0;
};

// A sparse Cholesky factorization (Eigen's simplicial LLᵀ, AMD ordering) of a matrix with the certificate matrix's
// pattern, [L_τ' Ṽ'; Ṽ'ᵀ B], applied as its Schur complement's inverse: Solve(X, V) is P_X of
// the rotation block of F⁻¹[0; V]. The pattern's analysis is done once.
class SchurFactor {
 public:
  explicit SchurFactor(const SyncProblem& problem);
  ~SchurFactor();
  SchurFactor(const SchurFactor&) = delete;
  SchurFactor& operator=(const SchurFactor&) = delete;
  // Factors `matrix`; false when it is not positive definite.
  bool Factor(const Eigen::SparseMatrix<double>& matrix);
  // Factors the certificate matrix of Λ with μ: false when S + μI is not positive definite.
  bool FactorCertificate(const Eigen::MatrixXd& Lam, double mu);
  Eigen::MatrixXd Solve(const Eigen::MatrixXd& X, const Eigen::MatrixXd& V) const;

 private:
  struct Impl;
  const SyncProblem& problem_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mrloc
