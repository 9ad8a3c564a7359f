// The linearization unit (graph/linearization.h): g = Jᵀr is the gradient of the cost along the
// retraction, H = JᵀJ is assembled from the same Jacobians as finite differences of the stacked
// residuals give, and the exact Hessian equals second differences of the cost; on a graph with
// edges of every type and a known-frame end on either side. The second-order terms bring JᵀJ to
// the exact Hessian: exactly for position residuals, to O(‖r_R‖²) for rotation residuals.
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

// One edge's 12×12 Hessian [uu, uv; vu, vv]: JᵀJ, plus AddSecondOrderTerms with `second_order`,
// or ExactEdgeHessian with `exact`. A fixed end's rows and columns are zero.
Eigen::Matrix<double, 12, 12> EdgeHessian(const CostEdge& e, const SE3& x_u, const SE3& x_v, bool second_order,
                                          bool exact = false) {
  Mat66 Huu, Hvv, Hvu;
  if (exact) {
    ExactEdgeHessian(e, x_u, x_v, &Huu, &Hvv, &Hvu);
  } else {
    EdgeResidual res;
    EvaluateEdge(e, x_u, x_v, true, &res);
    res.r.tail(6 - res.dim).setZero();
    Huu = res.J_u.transpose() * res.J_u;
    Hvv = res.J_v.transpose() * res.J_v;
    Hvu = res.J_v.transpose() * res.J_u;
    if (second_order) AddSecondOrderTerms(e, x_u, x_v, res, &Huu, &Hvv, &Hvu);
  }
  Eigen::Matrix<double, 12, 12> H;
  H << Huu, Hvu.transpose(), Hvu, Hvv;
  if (e.u == kGroundedIndex) H.topRows<6>().setZero(), H.leftCols<6>().setZero();
  if (e.v == kGroundedIndex) H.bottomRows<6>().setZero(), H.rightCols<6>().setZero();
  return H;
}

// Position, distance and the paper's bearing residuals: JᵀJ + Σ r∇²r is the exact Hessian, at
// the large residuals of random poses, with either end fixed or both free.
TEST(Linearization, SecondOrderTermsGiveTheExactHessianOfPositionResiduals) {
  const Problem p = MakeProblem();
  int checked = 0;
  for (const CostEdge& e : p.cost.edges()) {
    if (std::holds_alternative<PoseMeasurement>(e.z) || std::holds_alternative<OrientationMeasurement>(e.z)) continue;
    const SE3& x_u = ValueU(e, p.x);
    const SE3& x_v = ValueV(e, p.x);
    const auto exact = EdgeHessian(e, x_u, x_v, false, true);
    EXPECT_LT((EdgeHessian(e, x_u, x_v, true) - exact).norm(), 1e-7 * exact.norm()) << "edge " << e.u << "-" << e.v;
    // Gauss–Newton alone is far from it here (the test can fail).
    EXPECT_GT((EdgeHessian(e, x_u, x_v, false) - exact).norm(), 1e-3 * exact.norm());
    ++checked;
  }
  EXPECT_EQ(checked, 5);
}

// Pose and orientation residuals: the error left is O(‖r_R‖²), Gauss–Newton's O(‖r_R‖ + ‖r_t‖).
// Measurements s away from the truth, s = 0.1 and 0.01: the second-order error falls ~100×.
TEST(Linearization, SecondOrderTermsLeaveAnErrorQuadraticInTheRotationResidual) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 3; ++trial) {
    const SE3 x_u = RandPose(rng), x_v = RandPose(rng);
    const Vec6 dir = (Vec6() << 1, -2, 0.5, 0.7, -0.3, 1.1).finished().normalized();
    for (const bool pose : {true, false}) {
      double err[2], gn_err[2];
      for (int i = 0; i < 2; ++i) {
        const double s = i == 0 ? 0.1 : 0.01;
        const SE3 T_uv = Retract(x_u.Inverse() * x_v, s * dir);
        CostEdge e = pose ? CostEdge{0, 1, PoseMeasurement{T_uv}} : CostEdge{0, 1, OrientationMeasurement{T_uv.rotation()}};
        const auto exact = EdgeHessian(e, x_u, x_v, false, true);
        err[i] = (EdgeHessian(e, x_u, x_v, true) - exact).norm();
        gn_err[i] = (EdgeHessian(e, x_u, x_v, false) - exact).norm();
      }
      EXPECT_LT(err[1], 0.02 * err[0]) << (pose ? "pose" : "orientation") << " trial " << trial;
      EXPECT_GT(gn_err[1], 0.05 * gn_err[0]);  // linear in s
      EXPECT_LT(err[0], 0.1 * gn_err[0]);
    }
  }
}

}  // namespace
}  // namespace mrloc
