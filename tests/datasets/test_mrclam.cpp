// mrloc import mrclam on a hand-made excerpt (tests/data/mrclam_excerpt/README.md): barcode
// mapping, the three rows per sighting, step association, interpolated truth, odometry, windows,
// and every robustness count; then mrloc process on the imported run.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "common/test_util.h"
#include "datasets/adapters/mrclam.h"
#include "datasets/io/covariance_io.h"
#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"

namespace mrloc {
namespace {

using test::Q;
using test::ReadText;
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
  // Numbers that must never pass (issue: hardening): a barcode out of int's range or not whole,
  // and a time stamp that makes the run 1e6 steps or longer.
  fs::copy(test::TestData("mrclam_excerpt"), tmp / "big");
  test::WriteText(tmp / "big" / "Barcodes.dat", "# subject barcode\n1 5\n2 1e300\n");
  EXPECT_NE(test::ErrorOf([&] { ImportMrclam(tmp / "big", tmp / "big_out", {}); })
                .find("Barcodes.dat:3: column 2 must be a whole number"),
            std::string::npos);
  test::WriteText(tmp / "big" / "Barcodes.dat", "1 5.5\n");
  EXPECT_NE(test::ErrorOf([&] { ImportMrclam(tmp / "big", tmp / "big_out", {}); }).find("Barcodes.dat:1: column 2"),
            std::string::npos);
}

}  // namespace
}  // namespace mrloc

namespace mrloc {
namespace {

// --noise: every sighting row carries its covariance (σ_r², σ_b²·I₂, and σ_r²ττᵀ + d²σ_b²(I − ττᵀ)
// for the position), and run.yaml the odometry noise model.
TEST(Mrclam, NoiseFileGivesCovariancesToEverySighting) {
  test::TempDir tmp;
  MrclamImportOptions o;
  o.noise.k_wheel = 2e-4;
  o.noise.k_yaw = 5e-3;
  o.noise.robot_range_sigma = 0.1;
  o.noise.robot_bearing_sigma = 0.01;
  o.noise.landmark_range_sigma = 0.2;
  o.noise.landmark_bearing_sigma = 0.02;
  ImportMrclam(test::TestData("mrclam_excerpt"), tmp / "run", o);
  CsvReader r(tmp / "run" / "data" / "relative.csv", {"t", "observer", "target", "type", "x", "y", "z", "qw", "qx", "qy", "qz", "d"});
  ASSERT_TRUE(HasCovarianceColumns(r, 12));
  int rows = 0;
  while (r.Next()) {
    const Measurement z = ReadMeasurementCells(r);
    const Covariance S = ReadCovarianceCells(r, 12, TangentDim(TypeOf(z)));  // checked SPD
    ++rows;
    if (TypeOf(z) == MeasurementType::kDistance) { EXPECT_DOUBLE_EQ(S(0, 0), 0.01); }
    if (TypeOf(z) == MeasurementType::kBearing) { EXPECT_DOUBLE_EQ(S(1, 1), 1e-4); }
    if (const auto* p = std::get_if<PositionMeasurement>(&z)) {
      const Vec3 tau = p->t_ij.normalized();
      EXPECT_NEAR(tau.dot(Eigen::Matrix3d(S) * tau), 0.01, 1e-12);  // the range's variance along τ
    }
  }
  EXPECT_GT(rows, 0);
  const std::string run = test::ReadText(tmp / "run" / "run.yaml");
  EXPECT_NE(run.find("k_wheel: 2e-04"), std::string::npos) << run;
  EXPECT_NE(test::ReadText(tmp / "run" / "data" / "landmark_relative.csv").find("cov_x_x"), std::string::npos);
}

}  // namespace
}  // namespace mrloc
