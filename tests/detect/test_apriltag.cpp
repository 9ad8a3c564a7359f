// The apriltag wrapper: corner order and pixel convention against rendered tags of known pose.
#include <gtest/gtest.h>

#include <cmath>

#include "datasets/render/renderer.h"
#include "detect/apriltag.h"
#include "detect/corners.h"
#include "estimate/common/error.h"

namespace mrloc {
namespace {

PinholeCamera Cam640() {
  PinholeCamera c;
  c.width = 640; c.height = 480; c.fx = 600; c.fy = 600; c.cx = 319.5; c.cy = 239.5;
  return c;
}

// A tag facing the camera: tag z toward the camera, tag y up (= camera -y).
SE3 FacingCamera(const Vec3& t_cam_tag, double yaw = 0.0, double pitch = 0.0) {
  const Mat3 flip = (Mat3() << 1, 0, 0, 0, -1, 0, 0, 0, -1).finished();
  const Mat3 R = flip * Eigen::AngleAxisd(yaw, Vec3::UnitY()).toRotationMatrix() *
                 Eigen::AngleAxisd(pitch, Vec3::UnitX()).toRotationMatrix();
  return SE3(SO3::FromMatrix(R), t_cam_tag);
}

TEST(AprilTag, FamiliesAndBitmaps) {
  for (const auto& name : TagFamilyNames()) {
    TagFamily f(name);
    EXPECT_GT(f.num_codes(), 0) << name;
    const cv::Mat b = f.Bitmap(0);
    EXPECT_EQ(b.rows, f.total_width()) << name;
  }
  TagFamily f("tag36h11");
  EXPECT_EQ(f.num_codes(), 587);
  EXPECT_EQ(f.width_at_border(), 8);
  EXPECT_EQ(f.total_width(), 10);
  // The quiet zone is white and the border black.
  const cv::Mat b = f.Bitmap(3);
  EXPECT_EQ(b.at<uint8_t>(0, 0), 255);
  EXPECT_EQ(b.at<uint8_t>(1, 1), 0);
  EXPECT_THROW(f.Bitmap(587), UsageError);
  EXPECT_THROW(TagFamily("tag99h99"), UsageError);
  DetectorOptions o;
  o.decimate = 0.5;
  EXPECT_THROW(o.Validate(), UsageError);
}

// Corners come back in tag-frame order (TL, TR, BR, BL as read) at the projected tag corners,
// in OpenCV's pixel convention: noise-free, sharp, mean error well below 0.05 px.
TEST(AprilTag, CornerOrderAndPixelConvention) {
  const PinholeCamera cam = Cam640();
  Renderer renderer(cam);
  TagFamily family("tag36h11");
  AprilTagDetector detector(DetectorOptions{});
  const double s = 0.16;
  Undistorter und(cam);
  double sum_dx = 0, sum_dy = 0, max_err = 0, max_refined = 0;
  int n = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const SE3 T_cam_tag = FacingCamera(Vec3(0.05 * trial - 0.12, 0.03 * trial - 0.07, 0.9 + 0.1 * trial),
                                       0.3 * (trial % 3) - 0.3, 0.2 * (trial % 2) - 0.1);
    const cv::Mat img = renderer.Render(SE3::Identity(), {TagQuad(family, 7 + trial, s, T_cam_tag)});
    const auto dets = detector.Detect(img);
    ASSERT_EQ(dets.size(), 1u) << trial;
    EXPECT_EQ(dets[0].id, 7 + trial);
    const Vec3 obj[4] = {{-s / 2, s / 2, 0}, {s / 2, s / 2, 0}, {s / 2, -s / 2, 0}, {-s / 2, -s / 2, 0}};
    std::vector<Vec3> pc;
    for (const Vec3& p : obj) pc.push_back(T_cam_tag * p);
    const auto truth = ProjectPoints(cam, pc);
    const TagObservation obs = ObserveTag(img, dets[0], und, CornerRefineOptions{});
    EXPECT_TRUE(obs.refined);
    for (int k = 0; k < 4; ++k) {
      max_refined = std::max(max_refined, (obs.ideal[k] - truth[k]).norm());
      const Eigen::Vector2d e = dets[0].corners[k] - truth[k];
      sum_dx += e.x(); sum_dy += e.y(); ++n;
      max_err = std::max(max_err, e.norm());
    }
  }
  EXPECT_LT(max_err, 0.5);       // apriltag's own corners: 0.1–0.3 px off
  EXPECT_LT(max_refined, 0.02);  // mrloc's edge refinement (detect/corners.h): ~0.005 px
  EXPECT_LT(std::abs(sum_dx / n), 0.05);
  EXPECT_LT(std::abs(sum_dy / n), 0.05);
}

TEST(AprilTag, ColourInputAndEmptyImage) {
  AprilTagDetector detector(DetectorOptions{});
  cv::Mat blank(100, 120, CV_8UC3, cv::Scalar(90, 90, 90));
  EXPECT_TRUE(detector.Detect(blank).empty());
  cv::Mat f32(10, 10, CV_32FC1);
  EXPECT_THROW(detector.Detect(f32), UsageError);
}

}  // namespace
}  // namespace mrloc
