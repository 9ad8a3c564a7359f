// mrloc export and mrloc import g2o through the binary (docs/formats.md §10): a noise-free g2o
// graph with ids in any order is solved exactly by weighted rpgo after import; TUM files of a
// result use the set's dt; a set's graph exported and imported keeps its pose rows; bad input
// is a FILE:LINE error with exit 2.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <fstream>
#include <random>
#include <sstream>

#include "common/test_util.h"
#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"
#include "datasets/sim/simulator.h"

namespace mrloc {
namespace {

namespace fs = std::filesystem;
using test::Q;
using test::ReadText;
using test::RunMrloc;
using test::TempDir;
using test::WriteText;

TEST(ExchangeCli, ANoiseFreeG2oGraphIsSolvedExactlyAfterImport) {
  TempDir tmp;
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 1);
  const std::vector<long> ids = {5, 2, 9, 0, 11, 4};  // unordered, not contiguous; 5 is the anchor
  std::map<long, SE3> truth;
  std::string g2o;
  for (const long id : ids) {
    truth[id] = SE3::Exp((Vec6() << 3 * n(rng), 3 * n(rng), n(rng), n(rng), n(rng), n(rng)).finished());
    // The anchor at its true value; the others 0.05 off: the solver must move them.
    const SE3 start = id == 5 ? truth[id] : truth[id] * SE3::Exp(Vec6::Constant(0.05));
    g2o += "VERTEX_SE3:QUAT " + std::to_string(id) + test::G2oPoseCells(start) + "\n";
  }
  const std::string info = " 4 0 0 0 0 0 4 0 0 0 0 4 0 0 0 9 0 0 9 0 9";
  const std::pair<long, long> edges[] = {{5, 2}, {2, 9}, {9, 0}, {0, 11}, {11, 4}, {4, 5}, {2, 11}};
  for (const auto& [i, j] : edges)
    g2o += "EDGE_SE3:QUAT " + std::to_string(i) + " " + std::to_string(j) + test::G2oPoseCells(truth[i].Inverse() * truth[j]) + info + "\n";
  g2o += "VERTEX_TRACKXYZ 99 0 0 0\n";
  WriteText(tmp / "g.g2o", g2o);
  const auto imp = RunMrloc("import g2o " + Q(tmp / "g.g2o") + " --out " + Q(tmp / "set"));
  ASSERT_EQ(imp.exit_code, 0) << imp.err;
  EXPECT_NE(imp.err.find("warning: 1 VERTEX_TRACKXYZ lines not converted"), std::string::npos) << imp.err;
  EXPECT_NE(ReadText(tmp / "set" / "meta.yaml").find("g2o_ids: [0, 2, 4, 5, 9, 11]"), std::string::npos);
  WriteText(tmp / "w.yaml", "rpgo:\n  weighting: covariance\n");
  const auto est = RunMrloc("estimate " + Q(tmp / "set") + " --estimator rpgo --config " + Q(tmp / "w.yaml") +
                            " --out " + Q(tmp / "rpgo.csv"));
  ASSERT_EQ(est.exit_code, 0) << est.err;
  const PoseTable solved = ReadPoseTable(tmp / "rpgo.csv");
  const std::vector<long> sorted = {0, 2, 4, 5, 9, 11};
  for (int r = 1; r <= 6; ++r) {
    const SE3& T = solved.at({r, 0});
    const SE3& want = truth.at(sorted[static_cast<std::size_t>(r - 1)]);
    EXPECT_NEAR((T.translation() - want.translation()).norm(), 0, 1e-6) << "robot " << r;
    EXPECT_NEAR(SO3::Distance(T.rotation(), want.rotation()), 0, 1e-6) << "robot " << r;
  }
}

TEST(ExchangeCli, BadInputIsAFileLineErrorWithExitTwo) {
  TempDir tmp;
  WriteText(tmp / "bad.g2o", "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\nEDGE_SE3:QUAT 0 1 0 0 0 0 0 0 1\n");
  const auto r = RunMrloc("import g2o " + Q(tmp / "bad.g2o") + " --out " + Q(tmp / "set"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.g2o:2: EDGE_SE3:QUAT needs 30 numbers, found 9"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "set"));
  const auto e = RunMrloc("export " + Q(tmp / "nothing") + " --format tum --out " + Q(tmp / "x"));
  EXPECT_EQ(e.exit_code, 2);
  EXPECT_NE(e.err.find("no such file or directory"), std::string::npos) << e.err;
  EXPECT_EQ(RunMrloc("export " + Q(tmp.path()) + " --format csv --out " + Q(tmp / "x")).exit_code, 2);
}

// A result laid out as `mrloc process` writes it: measurements/pose (with truth.csv and meta.yaml)
// and estimates/.
TEST(ExchangeCli, ExportWritesEveryRobotOfEveryEstimateAndTheTruth) {
  TempDir tmp;
  SimOptions o;
  o.robots = 2;
  o.steps = 8;
  o.dt = 0.25;
  MeasurementSet set = Simulate(o, 2);
  set.meta_yaml = "robots: 2\ndt: 0.25\n";
  WriteMeasurementSet(tmp / "res" / "measurements" / "pose", set);
  const auto est = RunMrloc("estimate " + Q(tmp / "res" / "measurements" / "pose") + " --estimator dr --out " +
                            Q(tmp / "res" / "estimates" / "dr.csv"));
  ASSERT_EQ(est.exit_code, 0) << est.err;
  const auto tum = RunMrloc("export " + Q(tmp / "res") + " --format tum --out " + Q(tmp / "tum"));
  ASSERT_EQ(tum.exit_code, 0) << tum.err;
  for (const char* f : {"dr_robot1.txt", "dr_robot2.txt", "truth_robot1.txt", "truth_robot2.txt", "export.yaml"})
    EXPECT_TRUE(fs::exists(tmp / "tum" / f)) << f;
  EXPECT_FALSE(fs::exists(tmp / "tum" / "dr.summary_robot1.txt"));
  const std::string dr2 = ReadText(tmp / "tum" / "dr_robot2.txt");
  EXPECT_NE(dr2.find("\n2.000000 "), std::string::npos) << dr2;  // k = 8 at dt 0.25
  EXPECT_NE(ReadText(tmp / "tum" / "export.yaml").find("dt: 0.25"), std::string::npos);
  // KITTI: one line per step.
  ASSERT_EQ(RunMrloc("export " + Q(tmp / "res" / "estimates" / "dr.csv") + " --format kitti --out " + Q(tmp / "k")).exit_code, 0);
  const std::string k1 = ReadText(tmp / "k" / "dr_robot1.txt");
  EXPECT_EQ(std::count(k1.begin(), k1.end(), '\n'), 9);
  // g2o and back: a vertex per node, every odometry and pose row an edge.
  const auto g = RunMrloc("export " + Q(tmp / "res") + " --format g2o --out " + Q(tmp / "g"));
  ASSERT_EQ(g.exit_code, 0) << g.err;
  const auto back = RunMrloc("import g2o " + Q(tmp / "g" / "graph.g2o") + " --out " + Q(tmp / "back"));
  ASSERT_EQ(back.exit_code, 0) << back.err;
  const MeasurementSet b = ReadMeasurementSet(tmp / "back");
  EXPECT_EQ(b.initial.size(), 2u * 9u);
  EXPECT_EQ(b.inter_robot.size(), set.inter_time.size() + set.inter_robot.size());
  EXPECT_NE(ReadText(tmp / "back" / "meta.yaml").find("anchors: [0, 1]"), std::string::npos);
}

// A TUM file as evo reads it (file_interface.read_tum_trajectory_file): '#' lines skipped, then
// "timestamp tx ty tz qx qy qz qw", whitespace separated. Only the positions are kept here.
std::map<double, Vec3> ReadTum(const fs::path& file) {
  std::map<double, Vec3> out;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    double t, x, y, z, qx, qy, qz, qw;
    EXPECT_TRUE(static_cast<bool>(ls >> t >> x >> y >> z >> qx >> qy >> qz >> qw)) << line;
    EXPECT_NEAR(qx * qx + qy * qy + qz * qz + qw * qw, 1, 1e-12);
    out[t] = Vec3(x, y, z);
  }
  return out;
}

// evo_ape's ATE with --align: the estimate's positions associated to the truth's by timestamp
// (within evo's default 0.01 s), Eigen's own Umeyama, the RMS of the aligned position errors.
// Each robot alone, or the team's points stacked.
double EvoAte(const std::vector<std::pair<std::map<double, Vec3>, std::map<double, Vec3>>>& robots) {
  std::vector<Vec3> est, ref;
  for (const auto& [truth, estimate] : robots)
    for (const auto& [t, p] : estimate) {
      const auto it = truth.lower_bound(t - 0.01);
      if (it == truth.end() || it->first > t + 0.01) continue;
      est.push_back(p);
      ref.push_back(it->second);
    }
  Eigen::Matrix3Xd X(3, est.size()), Y(3, ref.size());
  for (std::size_t i = 0; i < est.size(); ++i) {
    X.col(static_cast<long>(i)) = est[i];
    Y.col(static_cast<long>(i)) = ref[i];
  }
  const Eigen::Matrix4d T = Eigen::umeyama(X, Y, false);
  double sq = 0;
  for (std::size_t i = 0; i < est.size(); ++i)
    sq += (T.topLeftCorner<3, 3>() * est[i] + T.topRightCorner<3, 1>() - ref[i]).squaredNorm();
  return std::sqrt(sq / static_cast<double>(est.size()));
}

// ate.csv's ate_rmse of robot `robot` ("all" for the team).
double AteOf(const fs::path& csv, const std::string& robot) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "trial,robot,n,ate_rmse,ate_mean,ate_max,rot_rmse");
  while (std::getline(in, line)) {
    std::vector<std::string> c;
    std::istringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) c.push_back(cell);
    if (c.size() == 7 && c[1] == robot) return std::stod(c[3]);
  }
  ADD_FAILURE() << "no robot " << robot << " in " << csv;
  return -1;
}

// The check: a Dataset 7 result (tests/data/mrclam7_window) exported to TUM and scored as
// evo scores it gives the ATE of `mrloc evaluate --align se3`.
TEST(ExchangeCli, ADataset7ResultInTumScoresTheAteOfEvaluate) {
  TempDir tmp;
  auto r = RunMrloc("import mrclam " + Q(test::TestData("mrclam7_window")) + " --out " + Q(tmp / "run"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunMrloc("process " + Q(tmp / "run") + " --out " + Q(tmp / "out") + " --estimators dr,drpgo --variants bearing");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunMrloc("export " + Q(tmp / "out") + " --format tum --out " + Q(tmp / "tum"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path truth = tmp / "out" / "measurements" / "pose" / "truth.csv";
  const fs::path est = tmp / "out" / "estimates" / "bearing_drpgo.csv";
  for (const std::string scope : {"robot", "team"}) {
    r = RunMrloc("evaluate --truth " + Q(truth) + " --estimates " + Q(est) + " --out " + Q(tmp / scope) +
                 " --align se3 --align-scope " + scope);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  std::vector<std::pair<std::map<double, Vec3>, std::map<double, Vec3>>> team;
  for (const int robot : {1, 2}) {
    const std::string n = std::to_string(robot);
    team.emplace_back(ReadTum(tmp / "tum" / ("truth_robot" + n + ".txt")),
                      ReadTum(tmp / "tum" / ("bearing_drpgo_robot" + n + ".txt")));
    ASSERT_GT(team.back().second.size(), 90u);
    const double evo = EvoAte({team.back()});
    EXPECT_GT(evo, 0.005);  // the estimate is not the truth
    EXPECT_NEAR(AteOf(tmp / "robot" / "ate.csv", n), evo, 1e-9 * (1 + evo)) << "robot " << n;
  }
  EXPECT_NEAR(AteOf(tmp / "team" / "ate.csv", "all"), EvoAte(team), 1e-9);
}

}  // namespace
}  // namespace mrloc
