// CLI smoke tests: help, exit codes (docs/formats.md §9), estimate/simulate end to end, and a
// 10-robot × 10,000-step set the repository has never seen.
#include <gtest/gtest.h>

#include "common/sim_set.h"
#include "common/test_util.h"
#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"
#include "datasets/sim/seed.h"
#include "datasets/sim/simulator.h"
#include "estimate/estimators/dr.h"

namespace mrloc {
namespace {

namespace fs = std::filesystem;
using test::Q;
using test::RunMrloc;

TEST(Cli, HelpOnEverySubcommand) {
  const auto top = RunMrloc("--help");
  EXPECT_EQ(top.exit_code, 0);
  for (const char* sub : {"estimate", "project", "evaluate", "simulate", "export"}) {
    EXPECT_NE(top.out.find(sub), std::string::npos) << sub;
    const auto r = RunMrloc(std::string(sub) + " --help");
    EXPECT_EQ(r.exit_code, 0) << sub;
    EXPECT_NE(r.out.find("--out"), std::string::npos) << sub;
  }
  EXPECT_NE(RunMrloc("estimate --help").out.find("dr: dead reckoning"), std::string::npos);
}

TEST(Cli, BadUsageExitsWith2) {
  EXPECT_EQ(RunMrloc("").exit_code, 2);
  EXPECT_EQ(RunMrloc("frobnicate").exit_code, 2);
  EXPECT_EQ(RunMrloc("estimate " + Q(test::TestData("tiny"))).exit_code, 2);  // no --estimator
  const auto r = RunMrloc("estimate " + Q(test::TestData("tiny")) + " --estimator magic --out /tmp/x.csv");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "mrloc: error: unknown estimator 'magic' (known: dr, drpgo, drpgo-cov, depgo, rpgo, epgo, iekf, mrpt, dmap, dmap-approx, ekf, ci-ekf, sci-ekf, cc-ekf)\n");
  const auto p = RunMrloc("project " + Q(test::TestData("tiny")) + " --to pose --out /tmp/x");
  EXPECT_EQ(p.exit_code, 2);
  EXPECT_NE(p.err.find("--to must be one of orientation, position, bearing, distance"), std::string::npos);
  const auto same = RunMrloc("project " + Q(test::TestData("tiny")) + " --to distance --out " +
                             Q(test::TestData("tiny")));
  EXPECT_EQ(same.exit_code, 2);
}

TEST(Cli, EstimateDrWritesEstimatesAndValuesInEffect) {
  test::TempDir tmp;
  const auto r = RunMrloc("estimate " + Q(test::TestData("tiny")) + " --estimator dr --out " +
                          Q(tmp / "dr.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const PoseTable est = ReadPoseTable(tmp / "dr.csv");
  const PoseTable truth = ReadPoseTable(test::TestData("tiny/truth.csv"));
  ASSERT_EQ(est.size(), truth.size());
  for (const auto& [id, T] : truth) EXPECT_TRUE(est.at(id).IsApprox(T, 1e-15));
  // Every quaternion is written with qw >= 0, and no "-0".
  CsvReader rows(tmp / "dr.csv", {"k", "robot", "x", "y", "z", "qw"});
  while (rows.Next()) EXPECT_GE(rows.Double(5), 0);
  EXPECT_EQ(test::ReadText(tmp / "dr.csv").find("-0,"), std::string::npos);
  const std::string summary = test::ReadText(tmp / "dr.summary.yaml");
  EXPECT_NE(summary.find("estimator: dr"), std::string::npos);
  EXPECT_NE(summary.find("options:\n  dr:\n    epsilon: "), std::string::npos) << summary;
  EXPECT_NE(summary.find("steps: 3"), std::string::npos);
}

TEST(Cli, LandmarksAreUsedOnlyWhenAsked) {
  test::TempDir tmp;
  test::CopyDir(test::TestData("tiny"), tmp / "set");
  const auto no_map = RunMrloc("estimate " + Q(tmp / "set") + " --estimator drpgo --landmarks --out " + Q(tmp / "x.csv"));
  EXPECT_EQ(no_map.exit_code, 2);
  EXPECT_NE(no_map.err.find("landmarks.csv: missing: --landmarks needs the landmark map"), std::string::npos) << no_map.err;
  // Robot 1 at the origin sees landmark 7 at (3, 1, 0) 0.5 m too far along its ray: the estimate moves.
  test::WriteText(tmp / "set" / "landmarks.csv", "landmark,x,y,z\n7,3,1,0\n");
  test::WriteText(tmp / "set" / "inter_landmark.csv",
                  "k,observer,landmark,type,x,y,z,qw,qx,qy,qz,d\n0,1,7,distance,,,,,,,,3.6622776601683795\n");
  for (const char* e : {"dr", "drpgo", "rpgo"}) {
    auto r = RunMrloc("estimate " + Q(tmp / "set") + " --estimator " + e + " --out " + Q(tmp / "off.csv"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = RunMrloc("estimate " + Q(tmp / "set") + " --estimator " + e + " --landmarks --out " + Q(tmp / "on.csv"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string summary = test::ReadText(tmp / "on.summary.yaml");
    EXPECT_NE(summary.find("landmarks: true\nlandmark_rows: 1\n"), std::string::npos) << summary;
    EXPECT_NE(test::ReadText(tmp / "off.summary.yaml").find("landmarks: false\nlandmark_rows: 0\n"), std::string::npos);
    // One sighting, distance 0.5 m too long: robot 1 alone (dr) moves 0.25 m away from the landmark
    // (prior and sighting weigh alike); drpgo and rpgo also hold it to robot 2 by the k = 0 pose
    // row, so it moves less.
    const Vec3 off = ReadPoseTable(tmp / "off.csv").at({1, 0}).translation();
    const Vec3 on = ReadPoseTable(tmp / "on.csv").at({1, 0}).translation();
    EXPECT_EQ(off, Vec3::Zero()) << e;
    if (std::string(e) == "dr") EXPECT_NEAR(on.norm(), 0.25, 1e-6);
    else EXPECT_TRUE(on.norm() > 0.1 && on.norm() < 0.25) << e << " " << on.norm();
    EXPECT_NEAR(on.normalized().dot(-Vec3(3, 1, 0).normalized()), 1, 1e-3) << e;
  }
  const auto bad = RunMrloc("batch " + Q(tmp / "set") + " --out " + Q(tmp / "b") + " --variants speed+landmarks");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("optionally with +landmarks"), std::string::npos) << bad.err;
}

TEST(Cli, DrpgoWritesChannelCountsAndConvergenceSummary) {
  test::TempDir tmp;
  test::WriteSimulatedSet(tmp / "set", 3, 20, 4);
  test::WriteText(tmp / "c.yaml", "drpgo:\n  epsilon: 1e-10\n");
  const auto r = RunMrloc("estimate " + Q(tmp / "set") + " --estimator drpgo --config " +
                          Q(tmp / "c.yaml") + " --out " + Q(tmp / "d.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string summary = test::ReadText(tmp / "d.summary.yaml");
  EXPECT_NE(summary.find("    epsilon: 1e-10\n"), std::string::npos) << summary;
  EXPECT_NE(summary.find("terminations:\n  gradient_tolerance: "), std::string::npos) << summary;
  EXPECT_EQ(summary.find("max_iterations: 1\n"), std::string::npos);
  EXPECT_NE(summary.find("channel:"), std::string::npos);
  CsvReader comm(tmp / "d.comm.csv", {"k", "robot", "messages", "numbers"});
  long rows = 0;
  while (comm.Next()) {
    ++rows;
    EXPECT_LE(comm.Int(3), 15 * comm.Int(2));
  }
  EXPECT_GT(rows, 0);
  // The estimates are in the spec's format and cover every robot at every step.
  EXPECT_EQ(ReadPoseTable(tmp / "d.csv").size(), 3u * 21u);
}

// rpgo's and epgo's solver: incremental through the binary: the estimates equal the default
// solver's to the tolerances of tests/estimate/test_incremental_chain.cpp (epgo's LM stops at
// its rounding floor, up to 1.2e-7 away), the values in effect list its thresholds, and a bad
// threshold or an option it cannot serve is a usage error naming the key.
TEST(Cli, IncrementalSolverEqualsTheDefaultSolver) {
  test::TempDir tmp;
  test::WriteSimulatedSet(tmp / "set", 3, 30, 6);
  for (const std::string est : {"rpgo", "epgo"}) {
    test::WriteText(tmp / "lm.yaml", est + ":\n  epsilon: 1e-10\n");
    test::WriteText(tmp / "inc.yaml", est + ":\n  epsilon: 1e-10\n  solver: incremental\n");
    for (const char* c : {"lm", "inc"}) {
      const auto r = RunMrloc("estimate " + Q(tmp / "set") + " --estimator " + est + " --config " +
                              Q(tmp / (std::string(c) + ".yaml")) + " --out " + Q(tmp / (std::string(c) + ".csv")));
      ASSERT_EQ(r.exit_code, 0) << est << ": " << r.err;
    }
    const PoseTable lm = ReadPoseTable(tmp / "lm.csv"), inc = ReadPoseTable(tmp / "inc.csv");
    ASSERT_EQ(lm.size(), 3u * 31u) << est;
    ASSERT_EQ(inc.size(), lm.size()) << est;
    const double tol = est == "rpgo" ? 1e-8 : 5e-7;
    for (const auto& [id, T] : lm) EXPECT_TRUE(inc.at(id).IsApprox(T, tol)) << est << " " << id.k << " " << id.robot;
    const std::string summary = test::ReadText(tmp / "inc.summary.yaml");
    EXPECT_NE(summary.find("    solver: incremental\n"), std::string::npos) << summary;
    EXPECT_NE(summary.find("    relinearize_threshold: 1e-09\n"), std::string::npos) << summary;
    for (const std::string key : {"relinearize_threshold: 0", "pcm: 0.99"}) {
      test::WriteText(tmp / "bad.yaml", est + ":\n  solver: incremental\n  " + key + "\n");
      const auto bad = RunMrloc("estimate " + Q(tmp / "set") + " --estimator " + est + " --config " +
                                Q(tmp / "bad.yaml") + " --out " + Q(tmp / "bad.csv"));
      EXPECT_EQ(bad.exit_code, 2) << est << " " << key;
      EXPECT_NE(bad.err.find(key.substr(0, key.find(':'))), std::string::npos) << bad.err;
    }
  }
}

TEST(Cli, SimulateIsReproduciblePerTrial) {
  test::TempDir tmp;
  const std::string cfg = Q(fs::path(MRLOC_SOURCE_DIR) / "configs/sim/default.yaml");
  ASSERT_EQ(RunMrloc("simulate --config " + cfg + " --trials 3 --seed 42 --out " + Q(tmp / "a")).exit_code, 0);
  ASSERT_EQ(RunMrloc("simulate --config " + cfg + " --trials 1 --seed 42 --out " + Q(tmp / "b")).exit_code, 0);
  // Trial 0 alone equals trial 0 of the larger run; trials differ from each other.
  EXPECT_EQ(test::ReadText(tmp / "a/trial_0000/inter_robot.csv"),
            test::ReadText(tmp / "b/trial_0000/inter_robot.csv"));
  EXPECT_NE(test::ReadText(tmp / "a/trial_0000/inter_robot.csv"),
            test::ReadText(tmp / "a/trial_0001/inter_robot.csv"));
  // One trial alone, by number: the same bytes as in the full run.
  ASSERT_EQ(RunMrloc("simulate --config " + cfg + " --trial 2 --seed 42 --out " + Q(tmp / "c")).exit_code, 0);
  EXPECT_FALSE(fs::exists(tmp / "c/trial_0000"));
  EXPECT_EQ(test::ReadText(tmp / "a/trial_0002/inter_robot.csv"), test::ReadText(tmp / "c/trial_0002/inter_robot.csv"));
  const MeasurementSet s = ReadMeasurementSet(tmp / "a/trial_0002");
  EXPECT_EQ(s.initial.size(), 5u);
  EXPECT_EQ(s.LastStep(), 200);
  ASSERT_TRUE(s.truth.has_value());
  EXPECT_NE(s.meta_yaml->find("seed: " + std::to_string(TrialSeed(42, 2))), std::string::npos);
  EXPECT_NE(test::ReadText(tmp / "a/simulate.yaml").find("robots: 5"), std::string::npos);
  for (const auto& e : fs::directory_iterator(tmp / "a")) {
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  }
}

TEST(Cli, TenRobotsTenThousandStepsDeadReckoningAndProject) {
  SimOptions o;
  o.robots = 10;
  o.steps = 10000;
  o.drop_fraction = 0.9;
  o.both_directions = true;
  const MeasurementSet set = Simulate(o, 99);
  test::TempDir tmp;
  WriteMeasurementSet(tmp / "big", set);
  const auto r = RunMrloc("estimate " + Q(tmp / "big") + " --estimator dr --out " + Q(tmp / "dr.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  DeadReckoning dr;
  const PoseTable expected = RunEstimator(dr, ReadMeasurementSet(tmp / "big")).estimates;
  const PoseTable got = ReadPoseTable(tmp / "dr.csv");
  ASSERT_EQ(got.size(), 10u * 10001u);
  for (const auto& [id, T] : expected) ASSERT_TRUE(got.at(id).IsApprox(T, 1e-13));
  const auto p = RunMrloc("project " + Q(tmp / "big") + " --to bearing --out " + Q(tmp / "b"));
  ASSERT_EQ(p.exit_code, 0) << p.err;
  EXPECT_EQ(ReadMeasurementSet(tmp / "b").inter_robot.size(), set.inter_robot.size());
}

}  // namespace
}  // namespace mrloc
