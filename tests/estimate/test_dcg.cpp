// The distributed conjugate gradient (distributed/dcg.h, Nerurkar et al. 2009 Sec. V-B): equal to
// a direct Cholesky solve, and its per-robot operation and message counts on a complete 1-D
// measurement graph equal the step-by-step formulas behind Table I.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "common/random_poses.h"
#include "estimate/distributed/dcg.h"

namespace mrloc {
namespace {

// Rows of H (dense here) and e split among `robots`, row j to robot j mod N (the paper's
// interleaving: robot i holds rows i, i + N, ...; here in blocks of `block`).
std::vector<RobotRows> Split(const Eigen::MatrixXd& H, const Eigen::VectorXd& e, const std::vector<int>& robots, int block) {
  const int N = static_cast<int>(robots.size());
  std::vector<RobotRows> shares(robots.size());
  for (int r = 0; r < N; ++r) {
    shares[r].robot = robots[r];
    for (int j = 0; j < H.rows(); ++j)
      if ((j / block) % N == r) shares[r].rows.push_back(j);
    const long n_i = static_cast<long>(shares[r].rows.size());
    Eigen::MatrixXd rows(n_i, H.cols());
    shares[r].e.resize(n_i);
    for (long i = 0; i < n_i; ++i) {
      rows.row(i) = H.row(shares[r].rows[i]);
      shares[r].e[i] = e[shares[r].rows[i]];
    }
    shares[r].H = rows.sparseView();
  }
  return shares;
}

TEST(Dcg, EqualsACholeskySolve) {
  // A random SPD system of 4 robots × 3 poses × 6, with a damping λ.
  const int n = 72;
  const Eigen::MatrixXd A = test::RandSpd(n) * 20;
  const Eigen::VectorXd e = Eigen::VectorXd::Random(n);
  for (double lambda : {0.0, 1e-3, 10.0}) {
   for (DcgPreconditioner pre : {DcgPreconditioner::kNone, DcgPreconditioner::kBlockJacobi}) {
    Team team({3, 5, 8, 9});
    const auto shares = Split(A, e, team.robots(), 6);
    DcgOptions o;
    o.preconditioner = pre;
    const DcgResult r = DistributedConjugateGradient(shares, n, lambda, o, &team);
    const Eigen::VectorXd x = (A + lambda * Eigen::MatrixXd::Identity(n, n)).llt().solve(e);
    EXPECT_LE((r.dx - x).norm(), 1e-9 * x.norm()) << lambda;
    EXPECT_LE(r.iterations, 10 * n);
    EXPECT_LE(r.relative_residual, 1e-12);
   }
  }
}

TEST(Dcg, BlockJacobiNeedsFewerIterationsOnABadlyScaledSystem) {
  // Rows scaled over four orders of magnitude (a known prior against weak measurements).
  const int n = 60;
  Eigen::MatrixXd A = test::RandSpd(n);
  Eigen::VectorXd scale(n);
  for (int i = 0; i < n; ++i) scale[i] = std::pow(10.0, (i / 6) % 5);
  A = scale.asDiagonal() * A * scale.asDiagonal();
  const Eigen::VectorXd e = Eigen::VectorXd::Random(n);
  int iterations[2];
  for (int p = 0; p < 2; ++p) {
    Team team({1, 2});
    DcgOptions o;
    o.tolerance = 1e-6;
    o.preconditioner = p == 0 ? DcgPreconditioner::kNone : DcgPreconditioner::kBlockJacobi;
    const DcgResult r = DistributedConjugateGradient(Split(A, e, team.robots(), 6), n, 0, o, &team);
    iterations[p] = r.iterations;
    if (p == 1) {
      EXPECT_LE((A * r.dx - e).norm(), 1e-6 * e.norm() * 1.0001);
    }
  }
  // Plain CG does not reach the tolerance within 10n; block Jacobi removes the scaling.
  EXPECT_EQ(iterations[0], 10 * n);
  EXPECT_LT(iterations[1], 2 * n);
}

TEST(Dcg, StopsAfterMaxIterationsAndIsTheCgIterate) {
  // With max_iterations = m the result is the m-th CG iterate: it minimizes the quadratic over
  // the Krylov space K_m(H, e), so it beats the (m−1)-th and is beaten by the solution.
  const int n = 30;
  const Eigen::MatrixXd A = test::RandSpd(n) * 5;
  const Eigen::VectorXd e = Eigen::VectorXd::Random(n);
  auto q = [&](const Eigen::VectorXd& x) { return 0.5 * x.dot(A * x) - e.dot(x); };
  double previous = 0;
  for (int m = 1; m <= 6; ++m) {
    Team team({1, 2, 3});
    DcgOptions o;
    o.max_iterations = m;
    o.tolerance = 0;
    const DcgResult r = DistributedConjugateGradient(Split(A, e, team.robots(), 1), n, 0, o, &team);
    EXPECT_EQ(r.iterations, m);
    // Against the Krylov-space minimizer computed directly.
    Eigen::MatrixXd V(n, m);
    V.col(0) = e;
    for (int j = 1; j < m; ++j) V.col(j) = A * V.col(j - 1);
    const Eigen::MatrixXd Q = V.householderQr().householderQ() * Eigen::MatrixXd::Identity(n, m);
    const Eigen::VectorXd y = (Q.transpose() * A * Q).llt().solve(Q.transpose() * e);
    EXPECT_LE((r.dx - Q * y).norm(), 1e-8 * (Q * y).norm()) << m;
    EXPECT_LT(q(r.dx), previous);
    previous = q(r.dx);
  }
}

// The 1-D complete measurement graph of Sec. V-B: N robots over K steps, each measuring every
// other at every step; H is block tridiagonal in time (motion) with dense N×N blocks per step
// (relative measurements). Variable (k, i) is row kN + i, held by robot i.
Eigen::MatrixXd CompleteGraphH(int N, int K) {
  const int n = N * K;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < K; ++k) {
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j < N; ++j) {
        if (i == j) continue;  // z_ij: (x_i − x_j)² terms
        H(k * N + i, k * N + i) += 1;
        H(k * N + j, k * N + j) += 1;
        H(k * N + i, k * N + j) -= 1;
        H(k * N + j, k * N + i) -= 1;
      }
      H(k * N + i, k * N + i) += 0.5;
      if (k + 1 < K) {  // motion (x_{k+1} − x_k)²
        H(k * N + i, k * N + i) += 1, H((k + 1) * N + i, (k + 1) * N + i) += 1;
        H(k * N + i, (k + 1) * N + i) -= 1, H((k + 1) * N + i, k * N + i) -= 1;
      }
    }
  }
  return H;
}

TEST(Dcg, CountsMatchTableIOnACompleteGraph) {
  for (const auto& [N, K] : {std::pair{3, 4}, std::pair{5, 3}, std::pair{8, 6}}) {
    const int n = N * K;
    const Eigen::MatrixXd H = CompleteGraphH(N, K);
    const Eigen::VectorXd e = Eigen::VectorXd::Random(n);
    std::vector<int> robots;
    for (int i = 1; i <= N; ++i) robots.push_back(10 * i);
    Team team(robots);
    const auto shares = Split(H, e, robots, 1);
    const int iterations = 3;
    DcgOptions o;
    o.max_iterations = iterations;
    o.tolerance = 0;
    DistributedConjugateGradient(shares, n, 0.0, o, &team);
    const auto ops = team.TakeOperations();
    const auto sent = team.TakeSent();
    for (int r = 0; r < N; ++r) {
      const long n_i = K;
      // Table I: a row of robot i holds N entries of its step and 1 or 2 of its motion.
      const long nnz = static_cast<long>(K) * N + 2L * (K - 1);
      ASSERT_EQ(shares[r].H.nonZeros(), nnz);
      long children = 0;  // partial sums received per reduction in the binary tree
      for (int s = 1; s < N; s *= 2)
        if (r % (2 * s) == 0 && r + s < N) ++children;
      const long reductions = 1 + 3L * iterations;  // ‖e‖², then steps 2, 4a, 4b per iteration
      const long expected = 2 * n_i + iterations * (4 * nnz + 13 * n_i + 2L * n) + reductions * children +
                            (r == 0 ? 2L * iterations : 0);
      EXPECT_EQ(ops.at(robots[r]), expected) << "N " << N << " K " << K << " robot " << r;
      const CommStats& c = sent.at(robots[r]);
      if (r == 0) {
        EXPECT_EQ(c.messages, 3L * iterations);
        EXPECT_EQ(c.numbers, iterations * (2 + n_i + 1));
      } else {
        EXPECT_EQ(c.messages, 1 + 4L * iterations);
        EXPECT_EQ(c.numbers, 1 + iterations * (3 + n_i));
      }
    }
  }
}

TEST(Dcg, OperationsPerRobotGrowAsKNAndNumbersAsK) {
  // Table I, distributed columns: per robot and iteration O(KN) operations and O(K) numbers.
  auto per_iteration = [](int N, int K) {
    Team team([&] {
      std::vector<int> r;
      for (int i = 1; i <= N; ++i) r.push_back(i);
      return r;
    }());
    const Eigen::MatrixXd H = CompleteGraphH(N, K);
    DcgOptions o;
    o.max_iterations = 1;
    o.tolerance = 0;
    DistributedConjugateGradient(Split(H, Eigen::VectorXd::Ones(N * K), team.robots(), 1), N * K, 0, o, &team);
    return std::pair{static_cast<double>(team.TakeOperations().at(2)), static_cast<double>(team.TakeSent().at(2).numbers)};
  };
  const auto [ops1, num1] = per_iteration(32, 5);
  const auto [ops2, num2] = per_iteration(64, 5);   // N doubled
  const auto [ops3, num3] = per_iteration(32, 10);  // K doubled
  EXPECT_NEAR(ops2 / ops1, 2.0, 0.15);
  EXPECT_NEAR(ops3 / ops1, 2.0, 0.15);
  EXPECT_EQ(num2, num1);       // independent of N
  EXPECT_EQ(num3 - num1, 5);   // K more numbers: its entries of s_m
}

}  // namespace
}  // namespace mrloc
