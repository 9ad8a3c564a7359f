// CLI tests of the modules' commands through the real binary: evaluate, project, the readers'
// exit codes, and MR.CLAM import then process. The library behaviour is tested in each module's
// own tests (tests/<module>/), which link only their module.
#include <gtest/gtest.h>

#include <algorithm>

#include "common/bad_sets.h"
#include "common/projection.h"
#include "common/test_util.h"
#include "datasets/adapters/mrclam.h"
#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"
#include "datasets/sim/simulator.h"
#include "evaluate/errors.h"

namespace mrloc {
namespace {

namespace fs = std::filesystem;
using test::BadCases;
using test::BadInput;
using test::Q;
using test::ReadText;
using test::RunMrloc;
using test::TempDir;

using test::ExpectMatchesTruth;
using test::NoiseFree;

class ProjectTo : public ::testing::TestWithParam<MeasurementType> {};

TEST_P(ProjectTo, IsExactThroughTheCli) {
  test::TempDir tmp;
  WriteMeasurementSet(tmp / "in", NoiseFree());
  const std::string to(ToString(GetParam()));
  const auto r = test::RunMrloc("project " + test::Q(tmp / "in") + " --to " + to + " --out " +
                                test::Q(tmp / "out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const MeasurementSet p = ReadMeasurementSet(tmp / "out");
  for (const auto& row : p.inter_robot) ExpectMatchesTruth(row, *p.truth, 1e-12);
  // The other files are copied byte for byte.
  for (const char* f : {"initial.csv", "inter_time.csv", "truth.csv", "meta.yaml"}) {
    EXPECT_EQ(test::ReadText(tmp / "in" / f), test::ReadText(tmp / "out" / f)) << f;
  }
}

INSTANTIATE_TEST_SUITE_P(Types, ProjectTo,
                         ::testing::Values(MeasurementType::kOrientation, MeasurementType::kPosition,
                                           MeasurementType::kBearing, MeasurementType::kDistance),
                         [](const auto& p) { return std::string(ToString(p.param)); });

TEST_P(BadInput, CliExitsWithCode2AndOneLineAndWritesNothing) {
  const fs::path out = tmp_ / "est.csv";
  const auto r = test::RunMrloc("estimate " + test::Q(dir()) + " --estimator dr --out " + test::Q(out));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(GetParam().message), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(out));
  const auto p = test::RunMrloc("project " + test::Q(dir()) + " --to distance --out " + test::Q(tmp_ / "p"));
  EXPECT_EQ(p.exit_code, 2);
  EXPECT_NE(p.err.find(GetParam().message), std::string::npos) << p.err;
}

TEST(MeasurementIo, MissingDirectory) {
  EXPECT_THROW(ReadMeasurementSet("/nonexistent/mrloc/set"), InputError);
  const auto r = test::RunMrloc("estimate /nonexistent/mrloc/set --estimator dr --out /tmp/x.csv");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/nonexistent/mrloc/set: measurement set directory not found"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(Cases, BadInput, ::testing::ValuesIn(BadCases()),
                         [](const auto& p) { return p.param.name; });

TEST(EvaluateCli, WritesErrorsSummaryAndMarkdown) {
  test::TempDir tmp;
  const auto d = [](const char* f) { return test::Q(test::TestData(std::string("evaluate/") + f)); };
  const auto r = test::RunMrloc("evaluate --truth " + d("truth.csv") + " --estimates " +
                                d("trial1.csv") + " " + d("trial2.csv") + " " + d("trial3.csv") +
                                " --out " + test::Q(tmp / "e") + " --label dr --steps 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("trial3.csv: 1 estimate rows have no truth row"), std::string::npos) << r.err;
  // stdout is the Markdown table; its robot-1 row at k = 1 has the hand-computed numbers.
  EXPECT_NE(r.out.find("| dr | 1 | 1 | 3 | 1 | 1.414 | 1.528 | 0 |"), std::string::npos) << r.out;
  EXPECT_EQ(r.out, test::ReadText(tmp / "e" / "summary.md"));

  CsvReader summary(tmp / "e" / "summary.csv", {"k", "robot", "n", "bias", "std", "rms"});
  int rows = 0;
  while (summary.Next()) {
    ++rows;
    if (summary.Int(0) == 1 && summary.Int(1) == 1) {
      EXPECT_EQ(summary.Int(2), 3);
      EXPECT_NEAR(summary.Double(3), 1.0, 1e-15);
      EXPECT_NEAR(summary.Double(4), std::sqrt(2.0), 1e-15);
      EXPECT_NEAR(summary.Double(5), std::sqrt(7.0 / 3), 1e-15);
    }
  }
  EXPECT_EQ(rows, 4);
  CsvReader errors(tmp / "e" / "errors.csv", {"trial", "k", "robot", "ex", "ey", "ez", "e_pos", "e_rot"});
  int erows = 0;
  while (errors.Next()) ++erows;
  EXPECT_EQ(erows, 12);
  EXPECT_NE(test::ReadText(tmp / "e" / "evaluate.yaml").find("estimates_without_truth: 1"),
            std::string::npos);
}

TEST(EvaluateCli, PairedTruthsAndMismatchedCounts) {
  test::TempDir tmp;
  const std::string t = test::Q(test::TestData("evaluate/truth.csv"));
  const std::string e = test::Q(test::TestData("evaluate/trial1.csv"));
  auto ok = test::RunMrloc("evaluate --truth " + t + " " + t + " --estimates " + e + " " + e +
                           " --out " + test::Q(tmp / "a"));
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  auto bad = test::RunMrloc("evaluate --truth " + t + " " + t + " --estimates " + e + " " + e +
                            " " + e + " --out " + test::Q(tmp / "b"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("one --truth for all estimates files, or one per estimates file"),
            std::string::npos) << bad.err;
}

TEST(Mrclam, ImportedRunProcesses) {
  TempDir tmp;
  auto r = RunMrloc("import mrclam " + Q(test::TestData("mrclam_excerpt")) + " --out " + Q(tmp / "run") + " --window 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("1 odometry rows with a duplicate time"), std::string::npos) << r.err;
  r = RunMrloc("process " + Q(tmp / "run") + " --out " + Q(tmp / "out") + " --estimators dr,drpgo --variants distance,bearing,position");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Robot 2's truth ends at 101.9 s: steps 10..15 have none, counted.
  EXPECT_NE(r.err.find("robot 2 has no truth at 6 of 16 steps"), std::string::npos) << r.err;
  const MeasurementSet set = ReadMeasurementSet(tmp / "out" / "measurements" / "distance");
  ASSERT_EQ(set.inter_robot.size(), 2u);
  EXPECT_EQ(set.inter_robot[0].k, 2);   // 100.31 s → step 2 (100.4 s), within dt/2
  EXPECT_EQ(set.inter_robot[1].k, 12);  // 102.45 s → step 12
  EXPECT_EQ(std::get<DistanceMeasurement>(set.inter_robot[0].z).d_ij, 2.0);
  // Odometry integrated exactly (straight, 0.1 m/s): 2 cm per step; truth interpolated from 0.07 s samples.
  for (const auto& row : set.inter_time)
    if (row.robot == 1) {
      EXPECT_NEAR(row.T_prev_curr.translation().x(), 0.02, 1e-12);
    }
  EXPECT_NEAR(set.truth->at({1, 7}).translation().x(), 0.14, 1e-9);
  EXPECT_NEAR(set.truth->at({2, 9}).translation().y(), 1.0, 1e-9);
  EXPECT_EQ(set.truth->count({2, 10}), 0u);
  // The landmark map and the sighting at 100.9 s → step 5 (101.0 s), in every variant's set; only
  // a landmark variant's estimators use it.
  ASSERT_EQ(set.landmarks.size(), 1u);
  EXPECT_EQ(set.landmarks.at(6), Vec3(1, 2, 0));
  EXPECT_TRUE(set.landmark_rows.empty());  // the distance variant drops landmark rows
  const MeasurementSet full = ReadMeasurementSet(tmp / "out" / "measurements" / "pose");
  ASSERT_EQ(full.landmark_rows.size(), 3u);
  EXPECT_EQ(full.landmark_rows[0].k, 5);
  EXPECT_EQ(full.landmark_rows[0].observer, 1);
  EXPECT_EQ(full.landmark_rows[0].p_0l, Vec3(1, 2, 0));
  // Windows are trials for batch.
  r = RunMrloc("batch " + Q(tmp / "run" / "windows" / "w_0000") + " " + Q(tmp / "run" / "windows" / "w_0001") + " --out " +
               Q(tmp / "batch") + " --estimators dr --variants distance --bootstrap 0");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(tmp / "batch" / "runs" / "w_0001" / "distance" / "dr.csv"));
  // Landmark variants: window 0 has the sighting at step 5.
  r = RunMrloc("batch " + Q(tmp / "run" / "windows" / "w_0000") + " --out " + Q(tmp / "batch2") +
               " --estimators dr,drpgo,rpgo --variants landmarks,distance+landmarks --bootstrap 0");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* v : {"landmarks", "distance+landmarks"})
    for (const char* e : {"dr", "drpgo", "rpgo"})
      EXPECT_TRUE(fs::exists(tmp / "batch2" / "runs" / "w_0000" / v / (std::string(e) + ".csv"))) << v << " " << e;
  EXPECT_NE(ReadText(tmp / "batch2" / "robots.md").find("| landmarks/dr | 1 |"), std::string::npos);
}

// Issue 12, defects 3 and 4 (tests/data/mrclam_quirks/README.md): rows whose time steps back are
// counted drops with FILE:LINE, not an error; a robot without ground truth is imported but is no
// robot of the run, and the others are estimated and scored.
TEST(Mrclam, OutOfOrderRowsAndARobotWithoutTruth) {
  TempDir tmp;
  const fs::path ds = test::TestData("mrclam_quirks");
  const MrclamImportReport r = ImportMrclam(ds, tmp / "run", {});
  EXPECT_EQ(r.robots, 3);
  EXPECT_EQ(r.out_of_order_rows, 2);
  ASSERT_EQ(r.out_of_order.size(), 2u);
  EXPECT_EQ(r.out_of_order[0], (ds / "Robot1_Odometry.dat").string() + ":5: time 100.45 s is out of order (row dropped)");
  EXPECT_EQ(r.out_of_order[1], (ds / "Robot2_Odometry.dat").string() + ":15: time 100.25 s is out of order (row dropped)");
  // The kept rows are those of the clean excerpt: robot 1's odometry starts at 100.0.
  EXPECT_EQ(ReadText(tmp / "run/data/robots/1/odometry.csv").rfind("t,v,omega\n100,0.1,0\n", 0), 0u);
  EXPECT_EQ(r.robots_without_truth, std::vector<int>{3});
  const std::string yaml = ReadText(tmp / "run/import.yaml");
  EXPECT_NE(yaml.find("out_of_order_rows: 2\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("robots_without_truth: [3]\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("Robot1_Odometry.dat:5: time 100.45 s"), std::string::npos) << yaml;
  EXPECT_TRUE(fs::exists(tmp / "run/data/robots/3/odometry.csv"));  // imported all the same
  const std::string run = ReadText(tmp / "run/run.yaml");
  EXPECT_EQ(run.find("id: 3"), std::string::npos) << run;
  // The run processes and scores robots 1 and 2; robot 3's sighting is counted, not used.
  const auto p = RunMrloc("process " + Q(tmp / "run") + " --out " + Q(tmp / "out") + " --estimators dr,drpgo -q");
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const std::string report = ReadText(tmp / "out/report.md");
  EXPECT_NE(report.find("not in the run"), std::string::npos) << report;
  EXPECT_NE(report.find("| robot 1 final (m) | robot 1 mean (m) | robot 2 final (m)"), std::string::npos) << report;
  // Too many rows out of order: the file is more likely misread than faulty.
  fs::copy(ds, tmp / "bad");
  std::string odo = ReadText(ds / "Robot1_Odometry.dat");
  odo += "99.0 0.1 0.0\n98.0 0.1 0.0\n97.0 0.1 0.0\n";
  test::WriteText(tmp / "bad" / "Robot1_Odometry.dat", odo);
  try {
    ImportMrclam(tmp / "bad", tmp / "bad_out", {});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("8 of 36 rows are out of time order"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mrloc

namespace mrloc {
namespace {

// Weighted rpgo through the CLI: the estimates carry covariance columns, and evaluate then
// writes nees.csv with the χ² bounds (docs/formats.md §3–4).
TEST(EvaluateCli, WeightedEstimatesCarryCovariancesAndGetNees) {
  TempDir tmp;
  SimOptions o;
  o.robots = 3;
  o.steps = 8;
  WriteMeasurementSet(tmp / "set", Simulate(o, 2));
  test::WriteText(tmp / "w.yaml", "rpgo:\n  weighting: covariance\n");
  auto r = RunMrloc("estimate " + Q(tmp / "set") + " --estimator rpgo --config " + Q(tmp / "w.yaml") + " --out " +
                    Q(tmp / "e.csv") + " -q");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(ReadText(tmp / "e.csv").find(",cov_rz_rz\n"), std::string::npos);
  CovarianceTable cov;
  const PoseTable est = ReadPoseTable(tmp / "e.csv", &cov);
  EXPECT_EQ(cov.size(), est.size());
  r = RunMrloc("evaluate --truth " + Q(tmp / "set" / "truth.csv") + " --estimates " + Q(tmp / "e.csv") + " --out " +
               Q(tmp / "ev") + " -q");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string nees = ReadText(tmp / "ev" / "nees.csv");
  EXPECT_EQ(nees.rfind("k,robot,n,nees,nees_lo,nees_hi,", 0), 0u) << nees;
  EXPECT_NE(nees.find("\nall,1,1,"), std::string::npos) << nees;  // one trial: the bounds of one step
  // Unweighted estimates have no covariance, and evaluate writes no nees.csv.
  r = RunMrloc("estimate " + Q(tmp / "set") + " --estimator rpgo --out " + Q(tmp / "u.csv") + " -q");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(ReadText(tmp / "u.csv").find("cov_"), std::string::npos);
  r = RunMrloc("evaluate --truth " + Q(tmp / "set" / "truth.csv") + " --estimates " + Q(tmp / "u.csv") + " --out " +
               Q(tmp / "eu") + " -q");
  EXPECT_FALSE(std::filesystem::exists(tmp / "eu" / "nees.csv"));
}

}  // namespace
}  // namespace mrloc

namespace mrloc {
namespace {

TEST(CrlbCli, WritesTheBoundPerStepAndNeedsCovariances) {
  TempDir tmp;
  SimOptions o;
  o.robots = 2;
  o.steps = 6;
  WriteMeasurementSet(tmp / "set", Simulate(o, 3));
  auto r = RunMrloc("crlb " + Q(tmp / "set") + " --out " + Q(tmp / "b.csv") + " -q");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string csv = ReadText(tmp / "b.csv");
  EXPECT_EQ(csv.rfind("k,robot,position,orientation,cov_x_x,", 0), 0u);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 2 * 7);
  // Without covariances there is no bound: one line, exit 2.
  test::CopyDir(test::TestData("tiny"), tmp / "tiny");
  r = RunMrloc("crlb " + Q(tmp / "tiny") + " --out " + Q(tmp / "t.csv"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("has none"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace mrloc

namespace mrloc {
namespace {

// A batch of trials with covariances writes the filtering CRLB of the table robot (crlb.csv, and
// a line on std.png); without covariances, none.
TEST(BatchCli, CrlbOfTrialsWithCovariances) {
  TempDir tmp;
  SimOptions o;
  o.robots = 2;
  o.steps = 6;
  for (int t = 0; t < 2; ++t) WriteMeasurementSet(tmp / ("t" + std::to_string(t)), Simulate(o, 10 + t));
  auto r = RunMrloc("batch " + Q(tmp / "t0") + " " + Q(tmp / "t1") + " --out " + Q(tmp / "b") + " --estimators dr -q");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  CsvReader c(tmp / "b" / "crlb.csv", {"k", "robot", "position"});
  std::vector<double> bound;
  while (c.Next()) bound.push_back(c.Double(2));
  ASSERT_EQ(bound.size(), 7u);  // steps 0..6 of robot 1
  EXPECT_NEAR(bound[0], std::sqrt(3.0) * 1e-6, 1e-9);  // the known initial pose (known_prior_sigma)
  for (double b : bound) EXPECT_GT(b, 0);
  EXPECT_GT(bound[6], 100 * bound[0]);  // odometry noise accumulates
  o.odom_rot_sigma = 0;  // a zero variance: the sim writes no covariances
  WriteMeasurementSet(tmp / "n", Simulate(o, 3));
  r = RunMrloc("batch " + Q(tmp / "n") + " --out " + Q(tmp / "bn") + " --estimators dr -q");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "bn" / "crlb.csv"));
}

}  // namespace
}  // namespace mrloc
