// The centralized EKF of the distributed MAP paper (estimators/ekf.h): a two-step example
// computed by hand (numerical Jacobians, the textbook stacked update), equality with iekf when a
// step has one row, and the covariance requirement.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "common/random_poses.h"

#include "datasets/sim/simulator.h"
#include "estimate/common/error.h"
#include "estimate/estimators/ekf.h"
#include "estimate/estimators/iekf.h"

namespace mrloc {
namespace {

using test::RandPose;
using test::RandSpd;
using test::RandVec;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;

// The filter's error state and injection (joint_filter.h): t + δt, q ⊗ [1; ½δθ] normalized.
SE3 Inject(const SE3& T, const Vec6& d) {
  const Eigen::Quaterniond q = T.rotation().ToQuaternion() * Eigen::Quaterniond(1, 0.5 * d[3], 0.5 * d[4], 0.5 * d[5]);
  return SE3(SO3::FromQuaternion(q.normalized()), T.translation() + d.head<3>());
}
// The error of T relative to T̂ in those coordinates, to first order: [t − t̂; Log(R̂ᵀR)].
Vec6 ErrorOf(const SE3& T, const SE3& T_hat) {
  Vec6 e;
  e << T.translation() - T_hat.translation(), T.rotation().Minus(T_hat.rotation());
  return e;
}
Mat6 A(const SE3& T) {  // e = A ξ
  Mat6 a = Mat6::Identity();
  a.topLeftCorner<3, 3>() = T.rotation().matrix();
  return a;
}

// A textbook EKF over (T1, T2) with numerical Jacobians.
struct HandEkf {
  SE3 T1, T2;
  Mat12 P;

  void Predict(const SE3& U1, const Mat6& Q1, const SE3& U2, const Mat6& Q2) {
    const SE3 n1 = T1 * U1, n2 = T2 * U2;
    auto f = [&](const Vec12& e, const Vec12& nu) {
      Vec12 out;
      out << ErrorOf(Inject(T1, e.head<6>()) * U1 * SE3::Exp(nu.head<6>()), n1),
          ErrorOf(Inject(T2, e.tail<6>()) * U2 * SE3::Exp(nu.tail<6>()), n2);
      return out;
    };
    Mat12 F, G;
    const double h = 1e-6;
    for (int j = 0; j < 12; ++j) {
      Vec12 d = Vec12::Zero();
      d[j] = h;
      F.col(j) = (f(d, Vec12::Zero()) - f(-d, Vec12::Zero())) / (2 * h);
      G.col(j) = (f(Vec12::Zero(), d) - f(Vec12::Zero(), -d)) / (2 * h);
    }
    Mat12 Q = Mat12::Zero();
    Q.topLeftCorner<6, 6>() = Q1;
    Q.bottomRightCorner<6, 6>() = Q2;
    P = F * P * F.transpose() + G * Q * G.transpose();
    T1 = n1;
    T2 = n2;
  }
  // z = h(x) + n, n ~ N(0, R), all rows at once.
  void Update(const std::function<Eigen::VectorXd(const SE3&, const SE3&)>& h, const Eigen::VectorXd& z,
              const Eigen::MatrixXd& R) {
    const long m = z.size();
    Eigen::MatrixXd H(m, 12);
    const double eps = 1e-6;
    for (int j = 0; j < 12; ++j) {
      Vec12 d = Vec12::Zero();
      d[j] = eps;
      H.col(j) = (h(Inject(T1, d.head<6>()), Inject(T2, d.tail<6>())) -
                  h(Inject(T1, -d.head<6>()), Inject(T2, -d.tail<6>()))) / (2 * eps);
    }
    const Eigen::MatrixXd S = H * P * H.transpose() + R;
    const Eigen::MatrixXd K = P * H.transpose() * S.inverse();
    const Vec12 delta = K * (z - h(T1, T2));
    P = (Mat12::Identity() - K * H) * P;
    Mat12 Gr = Mat12::Identity();
    Gr.block<3, 3>(3, 3) = AttitudeResetJacobian(delta.segment<3>(3));  // test_iekf.cpp checks it
    Gr.block<3, 3>(9, 9) = AttitudeResetJacobian(delta.segment<3>(9));
    P = Gr * P * Gr.transpose();
    T1 = Inject(T1, delta.head<6>());
    T2 = Inject(T2, delta.tail<6>());
  }
};

Vec3 PositionOf(const SE3& from, const SE3& to) {
  return from.rotation().matrix().transpose() * (to.translation() - from.translation());
}

TEST(Ekf, TwoStepsMatchAHandComputation) {
  HandEkf hand{RandPose(), RandPose(), Mat12::Zero()};
  const Mat6 S1 = RandSpd(6), S2 = RandSpd(6);
  hand.P.topLeftCorner<6, 6>() = A(hand.T1) * S1 * A(hand.T1).transpose();
  hand.P.bottomRightCorner<6, 6>() = A(hand.T2) * S2 * A(hand.T2).transpose();
  Ekf ekf;
  ekf.Reset({{{1, hand.T1}, {2, hand.T2}}, {{1, S1}, {2, S2}}});

  // Step 0: robot 1 measures robot 2's position five times (15 rows > 12 states: the update's
  // information form), with different covariances.
  std::vector<InterRobotRow> rows0;
  Eigen::VectorXd z0(15);
  Eigen::MatrixXd R0 = Eigen::MatrixXd::Zero(15, 15);
  for (int i = 0; i < 5; ++i) {
    const Mat3 Ri = RandSpd(3);
    const Vec3 zi = PositionOf(hand.T1, hand.T2) + 0.05 * RandVec();
    rows0.push_back({0, 1, 2, PositionMeasurement{zi}, 0, Covariance(Ri)});
    z0.segment<3>(3 * i) = zi;
    R0.block<3, 3>(3 * i, 3 * i) = Ri;
  }
  StepInput in0;
  in0.rows.inter_robot = rows0;
  ekf.Step(in0);
  hand.Update(
      [](const SE3& a, const SE3& b) {
        Eigen::VectorXd v(15);
        for (int i = 0; i < 5; ++i) v.segment<3>(3 * i) = PositionOf(a, b);
        return v;
      },
      z0, R0);
  EXPECT_LT((ekf.P() - hand.P).norm(), 1e-7 * hand.P.norm());

  // Step 1: both robots move; robot 2 measures robot 1's position and robot 1 the distance to 2,
  // in one stacked update.
  const SE3 U1(SO3::Exp(0.1 * RandVec()), RandVec(0.5)), U2(SO3::Exp(0.1 * RandVec()), RandVec(0.5));
  const Mat6 Q1 = RandSpd(6) * 0.1, Q2 = RandSpd(6) * 0.1;
  hand.Predict(U1, Q1, U2, Q2);
  const Mat3 R1 = RandSpd(3);
  const double Rd = 0.01;
  const Vec3 z1 = PositionOf(hand.T2, hand.T1) + 0.05 * RandVec();
  const double d1 = (hand.T2.translation() - hand.T1.translation()).norm() + 0.05;
  const std::vector<InterTimeRow> odo{{1, 1, U1, 0, Covariance(Q1)}, {1, 2, U2, 0, Covariance(Q2)}};
  const std::vector<InterRobotRow> rows1{{1, 2, 1, PositionMeasurement{z1}, 0, Covariance(R1)},
                                         {1, 1, 2, DistanceMeasurement{d1}, 0, Covariance::Identity(1, 1) * Rd}};
  StepInput in1;
  in1.k = 1;
  in1.rows.inter_time = odo;
  in1.rows.inter_robot = rows1;
  const StepOutput out = ekf.Step(in1);
  Eigen::VectorXd z(4);
  z << z1, d1;
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(4, 4);
  R.topLeftCorner<3, 3>() = R1;
  R(3, 3) = Rd;
  hand.Update(
      [](const SE3& a, const SE3& b) {
        Eigen::VectorXd v(4);
        v << PositionOf(b, a), (b.translation() - a.translation()).norm();
        return v;
      },
      z, R);

  EXPECT_LT(ErrorOf(out.T_0i.at(1), hand.T1).norm(), 1e-8);
  EXPECT_LT(ErrorOf(out.T_0i.at(2), hand.T2).norm(), 1e-8);
  EXPECT_LT((ekf.P() - hand.P).norm(), 1e-7 * hand.P.norm());
  const Mat6 A1inv = A(out.T_0i.at(1)).inverse();
  EXPECT_LT((out.cov.at(1) - A1inv * hand.P.topLeftCorner<6, 6>() * A1inv.transpose()).norm(), 1e-7 * hand.P.norm());
}

SimOptions Small() {
  SimOptions o;
  o.robots = 3;
  o.steps = 12;
  o.range = 100;
  o.drop_fraction = 0.3;
  o.type = MeasurementType::kBearing;
  return o;
}

TEST(Ekf, EqualsIekfWhenEveryStepHasOneRowAndDiffersWithMore) {
  SimOptions o = Small();
  MeasurementSet set = Simulate(o, 4);
  Ekf ekf;
  Iekf iekf;
  const RunResult many_e = RunEstimator(ekf, set), many_i = RunEstimator(iekf, set);
  double differ = 0;
  for (const auto& [id, T] : many_e.estimates) differ = std::max(differ, ErrorOf(T, many_i.estimates.at(id)).norm());
  EXPECT_GT(differ, 1e-9);  // several rows per step: the stacked update is not the sequential one
  std::vector<InterRobotRow> one;
  int last = -1;
  for (const InterRobotRow& r : set.inter_robot)
    if (r.k != last) one.push_back(r), last = r.k;
  set.inter_robot = one;
  const RunResult a = RunEstimator(ekf, set), b = RunEstimator(iekf, set);
  for (const auto& [id, T] : a.estimates) {
    EXPECT_LT(ErrorOf(T, b.estimates.at(id)).norm(), 1e-12) << id.k;
    EXPECT_LT((a.covariances.at(id) - b.covariances.at(id)).norm(), 1e-12) << id.k;
  }
}

TEST(Ekf, NeedsACovarianceOnEveryRow) {
  MeasurementSet set = Simulate(Small(), 1);
  set.inter_time[0].cov = Covariance();
  Ekf f;
  try {
    RunEstimator(f, set);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {  // names the filter's need, not an option it does not have
    const std::string what = e.what();
    EXPECT_NE(what.find("ekf: its noise model (a filter) needs a covariance on every measurement"), std::string::npos) << what;
    EXPECT_EQ(what.find("weighting"), std::string::npos) << what;
  }
  EkfOptions bad;
  bad.known_prior_sigma = -1;
  EXPECT_THROW(Ekf{bad}, UsageError);
}

}  // namespace
}  // namespace mrloc
