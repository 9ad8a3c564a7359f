// mrloc process end to end on a tiny rendered run with known truth (datasets/sim/recorded_run):
// relative poses, inter-time poses, overhead truth and final errors within stated tolerances;
// the cache; ground truth from a file; a run without images; bad and partial runs.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "common/tiny_run.h"
#include "common/test_util.h"
#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"
#include "datasets/sim/recorded_run.h"

namespace mrloc {
namespace {

using test::Q;
using test::ReadText;
using test::RunMrloc;
using test::TempDir;
using test::WriteText;
namespace fs = std::filesystem;

using test::TinyRun;

void Replace(const fs::path& file, const std::string& from, const std::string& to) {
  std::string s = ReadText(file);
  const auto pos = s.find(from);
  ASSERT_NE(pos, std::string::npos) << from;
  s.replace(pos, from.size(), to);
  WriteText(file, s);
}

class ProcessTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    SimulateRecordedRun(TinyRun(), 42, run());
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path run() { return dir_->path() / "run"; }
  // A fresh copy of the run to edit.
  static fs::path Copy(const std::string& name) {
    const fs::path d = dir_->path() / name;
    fs::remove_all(d);
    fs::copy(run(), d, fs::copy_options::recursive);
    return d;
  }
  static TempDir* dir_;
};
TempDir* ProcessTest::dir_ = nullptr;

TEST_F(ProcessTest, FullChainAgainstKnownTruth) {
  const fs::path out = dir_->path() / "out";
  const auto r = RunMrloc("process " + Q(run()) + " --out " + Q(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("| drpgo | bearing |"), std::string::npos) << r.out;
  const PoseTable exact = ReadPoseTable(run() / "sim" / "truth.csv");
  const MeasurementSet set = ReadMeasurementSet(out / "measurements" / "pose");
  EXPECT_EQ(set.LastStep(), 10);
  // Relative poses: within 3 % of the distance and 3° (320×240 camera, 1.5 m, σ = 2).
  ASSERT_GE(set.inter_robot.size(), 10u);
  for (const auto& row : set.inter_robot) {
    const SE3 truth = exact.at({row.observer, row.k}).Inverse() * exact.at({row.target, row.k});
    const SE3& z = std::get<PoseMeasurement>(row.z).T_ij;
    EXPECT_LT((z.translation() - truth.translation()).norm(), 0.03 * truth.translation().norm()) << row.k;
    EXPECT_LT((z.rotation().Inverse() * truth.rotation()).Angle(), 3 * M_PI / 180) << row.k;
  }
  // Inter-time poses from the encoders: within 5 mm and 0.03 rad per 0.2 s step. A tick is
  // 1.2 mm, so quantisation alone moves the heading by up to ±0.006 rad, and slip adds
  // σ ≈ 0.007 rad; ±1 % wheel radius adds 0.4 mm.
  for (const auto& row : set.inter_time) {
    const SE3 truth = exact.at({row.robot, row.k - 1}).Inverse() * exact.at({row.robot, row.k});
    EXPECT_LT((row.T_prev_curr.translation() - truth.translation()).norm(), 0.005) << row.k;
    EXPECT_LT((row.T_prev_curr.rotation().Inverse() * truth.rotation()).Angle(), 0.03) << row.k;
  }
  // Overhead ground truth: within 1 cm of the exact poses at every step.
  ASSERT_TRUE(set.truth.has_value());
  EXPECT_EQ(set.truth->size(), 22u);
  for (const auto& [id, T] : *set.truth) EXPECT_LT((T.translation() - exact.at(id).translation()).norm(), 0.01);
  // Final errors of every estimate below 10 cm (the run is 0.4 m long).
  CsvReader e(out / "errors.csv", {"variant", "estimator", "k", "robot", "ex", "ey", "ez", "e_pos", "e_rot"});
  int n = 0;
  while (e.Next()) {
    if (e.Int(2) == 10) {
      EXPECT_LT(e.Double(7), 0.1) << e.Str(0) << " " << e.Str(1);
    }
    ++n;
  }
  EXPECT_EQ(n, 11 * 22);  // dr + 5 variants × (drpgo, rpgo), 11 steps × 2 robots
  EXPECT_TRUE(fs::exists(out / "paths.png"));
  EXPECT_NE(ReadText(out / "report.md").find("## Warnings (0)"), std::string::npos);
  EXPECT_NE(ReadText(out / "process.yaml").find("drpgo:"), std::string::npos);
  // Again: every stage from the cache.
  const auto again = RunMrloc("process " + Q(run()) + " --out " + Q(out));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  for (const char* stage : {"odometry (cached)", "detect robot 1 (cached)", "ground truth (overhead) (cached)",
                            "measurement set and projections (cached)", "(cached)\nmrloc process: evaluation"})
    EXPECT_NE(again.err.find(stage), std::string::npos) << stage << "\n" << again.err;
  EXPECT_EQ(again.out, r.out);
}

TEST_F(ProcessTest, TruthFromFileAndRunWithoutImages) {
  // Ground truth from a motion-capture-like file (t,robot,x,y,heading) instead of overhead images.
  const fs::path d = Copy("gtfile");
  const PoseTable exact = ReadPoseTable(d / "sim" / "truth.csv");
  std::string gt = "t,robot,x,y,heading\n";
  for (const auto& [id, T] : exact) {
    const Mat3 R = T.rotation().matrix();
    // Samples halfway between steps too: interpolation.
    gt += FormatDouble(0.2 * id.k) + "," + std::to_string(id.robot) + "," + FormatDouble(T.translation().x()) + "," +
          FormatDouble(T.translation().y()) + "," + FormatDouble(std::atan2(R(1, 0), R(0, 0))) + "\n";
  }
  WriteText(d / "mocap.csv", gt);
  Replace(d / "run.yaml", "  source: overhead\n", "  source: file\n  file: mocap.csv\n");
  Replace(d / "run.yaml", "  camera: calib/overhead_cam.yaml\n  pose: calib/overhead.yaml\n  images: overhead/images.csv\n", "");
  const auto r = RunMrloc("process " + Q(d) + " --out " + Q(d / "out") + " --estimators dr,drpgo");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const MeasurementSet set = ReadMeasurementSet(d / "out" / "measurements" / "pose");
  for (const auto& [id, T] : *set.truth) EXPECT_LT((T.translation() - exact.at(id).translation()).norm(), 1e-9);

  // No images at all: the relative measurements shipped precomputed (t, ...), as range/bearing
  // datasets do.
  const fs::path n = Copy("noimages");
  std::string rel = "t,observer,target,type,x,y,z,qw,qx,qy,qz,d\n";
  for (const auto& row : set.inter_robot) {
    const SE3 T = exact.at({row.observer, row.k}).Inverse() * exact.at({row.target, row.k});
    rel += FormatDouble(0.2 * row.k + 0.003) + "," + std::to_string(row.observer) + "," + std::to_string(row.target) +
           ",distance,,,,,,,," + FormatDouble(T.translation().norm()) + "\n";
  }
  rel += "0.1,1,2,distance,,,,,,,,1.5\n";  // between steps: counted, not used
  WriteText(n / "relative.csv", rel);
  std::string y = ReadText(n / "run.yaml");
  y = std::regex_replace(y, std::regex("    camera: calib/onboard_cam.yaml\n    images: robots/[0-9]/images.csv\n"), "");
  y = std::regex_replace(y, std::regex("  targets: calib/targets.yaml\n"), "  targets: calib/targets.yaml\n  relative: relative.csv\n");
  WriteText(n / "run.yaml", y);
  const auto r2 = RunMrloc("process " + Q(n) + " --out " + Q(n / "out") + " --estimators dr,drpgo --variants distance");
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  EXPECT_NE(r2.err.find("1 measurement(s) more than 0.05 s from a step"), std::string::npos) << r2.err;
  const MeasurementSet s2 = ReadMeasurementSet(n / "out" / "measurements" / "pose");
  EXPECT_EQ(s2.inter_robot.size(), set.inter_robot.size());
  EXPECT_EQ(TypeOf(s2.inter_robot[0].z), MeasurementType::kDistance);
  // relative.csv cells are checked as inter_robot.csv's: a bearing that is not a unit vector.
  WriteText(n / "relative.csv", "t,observer,target,type,x,y,z,qw,qx,qy,qz,d\n0.003,1,2,bearing,2,0,0,,,,,\n");
  const auto r3 = RunMrloc("process " + Q(n) + " --out " + Q(n / "out3") + " --estimators dr --variants bearing");
  EXPECT_EQ(r3.exit_code, 2);
  EXPECT_NE(r3.err.find("relative.csv:2: bearing (x,y,z) has norm 2, not 1"), std::string::npos) << r3.err;
}

TEST_F(ProcessTest, BadAndPartialRuns) {
  // A missing stream.
  fs::path d = Copy("missing");
  fs::remove(d / "robots" / "2" / "odometry.csv");
  auto r = RunMrloc("process " + Q(d) + " --out " + Q(d / "out"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("robot 2 odometry"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not found"), std::string::npos) << r.err;
  // Timestamps going backwards.
  d = Copy("backwards");
  {
    std::string s = ReadText(d / "robots" / "1" / "odometry.csv");
    std::vector<std::string> lines;
    std::istringstream in(s);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    std::swap(lines[10], lines[11]);
    std::string o;
    for (const auto& l : lines) o += l + "\n";
    WriteText(d / "robots" / "1" / "odometry.csv", o);
  }
  r = RunMrloc("process " + Q(d) + " --out " + Q(d / "out"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("odometry.csv:12: time"), std::string::npos) << r.err;
  // One line says what and where (after the stage progress lines).
  EXPECT_EQ(r.err.find("mrloc: error:"), r.err.rfind("mrloc: error:")) << r.err;
  EXPECT_EQ(r.err.back(), '\n');
  EXPECT_EQ(r.err.find('\n', r.err.find("mrloc: error:")), r.err.size() - 1) << r.err;
  // A gap of seconds in the odometry, a corrupt image, and a robot that is never seen.
  d = Copy("partial");
  {
    std::string s = ReadText(d / "robots" / "1" / "odometry.csv"), o;
    std::istringstream in(s);
    for (std::string l; std::getline(in, l);) {
      const double t = l[0] == 't' ? -1 : std::stod(l.substr(0, l.find(',')));
      if (t < 0.45 || t > 1.55) o += l + "\n";
    }
    WriteText(d / "robots" / "1" / "odometry.csv", o);
  }
  WriteText(d / "robots" / "2" / "images" / "00000.png", "not an image");
  WriteText(d / "robots" / "1" / "images.csv", "t,file\n");
  WriteText(d / "robots" / "2" / "images.csv", "t,file\n0,images/00000.png\n");
  r = RunMrloc("process " + Q(d) + " --out " + Q(d / "out") + " --estimators dr");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("robot 1: odometry gap of"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("00000.png: not a readable"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("robot 1 is never seen"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("robot 2 is never seen"), std::string::npos) << r.err;
  EXPECT_NE(ReadText(d / "out" / "report.md").find("## Warnings (4)"), std::string::npos) << ReadText(d / "out" / "report.md");
  // A camera file for another image size.
  d = Copy("wrongcam");
  Replace(d / "calib" / "onboard_cam.yaml", "image_width: 320", "image_width: 640");
  r = RunMrloc("process " + Q(d) + " --out " + Q(d / "out"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("onboard_cam.yaml: is for 640x240 images, but"), std::string::npos) << r.err;
  // A bad run.yaml key, with its line.
  d = Copy("badkey");
  Replace(d / "run.yaml", "  dt: 0.2", "  dt: 0.2\n  polling: 5");
  r = RunMrloc("process " + Q(d) + " --out " + Q(d / "out"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("run.yaml:4: unknown key 'polling'"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace mrloc

namespace mrloc {
namespace {

// mrloc batch over recorded run directories (processed first), then mrloc tables.
TEST_F(ProcessTest, BatchOverRunsAndTables) {
  const fs::path a = Copy("trial_a");
  const fs::path b = dir_->path() / "trial_b";
  SimulateRecordedRun(TinyRun(), 43, b);
  const fs::path out = dir_->path() / "batch";
  const auto r = RunMrloc("batch " + Q(a) + " " + Q(b) + " --out " + Q(out) + " --estimators dr,drpgo --bootstrap 50");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The five measurement types, each with dr and drpgo.
  for (const char* v : {"pose", "orientation", "position", "bearing", "distance"})
    for (const char* e : {"dr", "drpgo"}) EXPECT_TRUE(fs::exists(out / "runs" / "trial_a" / v / (std::string(e) + ".csv"))) << v << e;
  EXPECT_TRUE(fs::exists(out / "sets" / "trial_b" / "truth.csv"));
  EXPECT_NE(r.out.find("| distance/drpgo | 10 | 2 |"), std::string::npos) << r.out;
  for (const char* f : {"summary.csv", "summary.md", "summary.tex", "bias.png", "std.png", "trials.csv", "robots.csv", "robots.md"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_NE(ReadText(out / "summary.tex").find("\\begin{tabular}"), std::string::npos);
  // Per robot: final and mean error, 2 trials each; dead reckoning's rows agree across variants.
  CsvReader rb(out / "robots.csv", {"variant", "estimator", "robot", "n", "final", "final_lo", "final_hi", "mean", "mean_lo", "mean_hi"});
  std::map<std::string, std::string> dr_rows;
  int rows = 0;
  while (rb.Next()) {
    EXPECT_EQ(rb.Int(3), 2);
    EXPECT_LE(rb.Double(5), rb.Double(4));
    EXPECT_GE(rb.Double(6), rb.Double(4));
    EXPECT_LE(rb.Double(7), rb.Double(4) + 1e-12);  // the mean over steps of a growing error is below its final value
    if (rb.Str(1) == "dr") dr_rows[std::to_string(rb.Int(2))] += std::string(rb.Str(4)) + "," + std::string(rb.Str(5)) + ";";
    ++rows;
  }
  EXPECT_EQ(rows, 5 * 2 * 2);  // 5 variants × 2 estimators × 2 robots
  for (const auto& [robot, cells] : dr_rows) {
    const std::string first = cells.substr(0, cells.find(';') + 1);
    std::string same;
    for (int i = 0; i < 5; ++i) same += first;
    EXPECT_EQ(cells, same) << robot;
  }
  // Tables again, for robot 2 at other steps, from the per-trial files alone.
  const std::string before = ReadText(out / "summary.csv");
  const auto t = RunMrloc("tables " + Q(out) + " --robot 2 --steps 0,5,10 --bootstrap 50");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("Robot 2"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("| pose/drpgo | 5 | 2 |"), std::string::npos) << t.out;
  EXPECT_TRUE(ReadText(out / "summary.csv") == before);  // the same numbers: the same bootstrap seed
  // A second batch finds everything done.
  const auto again = RunMrloc("batch " + Q(a) + " " + Q(b) + " --out " + Q(out) + " --estimators dr,drpgo --bootstrap 50");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("0 runs done, 20 already done"), std::string::npos) << again.err;
  const auto bad = RunMrloc("tables " + Q(dir_->path()));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("not a batch directory"), std::string::npos) << bad.err;
  // A run that cannot be processed is reported (exit 1), and the others are done.
  const fs::path broken = Copy("trial_broken");
  fs::remove(broken / "robots" / "1" / "odometry.csv");
  const fs::path out2 = dir_->path() / "batch2";
  const auto f = RunMrloc("batch " + Q(a) + " " + Q(broken) + " --out " + Q(out2) + " --estimators dr --bootstrap 0");
  EXPECT_EQ(f.exit_code, 1) << f.err;
  EXPECT_NE(f.err.find("trial_broken process:"), std::string::npos) << f.err;
  EXPECT_NE(f.err.find("1 trials, 5 runs done, 0 already done, 1 failed"), std::string::npos) << f.err;
  EXPECT_NE(ReadText(out2 / "failures.csv").find("robot 1 odometry"), std::string::npos);
}

}  // namespace
}  // namespace mrloc

namespace mrloc {
namespace {

// A visual-odometry stream far more precise than the wheels pulls the inter-time poses onto it;
// a row that spans no polling step is counted, not fused.
TEST_F(ProcessTest, VisualOdometryIsFusedByCovariance) {
  const fs::path d = Copy("vo");
  const PoseTable exact = ReadPoseTable(d / "sim" / "truth.csv");
  std::string vo = "t0,t1,x,y,theta,var_x,var_y,var_theta\n";
  for (int k = 1; k <= 10; ++k) {
    const SE3 T = exact.at({1, k - 1}).Inverse() * exact.at({1, k});
    const Mat3 R = T.rotation().matrix();
    vo += FormatDouble(0.2 * (k - 1) + 0.004) + "," + FormatDouble(0.2 * k - 0.003) + "," + FormatDouble(T.translation().x()) +
          "," + FormatDouble(T.translation().y()) + "," + FormatDouble(std::atan2(R(1, 0), R(0, 0))) + ",1e-12,1e-12,1e-12\n";
  }
  vo += "1.85,1.95,0,0,0,1,1,1\n";  // spans no step
  WriteText(d / "robots" / "1" / "vo.csv", vo);
  Replace(d / "run.yaml", "    odometry: robots/1/odometry.csv\n",
          "    odometry: robots/1/odometry.csv\n    visual_odometry: robots/1/vo.csv\n");
  const auto r = RunMrloc("process " + Q(d) + " --out " + Q(d / "out") + " --estimators dr --variants pose");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("robot 1: 1 of 11 visual-odometry rows do not span a polling step"), std::string::npos) << r.err;
  const MeasurementSet set = ReadMeasurementSet(d / "out" / "measurements" / "pose");
  int n = 0;
  for (const auto& row : set.inter_time) {
    if (row.robot != 1) continue;
    const SE3 truth = exact.at({1, row.k - 1}).Inverse() * exact.at({1, row.k});
    EXPECT_LT((row.T_prev_curr.translation() - truth.translation()).norm(), 1e-4) << row.k;
    ++n;
  }
  EXPECT_EQ(n, 10);
}

TEST_F(ProcessTest, RunsTheDistributedMapPapersEstimatorsByName) {
  // The processed sets carry the cameras' and the odometry fusion's covariances, which dmap,
  // dmap-approx and ekf need (they weight every row).
  const fs::path d = Copy("dmap");
  const auto r = RunMrloc("process " + Q(d) + " --out " + Q(d / "out") +
                          " --estimators dr,dmap,dmap-approx,ekf --variants pose,distance");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* v : {"pose", "distance"}) {
    for (const char* e : {"dmap", "dmap-approx", "ekf"}) {
      const PoseTable est = ReadPoseTable(d / "out" / "estimates" / (std::string(v) + "_" + e + ".csv"));
      EXPECT_EQ(est.size(), 2u * 11u) << v << " " << e;  // 2 robots, steps 0..10
    }
  }
  EXPECT_NE(ReadText(d / "out" / "report.md").find("dmap-approx"), std::string::npos);
}

}  // namespace
}  // namespace mrloc
