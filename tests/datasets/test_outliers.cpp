// Planted outliers (datasets/sim/outliers.h): the count, the kinds, inliers that do not depend on
// the fraction, and outliers.csv's round trip and errors.
#include <gtest/gtest.h>

#include <numbers>

#include "common/test_util.h"
#include "datasets/io/measurement_io.h"
#include "datasets/sim/outliers.h"
#include "datasets/sim/simulator.h"
#include "estimate/common/error.h"

namespace mrloc {
namespace {

SimOptions FiveRobots(MeasurementType type, double fraction, OutlierKind kind) {
  SimOptions o;
  o.steps = 40;
  o.type = type;
  o.outlier_fraction = fraction;
  o.outlier_kind = kind;
  return o;
}

double Angle(const SO3& a, const SO3& b) { return (a.Inverse() * b).Angle(); }

TEST(Outliers, TheChosenFractionOfRowsAndNothingElseChanges) {
  for (MeasurementType type : {MeasurementType::kPose, MeasurementType::kPosition, MeasurementType::kDistance}) {
    const MeasurementSet clean = Simulate(FiveRobots(type, 0, OutlierKind::kMixed), 3);
    ASSERT_FALSE(clean.outliers);  // no outliers.csv without outliers
    const MeasurementSet bad = Simulate(FiveRobots(type, 0.3, OutlierKind::kMixed), 3);
    ASSERT_EQ(bad.inter_robot.size(), clean.inter_robot.size());
    ASSERT_GT(clean.inter_robot.size(), 50u);
    const auto expected = std::llround(0.3 * static_cast<double>(clean.inter_robot.size()));
    ASSERT_EQ(static_cast<long>(bad.outliers->size()), expected);
    // Exactly the listed rows differ from the clean set's; the rest are byte-identical.
    std::set<long> listed;
    for (const OutlierRow& o : *bad.outliers) listed.insert(o.line);
    for (std::size_t n = 0; n < clean.inter_robot.size(); ++n) {
      const InterRobotRow& c = clean.inter_robot[n];
      const InterRobotRow& b = bad.inter_robot[n];
      EXPECT_EQ(b.source_line, static_cast<long>(n) + 2);
      const bool same = FormatInterRobot({c}) == FormatInterRobot({b});
      EXPECT_EQ(same, !listed.count(b.source_line)) << "row " << n;
    }
    // The inter-time rows and the truth do not depend on the outliers.
    EXPECT_EQ(clean.inter_time.size(), bad.inter_time.size());
    for (std::size_t n = 0; n < clean.inter_time.size(); ++n)
      EXPECT_TRUE(clean.inter_time[n].T_prev_curr.IsApprox(bad.inter_time[n].T_prev_curr, 0));
  }
}

TEST(Outliers, EachKindIsTheErrorItNames) {
  const MeasurementSet clean = Simulate(FiveRobots(MeasurementType::kPose, 0, OutlierKind::kMixed), 8);
  // wrong_robot: the same measurement, another target than the true one and the observer.
  {
    const MeasurementSet s = Simulate(FiveRobots(MeasurementType::kPose, 0.5, OutlierKind::kWrongRobot), 8);
    for (const OutlierRow& o : *s.outliers) {
      const InterRobotRow& c = clean.inter_robot[o.line - 2];
      const InterRobotRow& b = s.inter_robot[o.line - 2];
      EXPECT_EQ(o.kind, OutlierKind::kWrongRobot);
      EXPECT_NE(b.target, c.target);
      EXPECT_NE(b.target, b.observer);
      EXPECT_GE(b.target, 1);
      EXPECT_LE(b.target, 5);
      EXPECT_TRUE(std::get<PoseMeasurement>(b.z).T_ij.IsApprox(std::get<PoseMeasurement>(c.z).T_ij, 0));
    }
  }
  // flip: the translation kept; the target axis that faces the observer mirrored about the line
  // of sight (same angle to it, in the plane of the two), by at least 30°.
  {
    const MeasurementSet s = Simulate(FiveRobots(MeasurementType::kPose, 0.5, OutlierKind::kFlip), 8);
    ASSERT_FALSE(s.outliers->empty());
    for (const OutlierRow& o : *s.outliers) {
      const SE3& c = std::get<PoseMeasurement>(clean.inter_robot[o.line - 2].z).T_ij;
      const SE3& b = std::get<PoseMeasurement>(s.inter_robot[o.line - 2].z).T_ij;
      EXPECT_TRUE(b.translation().isApprox(c.translation(), 0));
      EXPECT_GE(Angle(b.rotation(), c.rotation()), std::numbers::pi / 6 - 1e-9);
      const Vec3 w = -c.translation().normalized();
      // The facing axis, by brute force over the six.
      Vec3 n = c.rotation().matrix().col(0);
      int axis = 0;
      double sign = 1;
      for (int a = 0; a < 3; ++a)
        for (double sg : {1.0, -1.0})
          if (sg * c.rotation().matrix().col(a).dot(w) > n.dot(w)) n = sg * c.rotation().matrix().col(a), axis = a, sign = sg;
      const Vec3 m = sign * b.rotation().matrix().col(axis);
      if (std::acos(std::min(1.0, n.dot(w))) >= std::numbers::pi / 12) {
        EXPECT_NEAR(m.dot(w), n.dot(w), 1e-9);                       // the same angle to the line of sight
        EXPECT_NEAR(m.dot(n.cross(w).normalized()), 0, 1e-9);        // in the plane of n and w
        EXPECT_TRUE((m + n).normalized().isApprox(w, 1e-9));         // on the other side of it
      }
    }
    const MeasurementSet p = Simulate(FiveRobots(MeasurementType::kBearing, 0.5, OutlierKind::kFlip), 8);
    const MeasurementSet pc = Simulate(FiveRobots(MeasurementType::kBearing, 0, OutlierKind::kFlip), 8);
    for (const OutlierRow& o : *p.outliers) {
      EXPECT_TRUE(std::get<BearingMeasurement>(p.inter_robot[o.line - 2].z)
                      .tau_ij.isApprox(-std::get<BearingMeasurement>(pc.inter_robot[o.line - 2].z).tau_ij, 0));
    }
    // A distance cannot flip: it gets a uniform value.
    const MeasurementSet d = Simulate(FiveRobots(MeasurementType::kDistance, 0.5, OutlierKind::kFlip), 8);
    for (const OutlierRow& o : *d.outliers) EXPECT_EQ(o.kind, OutlierKind::kUniform);
  }
  // uniform: values of the type, within the stated ranges.
  {
    SimOptions opt = FiveRobots(MeasurementType::kBearing, 0.5, OutlierKind::kUniform);
    const MeasurementSet b = Simulate(opt, 8);
    for (const InterRobotRow& r : b.inter_robot)
      EXPECT_NEAR(std::get<BearingMeasurement>(r.z).tau_ij.norm(), 1, 1e-12);
    opt.type = MeasurementType::kDistance;
    const MeasurementSet d = Simulate(opt, 8);
    for (const OutlierRow& o : *d.outliers) {
      const double v = std::get<DistanceMeasurement>(d.inter_robot[o.line - 2].z).d_ij;
      EXPECT_GE(v, 0);
      EXPECT_LE(v, opt.range);
    }
  }
  // mixed: every kind occurs.
  const MeasurementSet m = Simulate(FiveRobots(MeasurementType::kPose, 0.6, OutlierKind::kMixed), 8);
  std::set<OutlierKind> kinds;
  for (const OutlierRow& o : *m.outliers) kinds.insert(o.kind);
  EXPECT_EQ(kinds.size(), 3u);
}

TEST(Outliers, OptionsAreValidated) {
  SimOptions o = FiveRobots(MeasurementType::kPose, 0.95, OutlierKind::kMixed);
  EXPECT_THROW(o.Validate(), UsageError);
  o.outlier_fraction = 0.5;
  o.robots = 2;
  o.outlier_kind = OutlierKind::kWrongRobot;
  EXPECT_THROW(o.Validate(), UsageError);
  // With 2 robots, mixed never names a wrong robot.
  o.outlier_kind = OutlierKind::kMixed;
  const MeasurementSet two = Simulate(o, 2);
  ASSERT_FALSE(two.outliers->empty());
  for (const OutlierRow& r : *two.outliers) EXPECT_NE(r.kind, OutlierKind::kWrongRobot);
}

TEST(Outliers, FileRoundTripsAndErrorsNameTheLine) {
  test::TempDir tmp;
  const MeasurementSet s = Simulate(FiveRobots(MeasurementType::kPose, 0.2, OutlierKind::kMixed), 4);
  WriteMeasurementSet(tmp / "s", s);
  const MeasurementSet back = ReadMeasurementSet(tmp / "s");
  ASSERT_TRUE(back.outliers);
  ASSERT_EQ(back.outliers->size(), s.outliers->size());
  for (std::size_t n = 0; n < s.outliers->size(); ++n) {
    EXPECT_EQ((*back.outliers)[n].line, (*s.outliers)[n].line);
    EXPECT_EQ((*back.outliers)[n].kind, (*s.outliers)[n].kind);
    EXPECT_EQ((*back.outliers)[n].target, (*s.outliers)[n].target);
  }
  const OutlierRow& first = s.outliers->front();
  auto error = [&](const std::string& text) {
    test::WriteText(tmp / "s" / "outliers.csv", text);
    try {
      ReadMeasurementSet(tmp / "s");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string head = "line,k,observer,target,type,kind\n";
  const std::string row = std::to_string(first.line) + "," + std::to_string(first.k) + "," +
                          std::to_string(first.observer) + "," + std::to_string(first.target) + ",pose,";
  EXPECT_NE(error(head + row + "mixed\n").find("outliers.csv:2: kind must be"), std::string::npos);
  EXPECT_NE(error(head + "1,0,1,2,pose,flip\n").find("outliers.csv:2: line 1 is no row"), std::string::npos);
  EXPECT_NE(error(head + row + "flip\n" + row + "flip\n").find("outliers.csv:3: lines must increase"), std::string::npos);
  const std::string other = std::to_string(first.line) + "," + std::to_string(first.k + 1) + "," +
                            std::to_string(first.observer) + "," + std::to_string(first.target) + ",pose,flip\n";
  EXPECT_NE(error(head + other).find("outliers.csv:2: k, observer, target and type differ"), std::string::npos);
}

}  // namespace
}  // namespace mrloc
