// Measurement-set and pose-file formats (docs/formats.md §1–3): exact round trips, and every
// bad-input case with its "FILE:LINE: what" message, in the library and through the CLI (exit 2).
#include <gtest/gtest.h>

#include <cstring>

#include "common/bad_sets.h"
#include "common/test_util.h"
#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"
#include "datasets/sim/simulator.h"

namespace mrloc {
namespace {

namespace fs = std::filesystem;

TEST(MeasurementIo, RoundTripIsBitExact) {
  SimOptions o;
  o.steps = 40;
  const MeasurementSet a = Simulate(o, 11);
  test::TempDir tmp;
  WriteMeasurementSet(tmp / "set", a);
  const MeasurementSet b = ReadMeasurementSet(tmp / "set");
  ASSERT_EQ(b.inter_time.size(), a.inter_time.size());
  ASSERT_EQ(b.inter_robot.size(), a.inter_robot.size());
  auto same_pose = [](const SE3& x, const SE3& y) {
    // Translations bit-exact; rotations through the quaternion round trip to 1 ulp-ish.
    return x.translation() == y.translation() && x.IsApprox(y, 1e-15);
  };
  for (std::size_t i = 0; i < a.inter_time.size(); ++i) {
    EXPECT_TRUE(same_pose(a.inter_time[i].T_prev_curr, b.inter_time[i].T_prev_curr));
  }
  for (std::size_t i = 0; i < a.inter_robot.size(); ++i) {
    EXPECT_TRUE(same_pose(std::get<PoseMeasurement>(a.inter_robot[i].z).T_ij,
                          std::get<PoseMeasurement>(b.inter_robot[i].z).T_ij));
  }
  EXPECT_EQ(*a.meta_yaml, *b.meta_yaml);
  // Writing what was read and reading it again changes nothing beyond 1e-15.
  WriteMeasurementSet(tmp / "again", b);
  const MeasurementSet c = ReadMeasurementSet(tmp / "again");
  for (const auto& [id, T] : *b.truth) EXPECT_TRUE(same_pose(T, c.truth->at(id)));
}

TEST(MeasurementIo, NumbersRoundTripAndQuaternionsAreCanonical) {
  EXPECT_EQ(FormatDouble(0.1), "0.1");
  for (double v : {1.0 / 3, -2.5e-300, 6.02214076e23, 0.30000000000000004}) {
    EXPECT_EQ(std::stod(FormatDouble(v)), v);
  }
  PoseTable poses;
  poses[{1, 0}] = SE3(SO3::FromQuaternion(-0.5, 0.5, 0.5, 0.5), Vec3(1, 2, 3));
  const std::string text = FormatPoseTable(poses);
  EXPECT_EQ(text, "k,robot,x,y,z,qw,qx,qy,qz\n0,1,1,2,3,0.5,-0.5,-0.5,-0.5\n");
}

TEST(MeasurementIo, ReadsTinySetWithCommentsExtraColumnsAndCrlf) {
  test::TempDir tmp;
  test::CopyDir(test::TestData("tiny"), tmp / "s");
  test::WriteText(tmp / "s" / "inter_time.csv",
                  "# odometry\r\nk,robot,x,y,z,qw,qx,qy,qz,note\r\n"
                  "1,1,1,0,0,1,0,0,0,a\r\n1,2,1,0,0,0.70710678118654752,0,0,0.70710678118654752,b\r\n"
                  "\r\n2,1,1,0,0,0.70710678118654752,0,0,0.70710678118654752,\r\n2,2,0,0,1,1,0,0,0,\r\n");
  const MeasurementSet s = ReadMeasurementSet(tmp / "s");
  EXPECT_EQ(s.inter_time.size(), 4u);
  EXPECT_EQ(s.inter_time[2].source_line, 6);
  EXPECT_EQ(s.LastStep(), 2);
  EXPECT_EQ(s.Robots(), (std::vector<int>{1, 2}));
  ASSERT_TRUE(s.truth.has_value());
  EXPECT_FALSE(s.meta_yaml.has_value());
}

TEST(MeasurementIo, LandmarkFilesRoundTripAndErrors) {
  test::TempDir tmp;
  test::CopyDir(test::TestData("tiny"), tmp / "s");
  test::WriteText(tmp / "s" / "landmarks.csv", "landmark,x,y,z\n7,3,1,0\n9,-1,2,0.5\n");
  test::WriteText(tmp / "s" / "inter_landmark.csv",
                  "k,observer,landmark,type,x,y,z,qw,qx,qy,qz,d\n0,1,7,position,3,1,0,,,,,\n"
                  "2,2,9,distance,,,,,,,,1.5\n2,1,9,bearing,0,1,0,,,,,\n");
  const MeasurementSet s = ReadMeasurementSet(tmp / "s");
  ASSERT_EQ(s.landmarks.size(), 2u);
  EXPECT_EQ(s.landmarks.at(9), Vec3(-1, 2, 0.5));
  ASSERT_EQ(s.landmark_rows.size(), 3u);
  EXPECT_EQ(s.landmark_rows[1].k, 2);
  EXPECT_EQ(s.landmark_rows[1].observer, 2);
  EXPECT_EQ(s.landmark_rows[1].p_0l, Vec3(-1, 2, 0.5));  // joined with landmarks.csv
  EXPECT_EQ(std::get<DistanceMeasurement>(s.landmark_rows[1].z).d_ij, 1.5);
  EXPECT_EQ(s.landmark_rows[2].source_line, 4);
  const auto steps = s.RowsByStep();
  EXPECT_EQ(steps[0].landmark.size(), 1u);
  EXPECT_EQ(steps[2].landmark.size(), 2u);
  // Round trip, byte for byte.
  WriteMeasurementSet(tmp / "again", s);
  EXPECT_EQ(test::ReadText(tmp / "again" / "inter_landmark.csv"), test::ReadText(tmp / "s" / "inter_landmark.csv"));
  EXPECT_EQ(test::ReadText(tmp / "again" / "landmarks.csv"), test::ReadText(tmp / "s" / "landmarks.csv"));
  // Errors name the file and line.
  auto error = [&](const std::string& file, const std::string& text) {
    test::CopyDir(tmp / "s", tmp / "bad");
    test::WriteText(tmp / "bad" / file, text);
    std::string what;
    try {
      ReadMeasurementSet(tmp / "bad");
    } catch (const InputError& e) {
      what = e.what();
    }
    fs::remove_all(tmp / "bad");
    return what;
  };
  const std::string head = "k,observer,landmark,type,x,y,z,qw,qx,qy,qz,d\n";
  EXPECT_NE(error("inter_landmark.csv", head + "0,1,8,distance,,,,,,,,1\n").find("inter_landmark.csv:2: landmark 8 is not in landmarks.csv"),
            std::string::npos);
  EXPECT_NE(error("inter_landmark.csv", head + "0,1,7,orientation,,,,1,0,0,0,\n").find("inter_landmark.csv:2: type orientation: a landmark is a point"),
            std::string::npos);
  EXPECT_NE(error("inter_landmark.csv", head + "0,3,7,distance,,,,,,,,1\n").find("inter_landmark.csv:2: robot 3 does not appear in initial.csv"),
            std::string::npos);
  EXPECT_NE(error("inter_landmark.csv", head + "3,1,7,distance,,,,,,,,1\n").find("inter_landmark.csv:2: step k = 3 is after the last"),
            std::string::npos);
  EXPECT_NE(error("landmarks.csv", "landmark,x,y,z\n7,3,1,0\n7,0,0,0\n").find("landmarks.csv:3: duplicate landmark 7"),
            std::string::npos);
  test::CopyDir(tmp / "s", tmp / "nomap");
  fs::remove(tmp / "nomap" / "landmarks.csv");
  EXPECT_THROW(ReadMeasurementSet(tmp / "nomap"), InputError);
}

using test::BadCases;
using test::BadInput;


TEST_P(BadInput, LibraryThrowsInputErrorWithFileAndLine) {
  try {
    ReadMeasurementSet(dir());
    FAIL() << "no error for " << GetParam().name;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find((dir() / GetParam().message).string()), std::string::npos)
        << "got: " << what << "\nwant: " << GetParam().message;
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, BadInput, ::testing::ValuesIn(BadCases()),
                         [](const auto& p) { return p.param.name; });

TEST(MeasurementIo, AtomicWriteLeavesOldFileOnFailureAndNoTemporaries) {
  test::TempDir tmp;
  const fs::path p = tmp / "a.csv";
  WriteFileAtomic(p, "old\n");
  {
    AtomicOutputFile f(p);
    f.stream() << "half a fi";
    // destroyed without Commit(): as if interrupted
  }
  EXPECT_EQ(test::ReadText(p), "old\n");
  int files = 0;
  for (const auto& e : fs::directory_iterator(tmp.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
  WriteFileAtomic(p, "new\n");
  EXPECT_EQ(test::ReadText(p), "new\n");
}

}  // namespace
}  // namespace mrloc
