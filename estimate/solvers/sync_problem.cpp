#include "estimate/solvers/sync_problem.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <Spectra/SymEigsSolver.h>

#include "estimate/common/check.h"
#include "estimate/common/error.h"

namespace mrloc {
namespace {

using Sparse = Eigen::SparseMatrix<double>;
using Triplets = std::vector<Eigen::Triplet<double>>;

Eigen::MatrixXd Sym(const Eigen::MatrixXd& A) { return 0.5 * (A + A.transpose()); }

// A d×d block (d ≤ 3) without a heap allocation.
using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;
using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Solves L Lᵀ x = b in place for the rows of a row-major b (one pass over L for every column of
// b, where Eigen's sparse triangular solves take one per column). L: lower triangular, CSC.
void SolveLLt(const Eigen::SparseMatrix<double>& L, RowMajor* b) {
  const long N = L.cols(), c = b->cols();
  const int* outer = L.outerIndexPtr();
  const int* inner = L.innerIndexPtr();
  const double* value = L.valuePtr();
  double* x = b->data();
  for (long j = 0; j < N; ++j) {  // L y = b; the diagonal is each column's first entry
    double* xj = x + j * c;
    const double inv = 1 / value[outer[j]];
    for (long k = 0; k < c; ++k) xj[k] *= inv;
    for (int p = outer[j] + 1; p < outer[j + 1]; ++p) {
      double* xi = x + static_cast<long>(inner[p]) * c;
      const double l = value[p];
      for (long k = 0; k < c; ++k) xi[k] -= l * xj[k];
    }
  }
  for (long j = N - 1; j >= 0; --j) {  // Lᵀ x = y
    double* xj = x + j * c;
    for (int p = outer[j] + 1; p < outer[j + 1]; ++p) {
      const double* xi = x + static_cast<long>(inner[p]) * c;
      const double l = value[p];
      for (long k = 0; k < c; ++k) xj[k] -= l * xi[k];
    }
    const double inv = 1 / value[outer[j]];
    for (long k = 0; k < c; ++k) xj[k] *= inv;
  }
}

// The nearest rotation to a d×d matrix (Frobenius): U·diag(1, …, det(UVᵀ))·Vᵀ.
Eigen::MatrixXd NearestRotation(const Eigen::MatrixXd& A) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::MatrixXd D = Eigen::MatrixXd::Identity(A.rows(), A.cols());
  D(A.rows() - 1, A.rows() - 1) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

}  // namespace

double SyncObjective(const std::vector<SyncEdge>& edges, const Eigen::MatrixXd& Rt, const Eigen::MatrixXd& t) {
  const long d = Rt.cols();
  double F = 0;
  for (const SyncEdge& e : edges) {
    const Eigen::MatrixXd Ri = Rt.middleRows(d * e.i, d).transpose(), Rj = Rt.middleRows(d * e.j, d).transpose();
    Eigen::VectorXd rt = t.row(e.j).transpose() - t.row(e.i).transpose() - Ri * e.t;
    if (e.s.size()) rt += Rj * e.s;
    F += e.kappa * (Rj - Ri * e.R).squaredNorm() + e.tau * rt.squaredNorm();
  }
  return F;
}

SyncProblem::SyncProblem(int n, int d, std::vector<SyncEdge> edges) : n_(n), d_(d), edges_(std::move(edges)) {
  if (d != 2 && d != 3) throw InputError("synchronization: dimension must be 2 or 3, not " + std::to_string(d));
  if (n < 2) throw InputError("synchronization: needs at least two nodes");
  const long dn = static_cast<long>(d) * n;
  Triplets c, v, l;
  for (std::size_t k = 0; k < edges_.size(); ++k) {
    const SyncEdge& e = edges_[k];
    const std::string where = "synchronization: edge " + std::to_string(k) + " (" + std::to_string(e.i) + ", " +
                              std::to_string(e.j) + ")";
    if (e.i < 0 || e.j < 0 || e.i >= n || e.j >= n || e.i == e.j) throw InputError(where + ": bad nodes");
    if (e.R.rows() != d || e.R.cols() != d || e.t.size() != d || (e.s.size() != 0 && e.s.size() != d))
      throw InputError(where + ": wrong dimension");
    if (!(e.kappa > 0) || !(e.tau > 0) || !std::isfinite(e.kappa) || !std::isfinite(e.tau) || !e.R.allFinite() ||
        !e.t.allFinite())
      throw InputError(where + ": weights must be positive and finite, the measurement finite");
    const long bi = static_cast<long>(d) * e.i, bj = static_cast<long>(d) * e.j;
    // b_e: t̃ in block i, −s̃ in block j.
    Eigen::VectorXd b = Eigen::VectorXd::Zero(2 * d);
    b.head(d) = e.t;
    if (e.s.size()) b.tail(d) = -e.s;
    const long block[2] = {bi, bj};
    for (int a = 0; a < d; ++a) {
      c.emplace_back(bi + a, bi + a, e.kappa);
      c.emplace_back(bj + a, bj + a, e.kappa);
      for (int q = 0; q < d; ++q) {
        c.emplace_back(bi + a, bj + q, -e.kappa * e.R(a, q));
        c.emplace_back(bj + q, bi + a, -e.kappa * e.R(a, q));
      }
    }
    for (int p = 0; p < 2 * d; ++p) {
      if (b(p) == 0) continue;
      const long col = block[p / d] + p % d;
      for (int q = 0; q < 2 * d; ++q)
        if (b(q) != 0) c.emplace_back(col, block[q / d] + q % d, e.tau * b(p) * b(q));  // Σ̃
      // Ṽ = τ a bᵀ (rows: nodes; row 0 is dropped, node 0's translation being held at 0).
      if (e.j > 0) v.emplace_back(e.j - 1, col, e.tau * b(p));
      if (e.i > 0) v.emplace_back(e.i - 1, col, -e.tau * b(p));
    }
    for (const auto& [p, q, w] : {std::tuple{e.i, e.i, e.tau}, {e.j, e.j, e.tau}, {e.i, e.j, -e.tau}, {e.j, e.i, -e.tau}})
      if (p > 0 && q > 0) l.emplace_back(p - 1, q - 1, w);
  }
  C_.resize(dn, dn);
  C_.setFromTriplets(c.begin(), c.end());
  V_.resize(n - 1, dn);
  V_.setFromTriplets(v.begin(), v.end());
  Lred_.resize(n - 1, n - 1);
  Lred_.setFromTriplets(l.begin(), l.end());
  Lred_factor_.compute(Lred_);
  // Connected iff the grounded Laplacian is positive definite.
  const double dmax = Lred_factor_.info() == Eigen::Success ? Lred_factor_.vectorD().maxCoeff() : 0;
  if (Lred_factor_.info() != Eigen::Success || !(Lred_factor_.vectorD().minCoeff() > 1e-13 * dmax))
    throw InputError("synchronization: the pose graph is not connected");
  const Sparse K = Kernel(nullptr, 0);
  for (int k = 0; k < K.outerSize(); ++k) {
    double row = 0;
    for (Sparse::InnerIterator it(K, k); it; ++it) row += std::abs(it.value());
    data_norm_ = std::max(data_norm_, row);
  }
  precond_ = std::make_unique<SchurFactor>(*this);
  MRLOC_CHECK(precond_->Factor(Kernel(nullptr, data_norm_ / (1e6 - 1))), "the regularized data matrix is positive definite");
}

SyncProblem::~SyncProblem() = default;

struct SchurFactor::Impl {
  Eigen::SimplicialLLT<Sparse> llt;
  bool analyzed = false;
  Sparse base;  // the certificate matrix at Λ = 0 (FactorCertificate)
};

SchurFactor::SchurFactor(const SyncProblem& problem) : problem_(problem), impl_(std::make_unique<Impl>()) {}
SchurFactor::~SchurFactor() = default;

bool SchurFactor::Factor(const Sparse& matrix) {
  if (!impl_->analyzed) impl_->llt.analyzePattern(matrix);
  impl_->analyzed = true;
  impl_->llt.factorize(matrix);
  return impl_->llt.info() == Eigen::Success;
}

bool SchurFactor::FactorCertificate(const Eigen::MatrixXd& Lam, double mu) {
  const int d = problem_.d();
  const long n = problem_.n(), m = n - 1;
  if (impl_->base.size() == 0) impl_->base = problem_.CertificateMatrix(Eigen::MatrixXd::Zero(Lam.rows(), d), mu);
  Sparse K = impl_->base;
  for (long i = 0; i < n; ++i)
    for (int a = 0; a < d; ++a)
      for (int b = 0; b < d; ++b) K.coeffRef(m + d * i + a, m + d * i + b) -= Lam(d * i + a, b);
  return Factor(K);
}

Eigen::MatrixXd SchurFactor::Solve(const Eigen::MatrixXd& X, const Eigen::MatrixXd& V) const {
  // F = P⁻¹LLᵀP: x = P⁻¹ L⁻ᵀ L⁻¹ P [0; V].
  const long m = problem_.n() - 1, N = m + V.rows();
  const auto& perm = impl_->llt.permutationP().indices();
  RowMajor b = RowMajor::Zero(N, V.cols());
  for (long k = 0; k < V.rows(); ++k) b.row(perm(m + k)) = V.row(k);
  SolveLLt(impl_->llt.matrixL().nestedExpression(), &b);
  Eigen::MatrixXd x(V.rows(), V.cols());
  for (long k = 0; k < V.rows(); ++k) x.row(k) = b.row(perm(m + k));
  return problem_.Project(X, x);
}

Sparse SyncProblem::Kernel(const Eigen::MatrixXd* Lam, double shift, double rotation_shift) const {
  // [L_τ' Ṽ'; Ṽ'ᵀ C − Λ] + shift·I (K with Λ = 0): the lower triangle suffices for the LDLᵀ,
  // but the full matrix keeps the row sums right.
  const long m = n_ - 1, dn = C_.rows();
  Triplets t;
  t.reserve(static_cast<std::size_t>(Lred_.nonZeros() + 2 * V_.nonZeros() + C_.nonZeros() + (m + dn) * (d_ + 1)));
  for (int k = 0; k < Lred_.outerSize(); ++k)
    for (Sparse::InnerIterator it(Lred_, k); it; ++it) t.emplace_back(it.row(), it.col(), it.value());
  for (int k = 0; k < V_.outerSize(); ++k)
    for (Sparse::InnerIterator it(V_, k); it; ++it) {
      t.emplace_back(it.row(), m + it.col(), it.value());
      t.emplace_back(m + it.col(), it.row(), it.value());
    }
  for (int k = 0; k < C_.outerSize(); ++k)
    for (Sparse::InnerIterator it(C_, k); it; ++it) t.emplace_back(m + it.row(), m + it.col(), it.value());
  for (long i = 0; i < n_; ++i)
    for (int a = 0; a < d_; ++a)
      for (int b = 0; b < d_; ++b)
        t.emplace_back(m + d_ * i + a, m + d_ * i + b, (Lam ? -(*Lam)(d_ * i + a, b) : 0.0) + (a == b ? rotation_shift : 0.0));
  for (long k = 0; k < m + dn; ++k) t.emplace_back(k, k, shift);
  Sparse K(m + dn, m + dn);
  K.setFromTriplets(t.begin(), t.end());
  return K;
}

Eigen::MatrixXd SyncProblem::SolveTranslations(const Eigen::MatrixXd& VV) const {
  Eigen::MatrixXd z = Eigen::MatrixXd::Zero(n_, VV.cols());
  z.bottomRows(n_ - 1) = Lred_factor_.solve(VV);
  return z;
}

double SyncProblem::Objective(const Eigen::MatrixXd& X) const {
  const Eigen::MatrixXd T = SolveTranslations(V_ * X);  // n×r, row i the translation of node i
  const long r = X.cols();
  double f = 0;
  Eigen::VectorXd rt(r);
  Eigen::MatrixXd rR(d_, r);
  for (const SyncEdge& e : edges_) {
    const auto Xi = X.middleRows(d_ * e.i, d_), Xj = X.middleRows(d_ * e.j, d_);
    rR.noalias() = Xj - e.R.transpose() * Xi;  // (R_j − R_i R̃)ᵀ
    rt.noalias() = T.row(e.j).transpose() - T.row(e.i).transpose() - Xi.transpose() * e.t;
    if (e.s.size()) rt.noalias() += Xj.transpose() * e.s;
    f += e.kappa * rR.squaredNorm() + e.tau * rt.squaredNorm();
  }
  return f;
}

Eigen::MatrixXd SyncProblem::QProduct(const Eigen::MatrixXd& V) const {
  const Eigen::MatrixXd z = Lred_factor_.solve(V_ * V);
  return C_ * V - V_.transpose() * z;
}

Eigen::MatrixXd SyncProblem::Project(const Eigen::MatrixXd& X, const Eigen::MatrixXd& V) const {
  Eigen::MatrixXd P = V;
  Small M;  // d×d, no heap
  for (long i = 0; i < n_; ++i) {
    const auto Xi = X.middleRows(d_ * i, d_);
    M.noalias() = V.middleRows(d_ * i, d_) * Xi.transpose();
    const Small S = 0.5 * (M + M.transpose());
    P.middleRows(d_ * i, d_).noalias() -= S * Xi;
  }
  return P;
}

Eigen::MatrixXd SyncProblem::Lambda(const Eigen::MatrixXd& X, const Eigen::MatrixXd& QX) const {
  Eigen::MatrixXd L(static_cast<long>(d_) * n_, d_);
  for (long i = 0; i < n_; ++i)
    L.middleRows(d_ * i, d_) = Sym(QX.middleRows(d_ * i, d_) * X.middleRows(d_ * i, d_).transpose());
  return L;
}

Eigen::MatrixXd SyncProblem::SProduct(const Eigen::MatrixXd& Lam, const Eigen::MatrixXd& V) const {
  Eigen::MatrixXd SV = QProduct(V);
  for (long i = 0; i < n_; ++i) SV.middleRows(d_ * i, d_) -= Lam.middleRows(d_ * i, d_) * V.middleRows(d_ * i, d_);
  return SV;
}

Eigen::MatrixXd SyncProblem::Hessian(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Lam,
                                     const Eigen::MatrixXd& V) const {
  return Project(X, 2 * SProduct(Lam, V));
}

Eigen::MatrixXd SyncProblem::Precondition(const Eigen::MatrixXd& X, const Eigen::MatrixXd& V) const {
  return precond_->Solve(X, V);
}

Eigen::MatrixXd SyncProblem::Retract(const Eigen::MatrixXd& X, const Eigen::MatrixXd& V) const {
  Eigen::MatrixXd Y = X + V;
  for (long i = 0; i < n_; ++i) {
    auto A = Y.middleRows(d_ * i, d_);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(A * A.transpose());
    const Eigen::MatrixXd inv_sqrt =
        eig.eigenvectors() * eig.eigenvalues().cwiseSqrt().cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
    A = inv_sqrt * A;
  }
  return Y;
}

CertificateTest SyncProblem::TestCertificate(const Eigen::MatrixXd& Lam, double delta) const {
  // δ goes on the rotation block only (the Schur complement is then S + δI).
  const long dn = C_.rows();
  const Eigen::SimplicialLDLT<Sparse> ldlt(CertificateMatrix(Lam, delta));
  CertificateTest out;
  if (ldlt.info() != Eigen::Success) {  // a zero pivot: S + δI is singular, so not positive
    out.min_pivot = 0;
  } else {
    const Eigen::VectorXd& D = ldlt.vectorD();
    out.min_pivot = D.minCoeff();
    out.positive = out.min_pivot > 0;
    if (out.positive) return out;
    // Directions from the (up to) five most negative pivots; the most negative Rayleigh quotient.
    std::vector<long> order(static_cast<std::size_t>(D.size()));
    for (long k = 0; k < D.size(); ++k) order[static_cast<std::size_t>(k)] = k;
    const std::size_t tries = std::min<std::size_t>(5, order.size());
    std::partial_sort(order.begin(), order.begin() + static_cast<long>(tries), order.end(),
                      [&](long a, long b) { return D(a) < D(b); });
    out.curvature = 0;
    Eigen::VectorXd start;
    for (std::size_t q = 0; q < tries && D(order[q]) < 0; ++q) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(D.size());
      e(order[q]) = 1;
      const Eigen::VectorXd y = ldlt.matrixU().solve(e);
      const Eigen::VectorXd x = ldlt.permutationPinv() * y;
      Eigen::VectorXd v = x.tail(dn);
      if (!(v.norm() > 0)) continue;
      v.normalize();
      const double c = v.dot(SProduct(Lam, v).col(0));
      if (c < out.curvature) {
        out.curvature = c;
        out.v = v;
      }
    }
    // The pivots' directions prove S + δI indefinite but may curve only slightly; Lanczos
    // (Spectra) from the best of them finds λ_min(S) and its eigenvector, the steepest escape.
    if (dn >= 3 && out.v.size() == dn) {
      struct Op {
        using Scalar = double;
        const SyncProblem* p;
        const Eigen::MatrixXd* Lam;
        Eigen::Index rows() const { return p->C_.rows(); }
        Eigen::Index cols() const { return p->C_.rows(); }
        void perform_op(const double* x, double* y) const {
          Eigen::Map<Eigen::VectorXd>(y, rows()) = p->SProduct(*Lam, Eigen::Map<const Eigen::VectorXd>(x, rows())).col(0);
        }
      } op{this, &Lam};
      Spectra::SymEigsSolver<Op> eigs(op, 1, static_cast<Eigen::Index>(std::min<long>(dn, 30)));
      eigs.init(out.v.data());
      eigs.compute(Spectra::SortRule::SmallestAlge, 1000, 1e-8, Spectra::SortRule::SmallestAlge);
      if (eigs.info() == Spectra::CompInfo::Successful && eigs.eigenvalues()(0) < out.curvature) {
        out.v = eigs.eigenvectors().col(0).normalized();
        out.curvature = out.v.dot(SProduct(Lam, out.v).col(0));
      }
    }
  }
  return out;
}

Eigen::MatrixXd SyncProblem::Round(const Eigen::MatrixXd& X) const {
  // XXᵀ's best rank-d factor: X·(the top d eigenvectors of XᵀX), since X = UΣWᵀ gives XW = UΣ.
  MRLOC_CHECK(X.cols() >= d_, "a rank-" << X.cols() << " point");
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(X.transpose() * X);
  Eigen::MatrixXd Rt = X * eig.eigenvectors().rightCols(d_).rowwise().reverse();
  long proper = 0;
  for (long i = 0; i < n_; ++i) proper += Rt.middleRows(d_ * i, d_).determinant() > 0;
  if (2 * proper < n_) Rt.col(d_ - 1) *= -1;
  for (long i = 0; i < n_; ++i) Rt.middleRows(d_ * i, d_) = NearestRotation(Rt.middleRows(d_ * i, d_));
  return Rt;
}

Eigen::MatrixXd SyncProblem::Translations(const Eigen::MatrixXd& Rt) const {
  return SolveTranslations(V_ * Rt);
}

}  // namespace mrloc
