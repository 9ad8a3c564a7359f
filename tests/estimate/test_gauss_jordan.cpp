// The distributed Gauss–Jordan elimination of Alg. 2 (distributed/gauss_jordan.h, Nerurkar et al.
// 2009 Sec. V-C): [A B c] reduces to A⁻¹[B c], and on the complete 1-D graph each pivot costs
// Alg. 2's N + 2 operations to divide, N + 1 numbers to broadcast and 2(N + 1) per update.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "common/random_poses.h"
#include "estimate/distributed/gauss_jordan.h"

namespace mrloc {
namespace {

TEST(GaussJordan, ReducesToAInverseTimesBc) {
  // 3 robots with 6 rows each (one pose), B block diagonal (motion to the next step).
  const int m = 18;
  const Eigen::MatrixXd A = test::RandSpd(m) * 10;
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(m, m);
  for (int r = 0; r < 3; ++r) B.block(6 * r, 6 * r, 6, 6) = Eigen::MatrixXd::Random(6, 6);
  const Eigen::VectorXd c = Eigen::VectorXd::Random(m);
  Eigen::MatrixXd M(m, 2 * m + 1);
  M << A, B, c;
  std::vector<int> owner(m);
  for (int p = 0; p < m; ++p) owner[p] = 1 + p / 6;
  Team team({1, 2, 3});
  const Eigen::MatrixXd X = DistributedGaussJordan(M, owner, &team);
  Eigen::MatrixXd Bc(m, m + 1);
  Bc << B, c;
  const Eigen::MatrixXd direct = A.llt().solve(Bc);
  EXPECT_LE((X - direct).norm(), 1e-10 * direct.norm());
}

TEST(GaussJordan, CountsMatchAlgorithm2) {
  for (int N : {2, 3, 5, 9}) {
    // A dense SPD (every robot measures every other), B_trunc diagonal, c; one row per robot.
    Eigen::MatrixXd A = test::RandSpd(N) + Eigen::MatrixXd::Ones(N, N);
    Eigen::MatrixXd M(N, 2 * N + 1);
    M << A, Eigen::MatrixXd(Eigen::VectorXd::Random(N).cwiseAbs().array() + 0.5).asDiagonal().toDenseMatrix(),
        Eigen::VectorXd::Random(N);
    std::vector<int> owner;
    for (int i = 1; i <= N; ++i) owner.push_back(i);
    Team team(owner);
    DistributedGaussJordan(M, owner, &team);
    const auto ops = team.TakeOperations();
    const auto sent = team.TakeSent();
    for (int i = 1; i <= N; ++i) {
      // Its own pivot: divide N + 2; every other pivot: update its row, 2(N + 1).
      EXPECT_EQ(ops.at(i), (N + 2) + (N - 1) * 2L * (N + 1)) << "N " << N << " robot " << i;
      EXPECT_EQ(sent.at(i).messages, 1);
      EXPECT_EQ(sent.at(i).numbers, N + 1);
    }
  }
}

TEST(GaussJordan, ANonPositivePivotIsABug) {
  Eigen::MatrixXd M(2, 3);
  M << 0, 1, 1, 1, 0, 1;
  Team team({1, 2});
  EXPECT_THROW(DistributedGaussJordan(M, {1, 2}, &team), std::exception);
}

}  // namespace
}  // namespace mrloc
