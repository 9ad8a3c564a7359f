// mrloc import mrclam on a hand-made excerpt (tests/data/mrclam_excerpt/README.md): barcode
// mapping, the three rows per sighting, step association, interpolated truth, odometry, windows,
// and every robustness count; then mrloc process on the imported run.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "common/test_util.h"
#include "datasets/adapters/mrclam.h"
#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"

namespace mrloc {
namespace {

using test::Q;
using test::ReadText;
using test::RunMrloc;
using test::TempDir;
namespace fs = std::filesystem;

TEST(Mrclam, ImportCountsAndRows) {
  TempDir tmp;
  MrclamImportOptions o;
  o.window = 1.0;
  const MrclamImportReport r = ImportMrclam(test::TestData("mrclam_excerpt"), tmp / "run", o);
  EXPECT_EQ(r.robots, 2);
  EXPECT_DOUBLE_EQ(r.t_start, 100.0);
  EXPECT_EQ(r.steps, 16);  // 100.0 .. 103.0 every 0.2 s
  EXPECT_EQ(r.odometry_rows, 62);
  EXPECT_EQ(r.odometry_duplicates, 1);
  EXPECT_EQ(r.robot_sightings, 2);
  EXPECT_EQ(r.landmark_sightings, 1);
  EXPECT_EQ(r.unknown_barcodes, 1);
  EXPECT_EQ(r.self_sightings, 1);
  EXPECT_EQ(r.sightings_without_truth, 1);  // robot 2 at 102.45 s
  EXPECT_EQ(r.windows, 3);
  EXPECT_EQ(r.windows_dropped_robots, 1);   // robot 2 in the window from 102 s
  bool missing_file_warned = false;
  for (const auto& w : r.warnings) missing_file_warned |= w.find("no Robot2_Measurement.dat") != std::string::npos;
  EXPECT_TRUE(missing_file_warned);
  // A sighting: distance, bearing and position rows; bearing π/6 at 2 m → (√3, 1, 0).
  CsvReader rel(tmp / "run" / "data" / "relative.csv",
                {"t", "observer", "target", "type", "x", "y", "z", "qw", "qx", "qy", "qz", "d"});
  ASSERT_TRUE(rel.Next());
  EXPECT_EQ(rel.Str(3), "distance");
  EXPECT_EQ(rel.Int(1), 1);
  EXPECT_EQ(rel.Int(2), 2);  // barcode 14 → subject 2
  EXPECT_EQ(rel.Double(11), 2.0);
  ASSERT_TRUE(rel.Next());
  EXPECT_EQ(rel.Str(3), "bearing");
  EXPECT_NEAR(rel.Double(4), std::sqrt(3.0) / 2, 1e-9);
  EXPECT_NEAR(rel.Double(5), 0.5, 1e-9);
  ASSERT_TRUE(rel.Next());
  EXPECT_EQ(rel.Str(3), "position");
  EXPECT_NEAR(rel.Double(4), std::sqrt(3.0), 1e-9);
  EXPECT_NEAR(rel.Double(5), 1.0, 1e-9);
  // Landmark 6 (barcode 63) at (1, 2); seen at 2.236 m, bearing 1.107 rad: the same three rows.
  EXPECT_EQ(ReadText(tmp / "run" / "data" / "landmarks.csv"), "landmark,x,y,z\n6,1,2,0\n");
  CsvReader lr(tmp / "run" / "data" / "landmark_relative.csv",
               {"t", "observer", "landmark", "type", "x", "y", "z", "qw", "qx", "qy", "qz", "d"});
  ASSERT_TRUE(lr.Next());
  EXPECT_EQ(lr.Str(3), "distance");
  EXPECT_EQ(lr.Int(2), 6);
  EXPECT_EQ(lr.Double(11), 2.236);
  ASSERT_TRUE(lr.Next());
  EXPECT_NEAR(lr.Double(4), std::cos(1.107), 1e-12);
  ASSERT_TRUE(lr.Next());
  EXPECT_EQ(lr.Str(3), "position");
  EXPECT_NEAR(lr.Double(4), 2.236 * std::cos(1.107), 1e-12);  // 1.0000
  EXPECT_NEAR(lr.Double(5), 2.236 * std::sin(1.107), 1e-12);  // 2.0000
  EXPECT_FALSE(lr.Next());
  // The last window leaves robot 2 out.
  const std::string w2 = ReadText(tmp / "run" / "windows" / "w_0002" / "run.yaml");
  EXPECT_NE(w2.find("t0: 102"), std::string::npos) << w2;
  EXPECT_EQ(w2.find("id: 2"), std::string::npos) << w2;
  EXPECT_NE(ReadText(tmp / "run" / "import.yaml").find("1 sightings of unknown barcodes"), std::string::npos);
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

TEST(Mrclam, BadDatasets) {
  TempDir tmp;
  EXPECT_THROW(ImportMrclam(tmp.path(), tmp / "out", {}), InputError);  // no Robot1_Odometry.dat
  fs::copy(test::TestData("mrclam_excerpt"), tmp / "ds");
  test::WriteText(tmp / "ds" / "Robot1_Measurement.dat", "# x\n100.0 14 2.0\n");
  try {
    ImportMrclam(tmp / "ds", tmp / "out", {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_NE(std::string(e.what()).find("Robot1_Measurement.dat:2: expected 4 numbers"), std::string::npos) << e.what();
  }
  // A file cut short while recording (last line incomplete, no newline): dropped and counted.
  fs::copy(test::TestData("mrclam_excerpt"), tmp / "cut");
  {
    std::ofstream f(tmp / "cut" / "Robot1_Odometry.dat", std::ios::app);
    f << "103.5 0.1";
  }
  const MrclamImportReport cut = ImportMrclam(tmp / "cut", tmp / "cut_out", {});
  EXPECT_EQ(cut.truncated_lines, 1);
  EXPECT_EQ(cut.odometry_rows, 62);
  // Without Landmark_Groundtruth.dat (an incomplete dataset): a warning, the sighting counted.
  fs::copy(test::TestData("mrclam_excerpt"), tmp / "nolm");
  fs::remove(tmp / "nolm" / "Landmark_Groundtruth.dat");
  const MrclamImportReport nolm = ImportMrclam(tmp / "nolm", tmp / "nolm_out", {});
  EXPECT_EQ(nolm.landmark_sightings, 0);
  EXPECT_EQ(nolm.landmarks_without_position, 1);
  EXPECT_EQ(nolm.unknown_barcodes, 1);  // barcode 99 as before
  bool warned = false;
  for (const auto& w : nolm.warnings) warned |= w.find("no Landmark_Groundtruth.dat") != std::string::npos;
  EXPECT_TRUE(warned);
  EXPECT_EQ(test::ReadText(tmp / "nolm_out" / "data" / "landmarks.csv"), "landmark,x,y,z\n");
  MrclamImportOptions bad;
  bad.window = 0.1;
  EXPECT_THROW(ImportMrclam(test::TestData("mrclam_excerpt"), tmp / "out", bad), UsageError);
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
