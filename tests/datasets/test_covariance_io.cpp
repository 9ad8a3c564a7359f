// Covariance columns of the measurement set (docs/formats.md §2.1): round trips, every bad
// input with FILE:LINE, and the simulator's covariances against the noise it actually draws.
#include <gtest/gtest.h>

#include <random>

#include "common/test_util.h"
#include "datasets/io/covariance_io.h"
#include "datasets/io/measurement_io.h"
#include "datasets/sim/simulator.h"
#include "datasets/sim/vmf.h"
#include "estimate/graph/project.h"

namespace mrloc {
namespace {

using test::TempDir;
using test::WriteText;

std::string Err(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

SimOptions Noisy() {
  SimOptions o;
  o.robots = 3;
  o.steps = 30;
  o.initial_rot_sigma = 0.001;
  o.initial_trans_sigma = 0.002;
  return o;
}

TEST(CovarianceIo, EveryFileRoundTripsItsCovariances) {
  TempDir tmp;
  SimOptions o = Noisy();
  const MeasurementSet a = Simulate(o, 4);
  ASSERT_FALSE(a.initial_cov.empty());
  ASSERT_GT(a.inter_time[0].cov.size(), 0);
  ASSERT_GT(a.inter_robot[0].cov.size(), 0);
  WriteMeasurementSet(tmp / "s", a);
  const MeasurementSet b = ReadMeasurementSet(tmp / "s");
  for (const auto& [robot, S] : a.initial_cov) EXPECT_EQ(b.initial_cov.at(robot), S);
  for (std::size_t i = 0; i < a.inter_time.size(); ++i)
    EXPECT_EQ(Eigen::MatrixXd(b.inter_time[i].cov), Eigen::MatrixXd(a.inter_time[i].cov));
  // Each type's block, through projection and back.
  for (MeasurementType t : {MeasurementType::kOrientation, MeasurementType::kPosition, MeasurementType::kBearing,
                            MeasurementType::kDistance}) {
    const MeasurementSet p = ProjectMeasurementSet(a, t);
    WriteMeasurementSet(tmp / "p", p);
    const MeasurementSet q = ReadMeasurementSet(tmp / "p");
    for (std::size_t i = 0; i < p.inter_robot.size(); ++i) {
      ASSERT_EQ(q.inter_robot[i].cov.rows(), TangentDim(t));
      EXPECT_EQ(Eigen::MatrixXd(q.inter_robot[i].cov), Eigen::MatrixXd(p.inter_robot[i].cov)) << ToString(t);
    }
  }
  // Without covariances, files are as before: no columns.
  MeasurementSet plain = a;
  plain.initial_cov.clear();
  for (auto& r : plain.inter_time) r.cov = Covariance();
  plain.inter_robot[0].cov = Covariance();  // one row without: the file gets none
  WriteMeasurementSet(tmp / "plain", plain);
  EXPECT_EQ(test::ReadText(tmp / "plain" / "inter_time.csv").find("cov_"), std::string::npos);
  EXPECT_EQ(test::ReadText(tmp / "plain" / "inter_robot.csv").find("cov_"), std::string::npos);
}

// tests/data/tiny with a covariance block on inter_robot.csv.
std::string CovHeader() {
  std::string h;
  for (const auto& c : CovarianceColumns()) h += "," + c;
  return h;
}
std::string Cells(const std::vector<std::string>& filled) {
  std::string s;
  for (std::size_t i = 0; i < 21; ++i) s += "," + (i < filled.size() ? filled[i] : std::string());
  return s;
}

TEST(CovarianceIo, BadMatricesAndCellsAreErrorsAtTheirLine) {
  TempDir tmp;
  test::CopyDir(test::TestData("tiny"), tmp / "s");
  const auto file = tmp / "s" / "inter_robot.csv";
  const std::string head = "k,observer,target,type,x,y,z,qw,qx,qy,qz,d" + CovHeader() + "\n";
  const std::string dist = "1,2,1,distance,,,,,,,,2.2";
  WriteText(file, head + dist + Cells({"0.01"}) + "\n");
  EXPECT_EQ(Err([&] { ReadMeasurementSet(tmp / "s"); }), "");
  EXPECT_EQ(ReadMeasurementSet(tmp / "s").inter_robot[0].cov(0, 0), 0.01);
  WriteText(file, head + dist + Cells({"-0.01"}) + "\n");
  EXPECT_NE(Err([&] { ReadMeasurementSet(tmp / "s"); }).find("inter_robot.csv:2: covariance is not positive definite"),
            std::string::npos);
  WriteText(file, head + dist + Cells({"0.01", "0.5"}) + "\n");
  EXPECT_NE(Err([&] { ReadMeasurementSet(tmp / "s"); }).find(":2: column 'cov_x_y' must be empty"), std::string::npos);
  WriteText(file, head + dist + Cells({}) + "\n");
  EXPECT_NE(Err([&] { ReadMeasurementSet(tmp / "s"); }).find(":2: column 'cov_x_x' is empty"), std::string::npos);
  const std::string bearing = "2,2,1,bearing,0,1,0,,,,,";
  WriteText(file, head + bearing + Cells({"1e-4", "2e-4", "1e-4"}) + "\n");  // det < 0
  EXPECT_NE(Err([&] { ReadMeasurementSet(tmp / "s"); }).find(":2: covariance is not positive definite"), std::string::npos);
  WriteText(file, head + bearing + Cells({"1e-4", "0", "1e-4"}) + "\n");
  EXPECT_EQ(ReadMeasurementSet(tmp / "s").inter_robot[0].cov.rows(), 2);
  WriteText(file, "k,observer,target,type,x,y,z,qw,qx,qy,qz,d,cov_xx\n" + dist + ",1\n");
  EXPECT_NE(Err([&] { ReadMeasurementSet(tmp / "s"); }).find("inter_robot.csv:1: column 'cov_xx'"), std::string::npos);
  // Other trailing columns are still ignored (§2).
  WriteText(file, "k,observer,target,type,x,y,z,qw,qx,qy,qz,d,note\n" + dist + ",lidar\n");
  EXPECT_EQ(ReadMeasurementSet(tmp / "s").inter_robot[0].cov.size(), 0);  // Numbers that must never pass (issue: hardening): a subnormal cell, a variance whose
  // information would swamp every cost, one singular in double precision, NaN and inf.
  WriteText(file, head + dist + Cells({"4.9e-324"}) + "\n");
  EXPECT_NE(Err([&] { ReadMeasurementSet(tmp / "s"); }).find("inter_robot.csv:2: covariance has a subnormal entry"),
            std::string::npos);
  WriteText(file, head + dist + Cells({"1e-30"}) + "\n");
  EXPECT_NE(Err([&] { ReadMeasurementSet(tmp / "s"); }).find("inter_robot.csv:2: covariance has an eigenvalue 1e-30 below 1e-24"),
            std::string::npos);
  WriteText(file, head + bearing + Cells({"1", "0", "1e-18"}) + "\n");
  EXPECT_NE(Err([&] { ReadMeasurementSet(tmp / "s"); }).find(":2: covariance is numerically singular"), std::string::npos);
  for (const char* bad : {"nan", "inf", "-inf", "NaN"}) {
    WriteText(file, head + dist + Cells({bad}) + "\n");
    EXPECT_NE(Err([&] { ReadMeasurementSet(tmp / "s"); }).find("inter_robot.csv:2: column 'cov_x_x'"), std::string::npos) << bad;
  }
}

// The empirical covariance of `errors` (rows), mean removed.
Eigen::MatrixXd Empirical(const std::vector<Eigen::VectorXd>& errors) {
  const long m = errors[0].size();
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(m);
  for (const auto& e : errors) mean += e;
  mean /= static_cast<double>(errors.size());
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(m, m);
  for (const auto& e : errors) C += (e - mean) * (e - mean).transpose();
  return C / static_cast<double>(errors.size() - 1);
}

TEST(SimCovariance, MatchesTheNoiseDrawnForPoseAndBearingRows) {
  for (RotationNoiseModel model : {RotationNoiseModel::kGaussian, RotationNoiseModel::kVmf}) {
    SimOptions o;
    o.robots = 4;
    o.steps = 3000;
    o.drop_fraction = 0;
    o.range = 100;
    o.rotation_noise = model;
    o.odom_kappa = o.meas_kappa = 400;  // vmf: about 0.1 rad per axis
    o.odom_rot_sigma = 0.05;
    o.odom_trans_sigma = 0.02;
    const MeasurementSet s = Simulate(o, 7);
    const PoseTable& truth = *s.truth;
    std::vector<Eigen::VectorXd> odo;
    for (const InterTimeRow& r : s.inter_time) {
      const SE3 T = truth.at({r.robot, r.k - 1}).Inverse() * truth.at({r.robot, r.k});
      odo.push_back((T.Inverse() * r.T_prev_curr).Log());
    }
    const Eigen::MatrixXd C = Empirical(odo);
    const Eigen::MatrixXd W = s.inter_time[0].cov;
    for (int a = 0; a < 6; ++a) EXPECT_NEAR(C(a, a) / W(a, a), 1.0, 0.06) << a << " " << NameOf(model);
    EXPECT_LT((C - Eigen::MatrixXd(C.diagonal().asDiagonal())).cwiseAbs().maxCoeff(), 0.06 * W.maxCoeff());
    // Bearings, projected from the same kind of draws, in the tangent basis of the measured τ.
    o.type = MeasurementType::kBearing;
    const MeasurementSet b = Simulate(o, 8);
    std::vector<Eigen::VectorXd> be;
    for (const InterRobotRow& r : b.inter_robot) {
      const Vec3 tau = std::get<BearingMeasurement>(r.z).tau_ij;
      const Vec3 truth_tau = (b.truth->at({r.observer, r.k}).Inverse() * b.truth->at({r.target, r.k})).translation().normalized();
      be.push_back(BearingBasis(truth_tau).transpose() * tau / truth_tau.dot(tau));
    }
    const Eigen::MatrixXd Cb = Empirical(be);
    EXPECT_NEAR(Cb(0, 0) / b.inter_robot[0].cov(0, 0), 1.0, 0.06) << NameOf(model);
    EXPECT_NEAR(Cb(1, 1) / b.inter_robot[0].cov(1, 1), 1.0, 0.06) << NameOf(model);
  }
}

TEST(SimCovariance, ZeroNoiseGivesNoCovariance) {
  SimOptions o;
  o.steps = 5;
  o.odom_rot_sigma = 0;
  const MeasurementSet s = Simulate(o, 1);
  EXPECT_EQ(s.inter_time[0].cov.size(), 0);   // a zero variance: singular, so none
  EXPECT_GT(s.inter_robot[0].cov.size(), 0);  // the measurements are noisy
  EXPECT_TRUE(s.initial_cov.empty());         // initial poses exact (Assumption 1)
}

TEST(Vmf, TangentVarianceMatchesMonteCarloAndTheLargeKappaLimit) {
  EXPECT_NEAR(VmfTangentVariance(1e6) * 1e6 / 4, 1.0, 1e-4);
  std::mt19937_64 rng(2);
  for (double kappa : {20.0, 400.0}) {
    double sum = 0;
    const int n = 40000;
    for (int i = 0; i < n; ++i) sum += SampleVmfRotation(kappa, rng).Log().squaredNorm();
    EXPECT_NEAR(sum / n / 3 / VmfTangentVariance(kappa), 1.0, 0.03) << kappa;
  }
}

}  // namespace
}  // namespace mrloc
