// g2o pose graphs (docs/formats.md §10): the information matrix's order against hand-made files,
// FILE:LINE errors, other tags counted, ids in any order, 2-D files, and a set's graph G(K)
// written and read back.
#include <gtest/gtest.h>

#include <cmath>

#include "common/test_util.h"
#include "datasets/io/g2o_io.h"
#include "datasets/io/measurement_io.h"
#include "datasets/sim/simulator.h"

namespace mrloc {
namespace {

using test::ErrorOf;
using test::TempDir;
using test::WriteText;

// An information matrix whose 21 upper-triangle entries all differ: 10·(i+1) on the diagonal,
// 0.01·(cell index) off it (diagonally dominant, so positive definite).
std::string DistinctInfo(Mat6* info) {
  std::string s;
  int cell = 0;
  for (int r = 0; r < 6; ++r)
    for (int c = r; c < 6; ++c, ++cell) {
      const double v = r == c ? 10.0 * (r + 1) : 0.01 * cell;
      (*info)(r, c) = (*info)(c, r) = v;
      s += " " + std::to_string(v);
    }
  return s;
}

TEST(G2oIo, ThreeDimensionalInformationIsInG2oOrderAndBecomesTheRowsCovariance) {
  TempDir tmp;
  Mat6 info;
  const std::string cells = DistinctInfo(&info);
  const double h = 0.3;  // rotation about z by 2h: quaternion (qx qy qz qw) = (0 0 sin h cos h)
  WriteText(tmp / "g.g2o", "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\n"
                           "VERTEX_SE3:QUAT 1 1 2 3 0 0 " + std::to_string(std::sin(h)) + " " + std::to_string(std::cos(h)) + "\n"
                           "EDGE_SE3:QUAT 0 1 1 2 3 0 0 " + std::to_string(std::sin(h)) + " " + std::to_string(std::cos(h)) + cells + "\n");
  const G2oGraph g = ReadG2o(tmp / "g.g2o");
  ASSERT_EQ(g.edges.size(), 1u);
  EXPECT_EQ(g.dim, 3);
  EXPECT_TRUE(g.edges[0].information.isApprox(info, 1e-12));
  EXPECT_DOUBLE_EQ(g.edges[0].information(0, 1), 0.01);  // cell 1: x–y
  EXPECT_DOUBLE_EQ(g.edges[0].information(3, 5), 0.01 * 17);  // cell 17: qx–qz
  EXPECT_NEAR(g.edges[0].T_from_to.translation().y(), 2, 1e-12);
  EXPECT_NEAR(SO3::Distance(g.edges[0].T_from_to.rotation(), SO3::FromAxisAngle(Vec3::UnitZ(), 2 * h)), 0, 1e-6);
  const G2oImport imp = G2oToMeasurementSet(g);
  ASSERT_EQ(imp.set.inter_robot.size(), 1u);
  const InterRobotRow& row = imp.set.inter_robot[0];
  EXPECT_EQ(row.k, 0);
  EXPECT_EQ(row.observer, 1);
  EXPECT_EQ(row.target, 2);
  EXPECT_TRUE((Mat6(row.cov) * info).isApprox(Mat6::Identity(), 1e-12));
  // The first vertex is the anchor: known; the other is free.
  EXPECT_EQ(imp.anchors, std::vector<long>{0});
  EXPECT_DOUBLE_EQ(imp.set.initial_cov.at(1)(0, 0), 1e-12);
  EXPECT_DOUBLE_EQ(imp.set.initial_cov.at(2)(5, 5), 1e12);
}

TEST(G2oIo, TwoDimensionalInformationMapsToXYAndYaw) {
  TempDir tmp;
  WriteText(tmp / "g.g2o", "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 1.5\n"
                           "EDGE_SE2 0 1 1 0.5 1.5 1 0.1 0.2 2 0.3 3\n");
  G2oReadOptions o;
  o.planar_sigma = 0.01;
  const G2oGraph g = ReadG2o(tmp / "g.g2o", o);
  EXPECT_EQ(g.dim, 2);
  const Mat6& I = g.edges[0].information;
  EXPECT_DOUBLE_EQ(I(0, 0), 1);
  EXPECT_DOUBLE_EQ(I(0, 1), 0.1);
  EXPECT_DOUBLE_EQ(I(0, 5), 0.2);
  EXPECT_DOUBLE_EQ(I(1, 1), 2);
  EXPECT_DOUBLE_EQ(I(5, 1), 0.3);
  EXPECT_DOUBLE_EQ(I(5, 5), 3);
  for (const int a : {2, 3, 4}) EXPECT_NEAR(I(a, a), 1e4, 1e-8);
  EXPECT_DOUBLE_EQ(I(2, 3), 0);
  const SE3& T = g.edges[0].T_from_to;
  EXPECT_NEAR((T.translation() - Vec3(1, 0.5, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR(SO3::Distance(T.rotation(), SO3::FromAxisAngle(Vec3::UnitZ(), 1.5)), 0, 1e-12);
  EXPECT_NEAR(SO3::Distance(g.vertices[1].T_0v.rotation(), SO3::FromAxisAngle(Vec3::UnitZ(), 1.5)), 0, 1e-12);
}

TEST(G2oIo, IdsInAnyOrderOtherTagsCountedAndFixedVerticesAnchored) {
  TempDir tmp;
  const std::string info = " 1 0 0 0 0 0 1 0 0 0 0 1 0 0 0 1 0 0 1 0 1";
  WriteText(tmp / "g.g2o", "# a comment\n\nVERTEX_SE3:QUAT 10 0 0 0 0 0 0 1\n"
                           "VERTEX_SE3:QUAT 3 1 0 0 0 0 0 1\nVERTEX_SE3:QUAT 7 2 0 0 0 0 0 1\n"
                           "VERTEX_TRACKXYZ 100 1 2 3\nPARAMS_SE3OFFSET 0 0 0 0 0 0 0 1\n"
                           "EDGE_SE3:QUAT 10 3 1 0 0 0 0 0 1" + info + "\nEDGE_SE3:QUAT 3 7 1 0 0 0 0 0 1" + info +
                           "\nEDGE_SE3_TRACKXYZ 10 100 0 1 2 3 1 0 0 1 0 1\nFIX 7\n");
  const G2oGraph g = ReadG2o(tmp / "g.g2o");
  EXPECT_EQ(g.other, (std::map<std::string, long>{{"EDGE_SE3_TRACKXYZ", 1}, {"PARAMS_SE3OFFSET", 1}, {"VERTEX_TRACKXYZ", 1}}));
  const G2oImport imp = G2oToMeasurementSet(g);
  EXPECT_EQ(imp.ids, (std::vector<long>{3, 7, 10}));
  EXPECT_EQ(imp.anchors, std::vector<long>{7});
  ASSERT_EQ(imp.set.inter_robot.size(), 2u);
  EXPECT_EQ(imp.set.inter_robot[0].observer, 3);  // vertex 10
  EXPECT_EQ(imp.set.inter_robot[0].target, 1);    // vertex 3
  EXPECT_EQ(imp.set.inter_robot[1].target, 2);    // vertex 7
  EXPECT_DOUBLE_EQ(imp.set.initial.at(3).translation().x(), 0);
  EXPECT_DOUBLE_EQ(imp.set.initial_cov.at(2)(0, 0), 1e-12);  // vertex 7, FIXed
  EXPECT_DOUBLE_EQ(imp.set.initial_cov.at(3)(0, 0), 1e12);
}

TEST(G2oIo, EveryMalformedLineIsAnErrorAtItsLine) {
  TempDir tmp;
  const std::string v = "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\nVERTEX_SE3:QUAT 1 1 0 0 0 0 0 1\n";
  const std::string info = " 1 0 0 0 0 0 1 0 0 0 0 1 0 0 0 1 0 0 1 0 1";
  const struct {
    std::string text, what;
  } cases[] = {
      {v + "EDGE_SE3:QUAT 0 1 1 0 0 0 0 0 1 1 0 0\n", "needs 30 numbers, found 12"},
      {v + "EDGE_SE3:QUAT 0 1 nan 0 0 0 0 0 1" + info + "\n", "'nan' is not a finite number"},
      {v + "EDGE_SE3:QUAT 0 2 1 0 0 0 0 0 1" + info + "\n", "vertex 2 is not defined above"},
      {v + "EDGE_SE3:QUAT 1 1 1 0 0 0 0 0 1" + info + "\n", "to itself"},
      {v + "VERTEX_SE3:QUAT 1 1 0 0 0 0 0 1\n", "vertex 1 is repeated"},
      {v + "VERTEX_SE3:QUAT 2 1 0 0 0 0 0 1.1\n", "quaternion norm"},
      {v + "EDGE_SE3:QUAT 0 1 1 0 0 0 0 0 1 1 0 0 0 0 0 1 0 0 0 0 1 0 0 0 1 0 0 1 0 -1\n", "information matrix"},
      {v + "VERTEX_SE2 2 0 0 0\n", "not both"},
      {v + "VERTEX_SE3:QUAT 1.5 0 0 0 0 0 0 1\n", "not a whole number"},
      {v + "FIX 9\n", "no such vertex"},
  };
  for (const auto& c : cases) {
    WriteText(tmp / "bad.g2o", c.text);
    const std::string err = ErrorOf([&] { ReadG2o(tmp / "bad.g2o"); });
    EXPECT_NE(err.find("bad.g2o:3: "), std::string::npos) << c.what << " -> " << err;
    EXPECT_NE(err.find(c.what), std::string::npos) << err;
  }
  WriteText(tmp / "empty.g2o", "# nothing\n");
  EXPECT_NE(ErrorOf([&] { ReadG2o(tmp / "empty.g2o"); }).find("no VERTEX"), std::string::npos);
}

// G(K) of a simulated set with covariances, written and read back: a vertex per node at its
// dead-reckoned value, the FIXes, an edge per odometry and pose row with information cov⁻¹, and
// the rows of other types counted.
TEST(G2oIo, ASetsGraphRoundTrips) {
  SimOptions o;
  o.robots = 3;
  o.steps = 5;
  MeasurementSet set = Simulate(o, 7);
  ASSERT_FALSE(set.inter_robot.empty());
  ASSERT_EQ(set.inter_time.front().cov.rows(), 6);
  set.inter_robot[0].z = DistanceMeasurement{1.5};  // one row of another type
  set.inter_robot[0].cov = Covariance::Constant(1, 1, 0.01);
  long pose_rows = 0;
  for (const auto& row : set.inter_robot) pose_rows += TypeOf(row.z) == MeasurementType::kPose;
  const G2oExport ex = FormatG2o(set);
  EXPECT_EQ(ex.vertices, 3 * 6);
  EXPECT_EQ(ex.edges, static_cast<long>(set.inter_time.size()) + pose_rows);
  EXPECT_EQ(ex.skipped, (std::map<std::string, long>{{"inter_robot distance", 1}}));
  TempDir tmp;
  WriteText(tmp / "g.g2o", ex.text);
  const G2oGraph g = ReadG2o(tmp / "g.g2o");
  ASSERT_EQ(g.vertices.size(), 18u);
  EXPECT_EQ(g.fixed, (std::vector<long>{0, 1, 2}));
  // Vertex k·3 + (robot − 1) is robot's dead-reckoned pose at k.
  std::map<int, SE3> dr = set.initial;
  for (const auto& row : set.inter_time) {
    dr[row.robot] = dr[row.robot] * row.T_prev_curr;
    const G2oVertex& vx = g.vertices[static_cast<std::size_t>(row.k * 3 + row.robot - 1)];
    EXPECT_EQ(vx.id, row.k * 3 + row.robot - 1);
    EXPECT_NEAR((vx.T_0v.translation() - dr[row.robot].translation()).norm(), 0, 1e-12);
    EXPECT_NEAR(SO3::Distance(vx.T_0v.rotation(), dr[row.robot].rotation()), 0, 1e-12);
  }
  // The first edge is robot 1's odometry into k = 1: information = cov⁻¹.
  const InterTimeRow& first = set.inter_time.front();
  const G2oEdge& e = g.edges.front();
  EXPECT_EQ(e.from, first.robot - 1);
  EXPECT_EQ(e.to, 3 + first.robot - 1);
  EXPECT_TRUE((e.information * Mat6(first.cov)).isApprox(Mat6::Identity(), 1e-9));
  EXPECT_NEAR((e.T_from_to.translation() - first.T_prev_curr.translation()).norm(), 0, 1e-15);
  EXPECT_NEAR(SO3::Distance(e.T_from_to.rotation(), first.T_prev_curr.rotation()), 0, 1e-12);
  // A row without covariance gets the identity (the papers' unit weights).
  set.inter_time.front().cov = Covariance();
  EXPECT_EQ(ex.text.find("EDGE_SE3:QUAT 0 3 "), ex.text.find("EDGE_SE3:QUAT"));
  const std::string unit = FormatG2o(set).text;
  const std::size_t at = unit.find("EDGE_SE3:QUAT " + std::to_string(e.from) + " " + std::to_string(e.to) + " ");
  ASSERT_NE(at, std::string::npos);
  const std::string line = unit.substr(at, unit.find('\n', at) - at);
  EXPECT_TRUE(line.ends_with(" 1 0 0 0 0 0 1 0 0 0 0 1 0 0 0 1 0 0 1 0 1")) << line;
}

}  // namespace
}  // namespace mrloc
