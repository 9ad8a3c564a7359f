// The arrow solve (solvers/arrow_solve.h): on random star-shaped systems of 1–10 nodes it equals a
// dense Cholesky solve of the whole damped matrix, it reports an indefinite matrix as the
// Cholesky does, and IsStar tells stars from other graphs.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <random>

#include "estimate/graph/cost.h"
#include "estimate/solvers/arrow_solve.h"

namespace mrloc {
namespace {

// A random symmetric arrow of n nodes: node blocks M Mᵀ + I, node-0 couplings of scale `c`.
Eigen::MatrixXd RandomArrow(int n, double c, std::mt19937_64& rng) {
  std::normal_distribution<double> N(0, 1);
  auto rand6 = [&] {
    Mat6 M;
    for (int i = 0; i < 36; ++i) M(i) = N(rng);
    return M;
  };
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(6 * n, 6 * n);
  for (int j = 0; j < n; ++j) {
    const Mat6 M = rand6();
    H.block<6, 6>(6 * j, 6 * j) = M * M.transpose() + (j == 0 ? 6.0 * n * c * c : 1.0) * Mat6::Identity();
  }
  for (int j = 1; j < n; ++j) {
    const Mat6 B = c * rand6();
    H.block<6, 6>(6 * j, 0) = B;
    H.block<6, 6>(0, 6 * j) = B.transpose();
  }
  return H;
}

TEST(ArrowSolve, EqualsADenseCholeskyOfTheDampedMatrix) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> N(0, 1);
  for (int n = 1; n <= kArrowMaxNodes; ++n) {
    const Eigen::MatrixXd H = RandomArrow(n, 0.7, rng);
    Eigen::VectorXd g(6 * n), add(6 * n);
    for (int i = 0; i < 6 * n; ++i) g[i] = N(rng), add[i] = 1e-3 * std::abs(N(rng));
    Eigen::MatrixXd lower = H.triangularView<Eigen::Lower>();  // all SolveArrow may read
    for (int a = 1; a < n; ++a)
      for (int b = 1; b < a; ++b) lower.block<6, 6>(6 * a, 6 * b).setConstant(1e9);  // never read
    Eigen::VectorXd delta;
    ASSERT_TRUE(SolveArrow(lower, add, g, &delta)) << n;
    Eigen::MatrixXd A = H;
    A.diagonal() += add;
    const Eigen::VectorXd expected = A.llt().solve(-g);
    EXPECT_LT((delta - expected).norm(), 1e-11 * expected.norm()) << n;
    EXPECT_LT((A * delta + g).norm(), 1e-10 * g.norm()) << n;
  }
}

TEST(ArrowSolve, ReportsAMatrixThatIsNotPositiveDefinite) {
  std::mt19937_64 rng(4);
  for (const int n : {1, 3}) {
    for (const int where : {0, n - 1}) {  // node 0 (its Schur complement fails), or a leaf (n = 3)
      Eigen::MatrixXd H = RandomArrow(n, 0.7, rng);
      Eigen::VectorXd g = Eigen::VectorXd::Ones(6 * n), add = Eigen::VectorXd::Zero(6 * n), delta;
      if (where == 0) {
        H(0, 0) -= H.block<6, 6>(0, 0).llt().matrixL().toDenseMatrix().col(0).squaredNorm() + 1e3;
      } else {
        H(6 * where, 6 * where) = -1;
      }
      Eigen::MatrixXd lower = H.triangularView<Eigen::Lower>();
      EXPECT_EQ(H.llt().info(), Eigen::NumericalIssue);
      EXPECT_FALSE(SolveArrow(lower, add, g, &delta)) << n << " " << where;
    }
  }
}

TEST(ArrowSolve, IsStarTellsStarsFromOtherGraphs) {
  auto edge = [](int u, int v) { return CostEdge{u, v, PoseMeasurement{}}; };
  EXPECT_TRUE(IsStar(std::vector<CostEdge>{edge(kGroundedIndex, 0), edge(kGroundedIndex, 2), edge(0, 1), edge(2, 0),
                                           edge(1, kGroundedIndex)}));
  EXPECT_FALSE(IsStar(std::vector<CostEdge>{edge(0, 1), edge(1, 2)}));
  EXPECT_TRUE(IsStar(std::vector<CostEdge>{}));
}

}  // namespace
}  // namespace mrloc
