// Calibration files: OpenCV and ROS camera YAML, the target map, the overhead pose; bad input.
#include <gtest/gtest.h>

#include "calib/camera_io.h"
#include "common/test_util.h"
#include "detect/synthetic.h"

namespace mrloc {
namespace {

using test::TempDir;
using test::WriteText;

using test::ErrorOf;

TEST(CameraIo, OpenCvRoundTrip) {
  TempDir tmp;
  PinholeCamera c = test::Camera640(true);
  c.name = "front";
  CameraFileExtras x;
  x.rms_px = 0.12;
  x.view_names = {"a.png"};
  x.view_rms_px = {0.1};
  x.rejected = {"b.png: board not found"};
  WriteCamera(tmp / "cam.yaml", c, x);
  const PinholeCamera r = ReadCamera(tmp / "cam.yaml");
  EXPECT_EQ(r.name, "front");
  EXPECT_EQ(r.width, 640);
  EXPECT_EQ(r.height, 480);
  EXPECT_EQ(r.fx, c.fx);
  EXPECT_EQ(r.cy, c.cy);
  EXPECT_EQ(r.distortion, c.distortion);
}

TEST(CameraIo, ReadsOpenCvSampleAndRosCameraInfo) {
  TempDir tmp;
  // As written by OpenCV's samples/cpp/calibration.cpp.
  WriteText(tmp / "opencv.yml",
            "%YAML:1.0\n---\ncalibration_time: \"x\"\nimage_width: 1280\nimage_height: 720\n"
            "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
            "   data: [ 910.5, 0., 640.2, 0., 911.25, 359.8, 0., 0., 1. ]\n"
            "distortion_coefficients: !!opencv-matrix\n   rows: 5\n   cols: 1\n   dt: d\n"
            "   data: [ 0.1, -0.2, 0.001, 0.002, 0.05 ]\navg_reprojection_error: 0.2\n");
  const PinholeCamera a = ReadCamera(tmp / "opencv.yml");
  EXPECT_EQ(a.fx, 910.5);
  EXPECT_EQ(a.cx, 640.2);
  EXPECT_EQ(a.fy, 911.25);
  EXPECT_EQ(a.distortion.size(), 5u);
  // ROS camera_info (camera_calibration_parsers), without a %YAML line.
  WriteText(tmp / "ros.yaml",
            "image_width: 640\nimage_height: 480\ncamera_name: narrow_stereo\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
            "  data: [600.5, 0, 320, 0, 601, 240, 0, 0, 1]\ndistortion_model: plumb_bob\n"
            "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [-0.1, 0.01, 0, 0, 0]\n"
            "rectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
            "projection_matrix:\n  rows: 3\n  cols: 4\n  data: [600, 0, 320, 0, 0, 600, 240, 0, 0, 0, 1, 0]\n");
  const PinholeCamera b = ReadCamera(tmp / "ros.yaml");
  EXPECT_EQ(b.name, "narrow_stereo");
  EXPECT_EQ(b.fx, 600.5);
  EXPECT_EQ(b.fy, 601);
  EXPECT_EQ(b.distortion[0], -0.1);
}

TEST(CameraIo, BadCameraFiles) {
  TempDir tmp;
  const std::string head = "image_width: 640\nimage_height: 480\n";
  WriteText(tmp / "k34.yaml", head + "camera_matrix:\n  rows: 3\n  cols: 4\n  data: [1,0,0,0, 0,1,0,0, 0,0,1,0]\n");
  EXPECT_NE(ErrorOf([&] { ReadCamera(tmp / "k34.yaml"); }).find("camera_matrix is 3x4, expected 3x3"), std::string::npos);
  WriteText(tmp / "count.yaml", head + "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [1,0,0,0,1]\n");
  EXPECT_NE(ErrorOf([&] { ReadCamera(tmp / "count.yaml"); }).find("has 5 numbers for 3x3"), std::string::npos);
  WriteText(tmp / "dist.yaml", head + "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [600,0,320,0,600,240,0,0,1]\n"
                                      "distortion_coefficients:\n  rows: 1\n  cols: 3\n  data: [0.1, 0, 0]\n");
  EXPECT_NE(ErrorOf([&] { ReadCamera(tmp / "dist.yaml"); }).find("0, 4, 5, 8, 12 or 14"), std::string::npos);
  WriteText(tmp / "nosize.yaml", "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [600,0,320,0,600,240,0,0,1]\n");
  EXPECT_NE(ErrorOf([&] { ReadCamera(tmp / "nosize.yaml"); }).find("missing 'image_width'"), std::string::npos);
  WriteText(tmp / "garbage.yaml", "camera_matrix: [1, 2\n  : :\n");
  EXPECT_NE(ErrorOf([&] { ReadCamera(tmp / "garbage.yaml"); }).find("garbage.yaml"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadCamera(tmp / "missing.yaml"); }).find("cannot open file"), std::string::npos);
}

TEST(TargetMapIo, RoundTripAndErrors) {
  TempDir tmp;
  WriteText(tmp / "targets.yaml",
            "family: tag36h11\nrobots:\n"
            "  - robot: 1\n    T_body_cam: [0.1, 0, 0.3, 0.5, -0.5, 0.5, -0.5]\n"
            "    T_body_target: [0, 0, 0.4, 1, 0, 0, 0]\n"
            "    tags:\n      - { id: 0, size: 0.16 }\n"
            "      - { id: 1, size: 0.16, T_target_tag: [0.1, 0, -0.1, 0.7071, 0, 0.7071, 0] }\n"
            "  - robot: 0\n    tags:\n      - { id: 10, size: 0.2, T_target_tag: [1, 2, 0, 1, 0, 0, 0] }\n");
  const TargetMap m = ReadTargetMap(tmp / "targets.yaml");
  EXPECT_EQ(m.family, "tag36h11");
  ASSERT_EQ(m.tags.size(), 3u);
  EXPECT_EQ(m.FindTag(1)->robot, 1);
  EXPECT_EQ(m.FindTag(10)->robot, 0);
  EXPECT_TRUE(m.FindRobot(1)->has_camera);
  EXPECT_FALSE(m.FindRobot(0)->has_camera);
  EXPECT_NEAR((m.T_body_tag(*m.FindTag(0)).translation() - Vec3(0, 0, 0.4)).norm(), 0, 1e-12);
  WriteTargetMap(tmp / "again.yaml", m);
  const TargetMap m2 = ReadTargetMap(tmp / "again.yaml");
  EXPECT_TRUE(m2.FindTag(1)->T_target_tag.IsApprox(m.FindTag(1)->T_target_tag, 1e-12));
  EXPECT_TRUE(m2.FindRobot(1)->T_body_cam.IsApprox(m.FindRobot(1)->T_body_cam, 1e-12));

  WriteText(tmp / "dup.yaml", "robots:\n  - robot: 1\n    tags: [ { id: 3, size: 0.1 } ]\n"
                              "  - robot: 2\n    tags: [ { id: 3, size: 0.1 } ]\n");
  EXPECT_NE(ErrorOf([&] { ReadTargetMap(tmp / "dup.yaml"); }).find("tag 3 is already on robot 1"), std::string::npos);
  WriteText(tmp / "size.yaml", "robots:\n  - robot: 1\n    tags: [ { id: 3 } ]\n");
  EXPECT_NE(ErrorOf([&] { ReadTargetMap(tmp / "size.yaml"); }).find("robots[0].tags[0].size"), std::string::npos);
  WriteText(tmp / "quat.yaml", "robots:\n  - robot: 1\n    T_body_cam: [0, 0, 0, 1, 1, 0, 0]\n");
  EXPECT_NE(ErrorOf([&] { ReadTargetMap(tmp / "quat.yaml"); }).find("quaternion norm"), std::string::npos);
  WriteText(tmp / "pose6.yaml", "robots:\n  - robot: 1\n    T_body_cam: [0, 0, 0, 1, 0, 0]\n");
  EXPECT_NE(ErrorOf([&] { ReadTargetMap(tmp / "pose6.yaml"); }).find("[x, y, z, qw, qx, qy, qz]"), std::string::npos);
}

TEST(OverheadIo, RoundTrip) {
  TempDir tmp;
  OverheadCalibration c;
  c.T_world_cam = SE3(SO3::FromAxisAngle(Vec3(1, 0, 0), M_PI), Vec3(2, 2, 4));
  c.rms_px = 0.05;
  c.tag_ids = {10, 11};
  c.images = 1;
  WriteOverhead(tmp / "o.yaml", c);
  const OverheadCalibration r = ReadOverhead(tmp / "o.yaml");
  EXPECT_TRUE(r.T_world_cam.IsApprox(c.T_world_cam, 1e-12));
  EXPECT_EQ(r.rms_px, 0.05);
}

}  // namespace
}  // namespace mrloc
