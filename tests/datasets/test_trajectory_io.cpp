// TUM and KITTI trajectories (docs/formats.md §10), read back by readers written here to the
// published formats as evo reads them (evo's file_interface: TUM "timestamp tx ty tz qx qy qz qw",
// KITTI the first 3 rows of the 4×4 pose, row-major; whitespace separated, '#' lines comments).
#include <gtest/gtest.h>

#include <random>
#include <sstream>

#include "datasets/io/trajectory_io.h"

namespace mrloc {
namespace {

std::vector<std::vector<double>> Numbers(const std::string& text) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::vector<double> row;
    for (double v; ls >> v;) row.push_back(v);
    EXPECT_TRUE(ls.eof()) << "not a number in: " << line;
    rows.push_back(row);
  }
  return rows;
}

PoseTable RandomPoses() {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 1);
  PoseTable poses;
  for (int k = 0; k <= 4; ++k)
    for (const int robot : {1, 2}) poses[{robot, k}] = SE3::Exp((Vec6() << n(rng), n(rng), n(rng), n(rng), n(rng), n(rng)).finished());
  return poses;
}

TEST(TrajectoryIo, TumLinesAreTimestampPositionAndQuaternionXyzw) {
  const PoseTable poses = RandomPoses();
  const std::string text = FormatTum(poses, 2, 0.1);
  EXPECT_EQ(text.rfind("# timestamp tx ty tz qx qy qz qw\n", 0), 0u);
  const auto rows = Numbers(text);
  ASSERT_EQ(rows.size(), 5u);
  for (int k = 0; k <= 4; ++k) {
    const auto& r = rows[static_cast<std::size_t>(k)];
    ASSERT_EQ(r.size(), 8u);
    EXPECT_NEAR(r[0], 0.1 * k, 1e-9);
    const SE3& T = poses.at({2, k});
    EXPECT_NEAR((Vec3(r[1], r[2], r[3]) - T.translation()).norm(), 0, 1e-15);
    const Eigen::Quaterniond q(r[7], r[4], r[5], r[6]);  // w, x, y, z
    EXPECT_NEAR(q.norm(), 1, 1e-15);
    EXPECT_NEAR((q.toRotationMatrix() - T.rotation().matrix()).norm(), 0, 1e-14);
  }
  EXPECT_EQ(FormatTum(poses, 3, 0.1), "");
}

TEST(TrajectoryIo, KittiLinesAreTheTopRowsOfThePoseMatrix) {
  const PoseTable poses = RandomPoses();
  const auto rows = Numbers(FormatKitti(poses, 1));
  ASSERT_EQ(rows.size(), 5u);
  for (int k = 0; k <= 4; ++k) {
    const auto& r = rows[static_cast<std::size_t>(k)];
    ASSERT_EQ(r.size(), 12u);
    const Mat4 M = poses.at({1, k}).matrix();
    for (int i = 0; i < 12; ++i) EXPECT_DOUBLE_EQ(r[static_cast<std::size_t>(i)], M(i / 4, i % 4));
  }
}

}  // namespace
}  // namespace mrloc
