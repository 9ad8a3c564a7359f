// `project`: every pose row replaced by exactly its orientation, position, bearing or distance
// part (docs/formats.md §2), checked against the truth of a noise-free set and through files.
#include <gtest/gtest.h>

#include "common/projection.h"
#include "common/test_util.h"
#include "datasets/io/measurement_io.h"
#include "datasets/sim/simulator.h"
#include "estimate/graph/project.h"

namespace mrloc {
namespace {

using test::ExpectMatchesTruth;
using test::NoiseFree;

class ProjectTo : public ::testing::TestWithParam<MeasurementType> {};

TEST_P(ProjectTo, IsExactInMemory) {
  const MeasurementSet set = NoiseFree();
  ASSERT_GT(set.inter_robot.size(), 50u);
  const MeasurementSet p = ProjectMeasurementSet(set, GetParam());
  ASSERT_EQ(p.inter_robot.size(), set.inter_robot.size());
  for (std::size_t i = 0; i < p.inter_robot.size(); ++i) {
    EXPECT_EQ(TypeOf(p.inter_robot[i].z), GetParam());
    EXPECT_EQ(p.inter_robot[i].k, set.inter_robot[i].k);
    EXPECT_EQ(p.inter_robot[i].observer, set.inter_robot[i].observer);
    ExpectMatchesTruth(p.inter_robot[i], *set.truth, 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(Types, ProjectTo,
                         ::testing::Values(MeasurementType::kOrientation, MeasurementType::kPosition,
                                           MeasurementType::kBearing, MeasurementType::kDistance),
                         [](const auto& p) { return std::string(ToString(p.param)); });

TEST(Project, KeepsNonPoseRowsAndRejectsBearingOfZeroTranslation) {
  MeasurementSet set = ReadMeasurementSet(test::TestData("tiny"));
  const MeasurementSet p = ProjectMeasurementSet(set, MeasurementType::kDistance);
  // Only row 0 was a pose; rows 1..4 are unchanged.
  EXPECT_EQ(TypeOf(p.inter_robot[0].z), MeasurementType::kDistance);
  EXPECT_NEAR(std::get<DistanceMeasurement>(p.inter_robot[0].z).d_ij, 1.0, 1e-15);
  for (std::size_t i = 1; i < p.inter_robot.size(); ++i) {
    EXPECT_EQ(TypeOf(p.inter_robot[i].z), TypeOf(set.inter_robot[i].z));
  }
  set.inter_robot[0].z = PoseMeasurement{SE3(SO3::Identity(), Vec3::Zero())};
  try {
    ProjectMeasurementSet(set, MeasurementType::kBearing);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_NE(std::string(e.what()).find("inter_robot.csv:2: "), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mrloc
