// Overhead ground truth on a rendered 1280×960 view of a 4×4 m floor: the camera's pose from floor
// tags, then each robot's planar pose from its top tag.
#include <gtest/gtest.h>

#include <cmath>

#include "datasets/render/renderer.h"
#include "detect/apriltag.h"
#include "detect/overhead.h"
#include "detect/target_pose.h"

namespace mrloc {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct Scene {
  PinholeCamera cam;
  SE3 T_world_cam;
  TargetMap map;
};

Scene MakeScene() {
  Scene s;
  s.cam.width = 1280; s.cam.height = 960;
  s.cam.fx = s.cam.fy = 800; s.cam.cx = 639.5; s.cam.cy = 479.5;
  s.cam.distortion = {-0.05, 0.01, 0, 0, 0};
  // Looking down from 4 m, tilted 3°.
  const Mat3 down = (Mat3() << 1, 0, 0, 0, -1, 0, 0, 0, -1).finished();
  s.T_world_cam = SE3(SO3::FromMatrix(Eigen::AngleAxisd(3 * kDeg, Vec3(1, 1, 0).normalized()).toRotationMatrix() * down),
                      Vec3(0.1, -0.05, 4.0));
  s.map.robots[0].robot = 0;
  int id = 100;
  for (double x : {-1.7, 1.7})
    for (double y : {-1.7, 1.7}) {
      s.map.tags[id] = TagSpec{id, 0, 0.3, SE3(SO3::FromAxisAngle(Vec3::UnitZ(), 0.3 * id), Vec3(x, y, 0))};
      ++id;
    }
  for (int r = 1; r <= 3; ++r) {
    s.map.robots[r].robot = r;
    s.map.robots[r].T_body_target = SE3(SO3(), Vec3(0, 0, 0.3));  // top of the robot, 0.3 m up
    s.map.tags[r] = TagSpec{r, r, 0.2, SE3()};                     // facing up, x along body x
  }
  return s;
}

cv::Mat RenderFloor(const Scene& s, const TagFamily& family, const std::vector<SE3>& T_world_body, uint64_t seed) {
  std::vector<TexturedQuad> quads{PlainQuad(5, 5, 170, SE3())};
  for (int id : s.map.TagsOf(0)) quads.push_back(TagQuad(family, id, 0.3, s.map.tags.at(id).T_target_tag));
  for (int r = 1; r <= 3; ++r) AppendRobotTags(s.map, family, r, T_world_body[r - 1], &quads);
  ImageEffects fx;
  fx.noise_sigma = 2;
  fx.seed = seed;
  return Renderer(s.cam).Render(s.T_world_cam, quads, fx);
}

std::vector<TagObservation> Observe(const cv::Mat& img, const Undistorter& und) {
  AprilTagDetector det(DetectorOptions{});
  std::vector<TagObservation> obs;
  for (const auto& d : det.Detect(img)) obs.push_back(ObserveTag(img, d, und, CornerRefineOptions{}));
  return obs;
}

// Study (rendered images end to end): protects against a wrong overhead pose or a planar truth
// off by the apriltag half-pixel convention.
TEST(OverheadStudy, CalibrateThenGroundTruth) {
  const Scene s = MakeScene();
  TagFamily family("tag36h11");
  Undistorter und(s.cam);
  std::vector<SE3> bodies{SE3(SO3::FromAxisAngle(Vec3::UnitZ(), 0.4), Vec3(-1.2, 0.8, 0)),
                          SE3(SO3::FromAxisAngle(Vec3::UnitZ(), -2.5), Vec3(0.3, -1.1, 0)),
                          SE3(SO3::FromAxisAngle(Vec3::UnitZ(), 3.1), Vec3(0.9, 1.2, 0))};
  const cv::Mat img = RenderFloor(s, family, bodies, 1);
  const auto obs = Observe(img, und);
  for (const auto& o : obs) std::printf("%d ", o.id);
  std::printf("\n");
  ASSERT_EQ(obs.size(), 7u);

  // The overhead camera's pose from the 4 floor tags (robot 0's target frame is the world).
  const auto floor = EstimateTargetPose(0, obs, s.map, und, TargetPoseOptions{});
  ASSERT_TRUE(floor.has_value());
  const SE3 T_world_cam = floor->T_cam_target.Inverse();
  EXPECT_LT((T_world_cam.translation() - s.T_world_cam.translation()).norm(), 0.01);
  EXPECT_LT(RotationDistance(T_world_cam, s.T_world_cam), 0.05 * kDeg);
  EXPECT_EQ(floor->tag_ids.size(), 4u);

  for (int step = 0; step < 2; ++step) {
    const cv::Mat im = step == 0 ? img : RenderFloor(s, family, bodies, 2);
    const auto o = step == 0 ? obs : Observe(im, und);
    for (int r = 1; r <= 3; ++r) {
      const auto p = EstimatePlanarPose(r, o, s.map, und, T_world_cam, OverheadOptions{});
      ASSERT_TRUE(p.has_value()) << r;
      const SE3& T = bodies[r - 1];
      const double heading = std::atan2(T.rotation().matrix()(1, 0), T.rotation().matrix()(0, 0));
      const double dpos = std::hypot(p->x - T.translation().x(), p->y - T.translation().y());
      const double dhead = std::abs(std::remainder(p->heading - heading, 2 * M_PI));
      std::printf("robot %d: position error %.2f mm, heading error %.3f deg, sd %.2f mm\n", r, 1e3 * dpos,
                  dhead / kDeg, 1e3 * std::sqrt(p->covariance(0, 0)));
      EXPECT_LT(dpos, 0.005) << r;
      EXPECT_LT(dhead, 0.5 * kDeg) << r;
      EXPECT_EQ(p->z, 0.0);
      EXPECT_TRUE(std::isfinite(p->covariance(2, 2)));
    }
    for (auto& b : bodies) b = b * SE3(SO3::FromAxisAngle(Vec3::UnitZ(), 0.2), Vec3(0.15, 0.05, 0));
  }
  EXPECT_FALSE(EstimatePlanarPose(9, obs, s.map, und, T_world_cam, OverheadOptions{}).has_value());
}

}  // namespace
}  // namespace mrloc
