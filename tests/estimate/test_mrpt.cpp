// The `mrpt` estimator (estimate/estimators/mrpt.h): the information slot order of MRPT's edges,
// MRPT reaching rpgo's cost and estimates on pose graphs (unit and weighted), the difference from
// epgo's cost, exact recovery of noise-free runs, and the refusal of other measurement types.
#include <gtest/gtest.h>

#include "common/random_poses.h"

#include "datasets/sim/simulator.h"
#include "estimate/common/error.h"
#include "estimate/estimators/epgo.h"
#include "estimate/estimators/mrpt.h"
#include "estimate/estimators/rpgo.h"
#include "estimate/graph/graph.h"
#include "estimate/graph/variant.h"

namespace mrloc {
namespace {

using test::RandPose;

TEST(Mrpt, InformationIsInTheOrderXYZThenRotationXYZ) {
  // Two pose priors on one node: A rotates 0.1 rad about x, with information 100 on slot 3;
  // B is the identity with unit information. With slots (x, y, z, rx, ry, rz) the optimum turns
  // 0.1·100/101 about x; with yaw-pitch-roll slots it would turn 0.1·1/2 (slot 3 = yaw = z).
  MeasurementGraph g;
  g.AddNode(kGroundedNode);
  g.AddNode({1, 0});
  const SE3 A(SO3::Exp(Vec3(0.1, 0, 0)), Vec3::Zero());
  Mat6 cov_a = Mat6::Identity();
  cov_a(3, 3) = 0.01;  // information 100 on rx
  g.AddEdge({kGroundedNode, {1, 0}, PoseMeasurement{A}, EdgeKind::kPrior, 0, Vec3::Zero(), Covariance(cov_a)});
  g.AddEdge({kGroundedNode, {1, 0}, PoseMeasurement{SE3::Identity()}, EdgeKind::kPrior, 0, Vec3::Zero(),
             Covariance(Mat6::Identity())});
  std::vector<SE3> x{SE3::Identity(), SE3(SO3::Exp(Vec3(0.02, -0.01, 0.03)), Vec3(0.1, 0, 0))};
  MrptOptions o;
  o.weighting = Weighting::kCovariance;
  SolveGraphWithMrpt(g, &x, o);
  const Vec3 w = x[1].rotation().Log();
  // MRPT stops within about 1e-5 of the optimum (its approximate SE(3) Jacobians).
  EXPECT_NEAR(w.x(), 0.1 * 100 / 101, 1e-4);
  EXPECT_NEAR(w.y(), 0, 1e-4);
  EXPECT_NEAR(w.z(), 0, 1e-4);
}

MeasurementSet PoseSet(double sigma, std::uint64_t seed) {
  SimOptions o;
  o.robots = 3;
  o.steps = 12;
  o.odom_rot_sigma = o.meas_rot_sigma = o.odom_trans_sigma = o.meas_trans_sigma = sigma;
  return Simulate(o, seed);
}

TEST(Mrpt, ReachesRpgosCostAndEstimatesOnPoseGraphs) {
  // MRPT's error [R̂ᵀ r_t; r_R] has the norm of rpgo's residual (mrpt.h): the same minimizer,
  // unit and weighted; epgo's quaternion cost has another.
  const MeasurementSet set = PoseSet(0.05, 4);
  for (Weighting w : {Weighting::kUnit, Weighting::kCovariance}) {
    RpgoOptions ro;
    ro.weighting = w;
    MrptOptions mo;
    mo.weighting = w;
    Rpgo rpgo(ro);
    Mrpt mrpt(mo);
    Epgo epgo;
    const RunResult a = RunEstimator(rpgo, set), b = RunEstimator(mrpt, set), c = RunEstimator(epgo, set);
    double max_ab = 0, max_ac = 0;
    for (const auto& [id, T] : a.estimates) {
      max_ab = std::max(max_ab, (T.Inverse() * b.estimates.at(id)).Log().norm());
      max_ac = std::max(max_ac, (T.Inverse() * c.estimates.at(id)).Log().norm());
    }
    EXPECT_LT(max_ab, 1e-4) << static_cast<int>(w);
    if (w == Weighting::kUnit) {
      EXPECT_GT(max_ac, 1e-3);  // a different cost, a different estimate
    }
    // The final costs of the last solve, on rpgo's cost.
    EXPECT_NEAR(b.steps.back().solves[0].final_cost, a.steps.back().solves[0].final_cost,
                1e-6 * std::max(1.0, a.steps.back().solves[0].final_cost));
  }
}

TEST(Mrpt, RecoversNoiseFreeRunsExactly) {
  const MeasurementSet set = PoseSet(0, 2);
  Mrpt mrpt;
  const RunResult r = RunEstimator(mrpt, set);
  for (const auto& [id, T] : r.estimates) EXPECT_LT((set.truth->at(id).Inverse() * T).Log().norm(), 1e-8);
}

TEST(Mrpt, RefusesOtherMeasurementTypes) {
  const MeasurementSet set = ApplyVariant(PoseSet(0.01, 3), "bearing");
  Mrpt mrpt;
  try {
    RunEstimator(mrpt, set);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("mrpt takes pose measurements only"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bearing"), std::string::npos) << e.what();
  }
  MrptOptions bad;
  bad.max_iterations = 0;
  EXPECT_THROW(Mrpt{bad}, UsageError);
}

}  // namespace
}  // namespace mrloc
