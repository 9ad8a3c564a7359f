// Odometry fusion, step association and truth resampling against closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "common/test_util.h"
#include "datasets/io/steps.h"
#include "datasets/io/truth.h"
#include "datasets/odometry/fusion.h"

namespace mrloc {
namespace {

using test::TempDir;
using test::WriteText;

TEST(StepClock, AssociatesWithinTheToleranceOnly) {
  const StepClock c{10.0, 0.2, 0.05};
  EXPECT_EQ(c.StepOf(10.0), 0);
  EXPECT_EQ(c.StepOf(10.64), 3);   // 0.04 from step 3
  EXPECT_FALSE(c.StepOf(10.7));    // 0.1 from steps 3 and 4
  EXPECT_FALSE(c.StepOf(9.9));     // before step 0 by more than the tolerance
  EXPECT_EQ(c.StepOf(9.96), 0);
  EXPECT_TRUE(c.InSpan(9.96, 5));
  EXPECT_FALSE(c.InSpan(11.06, 5));  // step 5 is at 11.0
  EXPECT_DOUBLE_EQ(c.TimeOf(5), 11.0);
}

// A constant twist (v, ω) sampled every 0.05 s: each 0.2 s step is the exact arc.
std::string Twist(double v, double w, double t1) {
  std::string s = "t,v,omega\n";
  for (int i = 0; i * 0.05 <= t1 + 1e-9; ++i) s += std::to_string(i * 0.05) + "," + std::to_string(v) + "," + std::to_string(w) + "\n";
  return s;
}

TEST(FuseOdometry, ConstantTwistGivesTheArcAtEveryStep) {
  TempDir d;
  WriteText(d / "o1.csv", Twist(0.5, 0.25, 1.0));
  WriteText(d / "o2.csv", Twist(1.0, 0.0, 2.0));
  OdometryStreams a, b;
  a.robot = 1, a.odometry = d / "o1.csv", a.kind = OdometryKind::kVelocity;
  b.robot = 2, b.odometry = d / "o2.csv", b.kind = OdometryKind::kVelocity;
  const FusedOdometry f = FuseOdometry({a, b}, {0.0, 0.2, 0.05}, 0);
  EXPECT_EQ(f.steps, 6);  // robot 1 reaches t = 1.0, step 5
  ASSERT_EQ(f.rows.size(), 10u);
  for (const FusedIncrement& r : f.rows) {
    const double th = r.robot == 1 ? 0.05 : 0.0, v = r.robot == 1 ? 0.5 : 1.0;
    const Vec3 t = r.T_prev_cur.translation();
    EXPECT_NEAR(t.x(), th != 0 ? v / 0.25 * std::sin(th) : 0.2, 1e-12);
    EXPECT_NEAR(t.y(), th != 0 ? v / 0.25 * (1 - std::cos(th)) : 0.0, 1e-12);
    EXPECT_NEAR(r.T_prev_cur.rotation().Log().z(), th, 1e-12);
    EXPECT_GT(r.cov(0, 0), 0);
  }
  EXPECT_EQ(f.rows[0].robot, 1);  // k-major, robots in the order given
  EXPECT_EQ(f.rows[1].robot, 2);
  // Asking for more steps than the streams reach is cut, with a warning.
  const FusedOdometry cut = FuseOdometry({a, b}, {0.0, 0.2, 0.05}, 50);
  EXPECT_EQ(cut.steps, 6);
  ASSERT_EQ(cut.warnings.size(), 1u);
  EXPECT_NE(cut.warnings[0].find("cut to 6"), std::string::npos);
}

TEST(FuseOdometry, VisualOdometrySpanningAStepIsFusedAndTheRestCounted) {
  TempDir d;
  WriteText(d / "o.csv", Twist(0.5, 0.0, 1.0));
  // Step 1 (0.2 → 0.4) measured at 0.3 m with a tiny variance; one row that spans no step.
  WriteText(d / "vo.csv", "t0,t1,x,y,theta,var_x,var_y,var_theta\n0.2,0.4,0.3,0,0,1e-12,1e-12,1e-12\n0.25,0.9,1,0,0,1,1,1\n");
  OdometryStreams a;
  a.robot = 3, a.odometry = d / "o.csv", a.kind = OdometryKind::kVelocity, a.visual_odometry = d / "vo.csv";
  const FusedOdometry f = FuseOdometry({a}, {0.0, 0.2, 0.01}, 0);
  ASSERT_GE(f.rows.size(), 2u);
  EXPECT_NEAR(f.rows[0].T_prev_cur.translation().x(), 0.1, 1e-12);   // step 1: wheels only
  EXPECT_NEAR(f.rows[1].T_prev_cur.translation().x(), 0.3, 1e-6);    // step 2: VO decides
  ASSERT_EQ(f.warnings.size(), 1u);
  EXPECT_NE(f.warnings[0].find("1 of 2 visual-odometry rows"), std::string::npos);
}

TEST(FuseOdometry, StreamStartingAfterStepZeroIsAnInputError) {
  TempDir d;
  WriteText(d / "o.csv", "t,v,omega\n0.5,1,0\n1.0,1,0\n");
  OdometryStreams a;
  a.robot = 1, a.odometry = d / "o.csv", a.kind = OdometryKind::kVelocity;
  EXPECT_THROW(FuseOdometry({a}, {0.0, 0.2, 0.05}, 0), InputError);
}

TEST(Truth, ResamplesBetweenSamplesAndLeavesGaps) {
  TempDir d;
  // Planar: robot 1 moves 1 m along x while turning 0.5 rad over 1 s; then a 3 s gap.
  WriteText(d / "t.csv", "t,robot,x,y,heading\n0,1,0,0,0\n1,1,1,0,0.5\n1,1,9,9,9\n4,1,2,0,0.5\n");
  long duplicates = -1;
  const TruthSamples s = ReadTruthSamples(d / "t.csv", &duplicates);
  EXPECT_EQ(duplicates, 1);
  ASSERT_EQ(s.at(1).size(), 3u);
  const auto mid = TruthAt(s.at(1), 0.25, 1.5);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(mid->translation().x(), 0.25, 1e-12);
  EXPECT_NEAR(mid->rotation().Log().z(), 0.125, 1e-12);
  const auto exact = TruthAt(s.at(1), 1.0, 1.5);
  ASSERT_TRUE(exact);
  EXPECT_NEAR(exact->translation().x(), 1.0, 1e-12);
  EXPECT_FALSE(TruthAt(s.at(1), 2.0, 1.5));   // samples 3 s apart
  EXPECT_FALSE(TruthAt(s.at(1), -0.1, 1.5));  // before the first sample
  EXPECT_FALSE(TruthAt(s.at(1), 4.1, 1.5));   // after the last
}

TEST(Truth, TimeGoingBackwardsIsAnInputErrorAtItsLine) {
  TempDir d;
  WriteText(d / "t.csv", "t,robot,x,y,heading\n1,1,0,0,0\n0.5,1,1,0,0\n");
  long duplicates = 0;
  try {
    ReadTruthSamples(d / "t.csv", &duplicates);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t.csv:3"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mrloc
