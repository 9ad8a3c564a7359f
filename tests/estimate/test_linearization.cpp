// The linearization unit (graph/linearization.h): g = Jᵀr is the gradient of the cost along the
// retraction, H = JᵀJ is assembled from the same Jacobians as finite differences of the stacked
// residuals give, and the exact Hessian equals second differences of the cost; on a graph with
// edges of every type and a known-frame end on either side.
#include <gtest/gtest.h>

#include <random>

#include "estimate/graph/linearization.h"

namespace mrloc {
namespace {

SE3 RandPose(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  return SE3(SO3::Exp(Vec3(n(rng), n(rng), n(rng))), Vec3(2 * n(rng), 2 * n(rng), n(rng)));
}

struct Problem {
  PoseGraphCost cost;
  std::vector<SE3> x;
};

Problem MakeProblem() {
  std::mt19937_64 rng(11);
  std::vector<SE3> x{RandPose(rng), RandPose(rng), RandPose(rng)};
  const SE3 a = RandPose(rng), b = RandPose(rng);
  std::vector<CostEdge> e{
      {kGroundedIndex, 0, PoseMeasurement{a}},
      {0, 1, PoseMeasurement{b}},
      {1, 2, OrientationMeasurement{a.rotation()}},
      {2, 0, PositionMeasurement{Vec3(0.5, -1, 2)}},
      {0, 2, BearingMeasurement{Vec3(1, 2, -0.5).normalized()}},
      {1, 0, DistanceMeasurement{1.7}},
      {2, kGroundedIndex, BearingMeasurement{Vec3(0, 1, 1).normalized()}, SE3(SO3(), Vec3(1, 2, 3))},
      {1, kGroundedIndex, DistanceMeasurement{2.5}, SE3(SO3(), Vec3(-1, 0, 2))},
  };
  return {PoseGraphCost(3, std::move(e)), x};
}

// The symmetric matrix of which `lower` holds the lower triangle.
Eigen::MatrixXd Full(const Eigen::SparseMatrix<double>& lower) {
  const Eigen::MatrixXd L = Eigen::MatrixXd(lower);
  Eigen::MatrixXd F = L + L.transpose();
  F.diagonal() = L.diagonal();
  return F;
}

std::vector<SE3> Moved(const std::vector<SE3>& x, const Eigen::VectorXd& d) {
  std::vector<SE3> y(x.size());
  for (std::size_t u = 0; u < x.size(); ++u) y[u] = Retract(x[u], d.segment<6>(6 * static_cast<long>(u)));
  return y;
}

// All residuals stacked, in edge order.
Eigen::VectorXd Residuals(const PoseGraphCost& c, const std::vector<SE3>& x) {
  std::vector<double> r;
  EdgeResidual res;
  for (const CostEdge& e : c.edges()) {
    EvaluateEdge(e, ValueU(e, x), ValueV(e, x), false, &res);
    for (int i = 0; i < res.dim; ++i) r.push_back(res.r[i]);
  }
  return Eigen::Map<Eigen::VectorXd>(r.data(), static_cast<long>(r.size()));
}

TEST(Linearization, GradientAndGaussNewtonMatchFiniteDifferences) {
  const Problem p = MakeProblem();
  NormalEquations ne(p.cost);
  const double f = ne.Build(p.x);
  EXPECT_NEAR(f, p.cost.Cost(p.x), 1e-12 * f);
  const long n = 18;
  const double h = 1e-6;
  const Eigen::VectorXd r0 = Residuals(p.cost, p.x);
  Eigen::MatrixXd J(r0.size(), n);
  for (long i = 0; i < n; ++i) {
    Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
    d[i] = h;
    const double fp = p.cost.Cost(Moved(p.x, d)), fm = p.cost.Cost(Moved(p.x, -d));
    EXPECT_NEAR(ne.g()[i], (fp - fm) / (2 * h), 1e-6 * (1 + std::abs(ne.g()[i]))) << "g[" << i << "]";
    J.col(i) = (Residuals(p.cost, Moved(p.x, d)) - Residuals(p.cost, Moved(p.x, -d))) / (2 * h);
  }
  const Eigen::MatrixXd H = Full(ne.H());
  const Eigen::MatrixXd H_fd = J.transpose() * J;
  EXPECT_LT((H - H_fd).norm(), 1e-6 * H_fd.norm()) << H - H_fd;
}

TEST(Linearization, ExactHessianMatchesSecondDifferences) {
  const Problem p = MakeProblem();
  NormalEquations ne(p.cost);
  ne.Build(p.x, /*exact=*/true);
  const Eigen::MatrixXd H = Full(ne.H());
  const long n = 18;
  const double h = 1e-4;
  Eigen::MatrixXd H_fd(n, n);
  for (long i = 0; i < n; ++i) {
    for (long j = 0; j < n; ++j) {
      Eigen::VectorXd di = Eigen::VectorXd::Zero(n), dj = Eigen::VectorXd::Zero(n);
      di[i] = h;
      dj[j] = h;
      H_fd(i, j) = (p.cost.Cost(Moved(p.x, di + dj)) - p.cost.Cost(Moved(p.x, di - dj)) -
                    p.cost.Cost(Moved(p.x, dj - di)) + p.cost.Cost(Moved(p.x, -di - dj))) /
                   (4 * h * h);
    }
  }
  // The pullback f∘Retract is not f∘(retract per node) composed twice: compare symmetric parts.
  const Eigen::MatrixXd S = 0.5 * (H_fd + H_fd.transpose());
  EXPECT_LT((H - S).norm(), 1e-4 * S.norm()) << (H - S);
  // And it differs from Gauss–Newton on this large-residual graph (the test can fail).
  NormalEquations gn(p.cost);
  gn.Build(p.x);
  EXPECT_GT((Full(gn.H()) - S).norm(), 1e-2 * S.norm());
}

}  // namespace
}  // namespace mrloc
