// The cost of eq. (3)–(4) and its Riemannian gradient (Prop. 1, App. C–D), derived in cost.h:
// checked against finite differences along geodesics of (SO(3) × R³)ⁿ, for every edge type, at
// random poses, and against the §5 formulas computed independently.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/random_poses.h"

#include "common/test_util.h"
#include "estimate/graph/cost.h"

namespace mrloc {
namespace {

using test::RandMeasurement;
using test::RandPose;
using test::RandVec;

// §5, written out independently of the residuals: ½ × the table's cost.
double PaperEdgeCost(const Measurement& z, const SE3& Tu, const SE3& Tv) {
  const Mat3 RuT = Tu.rotation().matrix().transpose();
  const Vec3 d = Tv.translation() - Tu.translation();
  // d(p, q) = ‖log(pᵀq)‖ from the trace: cos θ = (tr(pᵀq) − 1)/2.
  auto dist = [](const SO3& p, const SO3& q) {
    const double c = ((p.matrix().transpose() * q.matrix()).trace() - 1) / 2;
    return std::acos(std::clamp(c, -1.0, 1.0));
  };
  const SO3 Ruv = SO3::FromMatrix(RuT * Tv.rotation().matrix());
  return std::visit(
      [&](const auto& m) -> double {
        using Z = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<Z, PoseMeasurement>) {
          return 0.5 * (std::pow(dist(m.T_ij.rotation(), Ruv), 2) +
                        (m.T_ij.translation() - RuT * d).squaredNorm());
        } else if constexpr (std::is_same_v<Z, OrientationMeasurement>) {
          return 0.5 * std::pow(dist(m.R_ij, Ruv), 2);
        } else if constexpr (std::is_same_v<Z, PositionMeasurement>) {
          return 0.5 * (m.t_ij - RuT * d).squaredNorm();
        } else if constexpr (std::is_same_v<Z, BearingMeasurement>) {
          return 0.5 * (m.tau_ij * d.norm() - RuT * d).squaredNorm();
        } else {
          return 0.5 * std::pow(m.d_ij - d.norm(), 2);
        }
      },
      z);
}

class CostOfType : public ::testing::TestWithParam<MeasurementType> {};

TEST_P(CostOfType, MatchesPaperFormula) {
  for (int trial = 0; trial < 20; ++trial) {
    const SE3 Tu = RandPose(), Tv = RandPose();
    const Measurement z = RandMeasurement(GetParam());
    const PoseGraphCost cost(2, {{0, 1, z}});
    const std::vector<SE3> x{Tu, Tv};
    EXPECT_NEAR(cost.Cost(x), PaperEdgeCost(z, Tu, Tv), 1e-9);
    // From the grounded node: R_0 = I, t_0 = 0.
    const PoseGraphCost grounded(1, {{kGroundedIndex, 0, z}});
    EXPECT_NEAR(grounded.Cost(std::vector<SE3>{Tv}), PaperEdgeCost(z, SE3(), Tv), 1e-9);
    // A known frame at either end (Sec. 8: a landmark is a grounded node with a known value).
    const SE3 K = RandPose();
    const PoseGraphCost fixed_v(1, {{0, kGroundedIndex, z, K}});
    EXPECT_NEAR(fixed_v.Cost(std::vector<SE3>{Tu}), PaperEdgeCost(z, Tu, K), 1e-9);
    const PoseGraphCost fixed_u(1, {{kGroundedIndex, 0, z, K}});
    EXPECT_NEAR(fixed_u.Cost(std::vector<SE3>{Tv}), PaperEdgeCost(z, K, Tv), 1e-9);
  }
}

TEST_P(CostOfType, GradientMatchesFiniteDifferencesAlongGeodesics) {
  for (int trial = 0; trial < 20; ++trial) {
    // Three nodes, edges 0→1, 2→0, a grounded edge and edges to and from known frames
    // (landmarks), all of this type, plus a grounded pose.
    std::vector<SE3> x{RandPose(), RandPose(), RandPose()};
    const PoseGraphCost cost(3, {{0, 1, RandMeasurement(GetParam())},
                                 {2, 0, RandMeasurement(GetParam())},
                                 {kGroundedIndex, 1, RandMeasurement(GetParam())},
                                 {kGroundedIndex, 2, PoseMeasurement{RandPose()}},
                                 {1, kGroundedIndex, RandMeasurement(GetParam()), RandPose()},
                                 {2, kGroundedIndex, RandMeasurement(GetParam()), SE3(SO3(), RandVec(3))},
                                 {kGroundedIndex, 0, RandMeasurement(GetParam()), RandPose()}});
    std::vector<Vec6> grad;
    const double f = cost.CostAndGradient(x, &grad);
    EXPECT_NEAR(f, cost.Cost(x), 1e-12);
    const double h = 1e-5;
    for (int u = 0; u < 3; ++u) {
      Vec6 numeric;
      for (int j = 0; j < 6; ++j) {
        // f along the geodesic t ↦ exp_x(t·e_j) (eq. 6), 5-point central difference at t = 0.
        auto f_at = [&](double t) {
          std::vector<SE3> y = x;
          y[u] = Retract(x[u], t * Vec6::Unit(j));
          return cost.Cost(y);
        };
        numeric[j] = (-f_at(2 * h) + 8 * f_at(h) - 8 * f_at(-h) + f_at(-2 * h)) / (12 * h);
      }
      EXPECT_LT((numeric - grad[u]).norm(), 1e-7 * std::max(1.0, grad[u].norm()))
          << "node " << u << "\n" << numeric.transpose() << "\n" << grad[u].transpose();
    }
  }
}

TEST_P(CostOfType, ResidualJacobiansMatchFiniteDifferences) {
  for (int trial = 0; trial < 10; ++trial) {
    const SE3 Tu = RandPose(), Tv = RandPose();
    const CostEdge e{0, 1, RandMeasurement(GetParam())};
    EdgeResidual r0;
    EvaluateEdge(e, Tu, Tv, true, &r0);
    const double h = 1e-6;
    for (int j = 0; j < 6; ++j) {
      EdgeResidual p, m;
      EvaluateEdge(e, Retract(Tu, h * Vec6::Unit(j)), Tv, false, &p);
      EvaluateEdge(e, Retract(Tu, -h * Vec6::Unit(j)), Tv, false, &m);
      EXPECT_LT(((p.r - m.r) / (2 * h) - r0.J_u.col(j)).head(r0.dim).norm(), 1e-6) << "u " << j;
      EvaluateEdge(e, Tu, Retract(Tv, h * Vec6::Unit(j)), false, &p);
      EvaluateEdge(e, Tu, Retract(Tv, -h * Vec6::Unit(j)), false, &m);
      EXPECT_LT(((p.r - m.r) / (2 * h) - r0.J_v.col(j)).head(r0.dim).norm(), 1e-6) << "v " << j;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Types, CostOfType, ::testing::ValuesIn(kAllMeasurementTypes),
                         [](const auto& p) { return std::string(ToString(p.param)); });

TEST(Cost, CoincidentPositionsGiveDefinedCostAndGradient) {
  const SE3 T(SO3::Exp(Vec3(0.1, 0.2, 0.3)), Vec3(1, 2, 3));
  for (MeasurementType t : {MeasurementType::kBearing, MeasurementType::kDistance}) {
    const Measurement z = t == MeasurementType::kBearing ? Measurement{BearingMeasurement{Vec3::UnitX()}}
                                                          : Measurement{DistanceMeasurement{2.0}};
    const PoseGraphCost cost(2, {{0, 1, z}});
    std::vector<Vec6> grad;
    const double f = cost.CostAndGradient(std::vector<SE3>{T, T}, &grad);
    EXPECT_TRUE(std::isfinite(f));
    EXPECT_NEAR(f, t == MeasurementType::kDistance ? 2.0 : 0.0, 1e-15);  // ½δ̂², ½‖0‖²
    for (const Vec6& g : grad) {
      EXPECT_TRUE(g.allFinite());
      EXPECT_EQ(g.norm(), 0.0);  // direction taken as 0 (cost.h)
    }
  }
}

TEST(Cost, RotationResidualIsTheGeodesicAngle) {
  const SO3 Rhat = SO3::Exp(Vec3(0.3, -0.2, 0.1));
  const SE3 Tu(SO3::Exp(Vec3(1, 0, 0)), Vec3::Zero()), Tv(SO3::Exp(Vec3(0, 1, 0)), Vec3::Zero());
  EdgeResidual r;
  EvaluateEdge({0, 1, OrientationMeasurement{Rhat}}, Tu, Tv, false, &r);
  EXPECT_NEAR(r.r.head<3>().norm(), SO3::Distance(Rhat, Tu.rotation().Inverse() * Tv.rotation()), 1e-14);
}

}  // namespace
}  // namespace mrloc
