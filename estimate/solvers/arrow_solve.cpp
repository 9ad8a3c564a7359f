#include "estimate/solvers/arrow_solve.h"

#include <array>

#include "estimate/common/check.h"

namespace mrloc {

namespace {

// A = L D Lᵀ of a 6×6 matrix, L unit lower triangular, with D's reciprocals. Square-root free,
// and the solves multiply: the dependent square roots and divisions of a Cholesky cost more than
// the rest of its arithmetic at this size, and Eigen's LLT<Mat6> goes through its blocked
// triangular solvers.
struct Ldlt6 {
  // Left uninitialized (SolveArrow keeps ten on its stack): Compute writes the strict lower
  // triangle, d and inv_d, and nothing reads L's diagonal or upper triangle (unit diagonal).
  Mat6 L;
  Vec6 d, inv_d;
  // Factors the lower triangle of A; false if A is not positive definite (some d_j ≤ 0).
  bool Compute(const Mat6& A) {
    for (int j = 0; j < 6; ++j) {
      double v[6];  // L_jk d_k
      double dj = A(j, j);
      for (int k = 0; k < j; ++k) {
        v[k] = L(j, k) * d[k];
        dj -= L(j, k) * v[k];
      }
      if (!(dj > 0)) return false;
      d[j] = dj;
      inv_d[j] = 1 / dj;
      for (int i = j + 1; i < 6; ++i) {
        double x = A(i, j);
        for (int k = 0; k < j; ++k) x -= L(i, k) * v[k];
        L(i, j) = x * inv_d[j];
      }
    }
    return true;
  }
  // b ← L⁻¹b.
  void ForwardSolve(Vec6* b) const {
    for (int i = 1; i < 6; ++i)
      for (int k = 0; k < i; ++k) (*b)[i] -= L(i, k) * (*b)[k];
  }
  // Z ← Z L⁻ᵀ, column by column (contiguous vector operations).
  void SolveRight(Mat6* Z) const {
    for (int i = 1; i < 6; ++i)
      for (int k = 0; k < i; ++k) Z->col(i) -= L(i, k) * Z->col(k);
  }
  // b ← L⁻ᵀD⁻¹b.
  void BackSolve(Vec6* b) const {
    b->array() *= inv_d.array();
    for (int i = 4; i >= 0; --i)
      for (int k = i + 1; k < 6; ++k) (*b)[i] -= L(k, i) * (*b)[k];
  }
};

}  // namespace

bool SolveArrow(const Eigen::MatrixXd& H, const Eigen::VectorXd& diag_add, const Eigen::VectorXd& g,
                Eigen::VectorXd* delta) {
  const int n = static_cast<int>(g.size() / 6);
  MRLOC_CHECK(n >= 1 && n <= kArrowMaxNodes && g.size() == 6 * n && H.rows() == g.size() && diag_add.size() == g.size(),
              "arrow of " << g.size() << " unknowns");
  auto damped = [&](int j) {
    Mat6 A = H.block<6, 6>(6 * j, 6 * j);
    A.diagonal() += diag_add.segment<6>(6 * j);
    return A;
  };
  std::array<Ldlt6, kArrowMaxNodes> L;
  std::array<Mat6, kArrowMaxNodes> Z;
  std::array<Vec6, kArrowMaxNodes> c;
  Mat6 S = damped(0);
  Vec6 b = -g.head<6>();
  for (int j = 1; j < n; ++j) {
    const auto J = static_cast<std::size_t>(j);
    if (!L[J].Compute(damped(j))) return false;
    Z[J] = H.block<6, 6>(6 * j, 0).transpose();
    L[J].SolveRight(&Z[J]);
    c[J] = g.segment<6>(6 * j);
    L[J].ForwardSolve(&c[J]);
    const Mat6 ZD = Z[J] * L[J].inv_d.asDiagonal();
    S.noalias() -= ZD * Z[J].transpose();
    b.noalias() += ZD * c[J];
  }
  Ldlt6 L0;
  if (!L0.Compute(S)) return false;
  Vec6 d0 = b;
  L0.ForwardSolve(&d0);
  L0.BackSolve(&d0);
  delta->resize(6 * n);
  delta->head<6>() = d0;
  for (int j = 1; j < n; ++j) {
    const auto J = static_cast<std::size_t>(j);
    Vec6 r = -(c[J] + Z[J].transpose() * d0);
    L[J].BackSolve(&r);
    delta->segment<6>(6 * j) = r;
  }
  return true;
}

}  // namespace mrloc
