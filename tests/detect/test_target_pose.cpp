// Tag and target pose, relative pose and covariance against rendered images of known truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "detect/apriltag.h"
#include "detect/synthetic.h"
#include "detect/target_pose.h"

namespace mrloc {
namespace {

constexpr double kDeg = M_PI / 180.0;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

TargetMap OneTagMap(int id, double size, int robot = 2) {
  TargetMap map;
  map.tags[id] = TagSpec{id, robot, size, SE3()};
  map.robots[robot] = RobotRig{};
  map.robots[robot].robot = robot;
  return map;
}

struct Frame {
  std::vector<TagObservation> obs;
  std::vector<TagDetection> dets;
};

Frame DetectAndObserve(const cv::Mat& img, const AprilTagDetector& det, const Undistorter& und,
                       const CornerRefineOptions& co = {}) {
  Frame f;
  f.dets = det.Detect(img);
  for (const auto& d : f.dets) f.obs.push_back(ObserveTag(img, d, und, co));
  return f;
}

// Noise-free images: the refined pose is exact up to rendering and edge-fit precision.
TEST(TargetPose, NoiseFreeRecovery) {
  for (bool distorted : {false, true}) {
    const PinholeCamera cam = test::Camera640(distorted);
    Renderer renderer(cam);
    Undistorter und(cam);
    TagFamily family("tag36h11");
    AprilTagDetector det(DetectorOptions{});
    const TargetMap map = OneTagMap(11, 0.16);
    std::mt19937_64 rng(3);
    for (int i = 0; i < 15; ++i) {
      const SE3 T = test::RandomTagPose(rng, cam, 0.16, 0.5, 2.0, 50 * kDeg);
      const cv::Mat img = renderer.Render(SE3(), {TagQuad(family, 11, 0.16, T)});
      const Frame f = DetectAndObserve(img, det, und);
      ASSERT_EQ(f.obs.size(), 1u);
      EXPECT_TRUE(f.obs[0].refined);
      const auto pose = EstimateTargetPose(2, f.obs, map, und, TargetPoseOptions{});
      ASSERT_TRUE(pose.has_value());
      const double d = T.translation().norm();
      EXPECT_LT((pose->T_cam_target.translation() - T.translation()).norm(), 2e-3 * d) << i << " " << distorted;
      EXPECT_LT(RotationDistance(pose->T_cam_target, T), 0.5 * kDeg) << i << " " << distorted;
      EXPECT_LT(pose->rms_px, 0.1);  // edge samples of an area-sampled render: ~0.05 px
      EXPECT_EQ(pose->tag_ids, std::vector<int>{11});
    }
  }
}

// The acceptance test of the issue: 640×480, f = 600 px, a 0.16 m tag at 0.5–4 m, viewing angles
// up to 60°, pixel noise σ = 2 grey levels. Then T_{B_i B_j} through the extrinsics.
// Study (hundreds of renders): protects against a target pose or extrinsic chain outside the
// issue's bounds of 1 % and 1°.
TEST(TargetPoseStudy, RelativePoseAccuracy) {
  const PinholeCamera cam = test::Camera640();
  Renderer renderer(cam);
  Undistorter und(cam);
  TagFamily family("tag36h11");
  AprilTagDetector det(DetectorOptions{});
  const TargetMap map = OneTagMap(4, 0.16);
  // Robot i's camera looks along body x, 0.3 m up; robot j's target sits 0.4 m above its body,
  // turned 90° about z.
  const Mat3 R_body_cam = (Mat3() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished();
  const SE3 T_bi_ci(SO3::FromMatrix(R_body_cam), Vec3(0.10, 0.02, 0.30));
  const SE3 T_bj_target(SO3::FromAxisAngle(Vec3::UnitZ(), M_PI / 2), Vec3(-0.05, 0.0, 0.40));
  std::mt19937_64 rng(2024);
  const int n = 200;
  int found = 0;
  std::vector<double> pos_rel, rot_deg, rel_pos_rel, rel_rot_deg, nees, nees_rel;
  int ambiguous = 0;
  for (int i = 0; i < n; ++i) {
    const SE3 T = test::RandomTagPose(rng, cam, 0.16, 0.5, 4.0, 60 * kDeg);
    ImageEffects fx;
    fx.noise_sigma = 2;
    fx.seed = static_cast<uint64_t>(i) + 1;
    const cv::Mat img = renderer.Render(SE3(), {TagQuad(family, 4, 0.16, T)}, fx);
    const Frame f = DetectAndObserve(img, det, und);
    const auto pose = EstimateTargetPose(2, f.obs, map, und, TargetPoseOptions{});
    if (!pose) continue;
    ++found;
    const double d = T.translation().norm();
    pos_rel.push_back((pose->T_cam_target.translation() - T.translation()).norm() / d);
    rot_deg.push_back(RotationDistance(pose->T_cam_target, T) / kDeg);
    // A wrong IPPE branch is never returned silently: it is flagged ambiguous.
    if (rot_deg.back() > 5) {
      EXPECT_TRUE(pose->ambiguous) << i << ": " << rot_deg.back() << " deg";
    }
    ambiguous += pose->ambiguous;
    const RelativePose rel = ComposeRelativePose(T_bi_ci, *pose, T_bj_target);
    const SE3 truth = T_bi_ci * T * T_bj_target.Inverse();
    rel_pos_rel.push_back((rel.T_bi_bj.translation() - truth.translation()).norm() / d);
    rel_rot_deg.push_back(RotationDistance(rel.T_bi_bj, truth) / kDeg);
    // The relative pose's error is the camera-frame error carried through the extrinsics.
    const Vec6 e_cam = (T.Inverse() * pose->T_cam_target).Log();
    const Vec6 e_rel = (truth.Inverse() * rel.T_bi_bj).Log();
    const Vec6 predicted = T_bj_target.Adjoint() * e_cam;
    if (!pose->ambiguous) {  // the poses mrloc detect writes to inter_robot.csv
      nees.push_back(e_cam.dot(pose->covariance.ldlt().solve(e_cam)));
      nees_rel.push_back(e_rel.dot(rel.covariance.ldlt().solve(e_rel)));
    }
    EXPECT_LT((e_rel - predicted).norm(), 1e-6 + 1e-3 * e_cam.norm()) << i;
  }
  double mn = 0, mr = 0;
  for (size_t i = 0; i < nees.size(); ++i) { mn += nees[i]; mr += nees_rel[i]; }
  mn /= static_cast<double>(nees.size());
  mr /= static_cast<double>(nees.size());
  // Conservative for most frames at σ = 2 grey levels, where the render's own ~0.05 px edge error
  // dominates the residuals (docs/detection.md): the median NEES is below χ²₆'s 5.35.
  std::printf("NEES mean %.2f median %.2f, rel %.2f\n", mn, Median(nees), mr);
  EXPECT_GT(Median(nees), 1.0);
  EXPECT_LT(Median(nees), 12.6);
  EXPECT_GE(found, 0.99 * n);
  EXPECT_LT(Median(pos_rel), 0.01);
  EXPECT_LT(Median(rot_deg), 1.0);
  EXPECT_LT(Median(rel_rot_deg), 1.0);
  EXPECT_LT(Median(rel_pos_rel), 0.01);
  RecordProperty("median_position_percent", std::to_string(100 * Median(pos_rel)));
  RecordProperty("median_rotation_deg", std::to_string(Median(rot_deg)));
  std::printf("recall %d/%d (%d ambiguous), median position %.3f%% of distance, rotation %.3f deg; T_BiBj %.3f%%, %.3f deg\n",
              found, n, ambiguous, 100 * Median(pos_rel), Median(rot_deg), 100 * Median(rel_pos_rel), Median(rel_rot_deg));
  EXPECT_LT(ambiguous, n / 5);  // single tags beyond ~2.5 m are often genuinely ambiguous
}

// Predicted covariance (from each frame's own edge residuals) against the empirical one over noise
// draws (σ = 8 grey levels, blur 0.8 px, where noise dominates the render's own edge error): the
// mean NEES ξᵀΣ⁻¹ξ is near 6 (the dimension) and each variance within a factor 2.
// Study (Monte Carlo over renders): protects against a predicted detection covariance that is
// over- or under-confident.
TEST(TargetPoseStudy, CovarianceMatchesEmpirical) {
  const PinholeCamera cam = test::Camera640();
  Renderer renderer(cam);
  Undistorter und(cam);
  TagFamily family("tag36h11");
  AprilTagDetector det(DetectorOptions{});
  const TargetMap map = OneTagMap(9, 0.16);
  const Mat3 flip = (Mat3() << 1, 0, 0, 0, -1, 0, 0, 0, -1).finished();
  const SE3 poses[] = {
      SE3(SO3::FromMatrix(flip * Eigen::AngleAxisd(0.5, Vec3::UnitY()).toRotationMatrix()), Vec3(0.05, -0.03, 1.2)),
      SE3(SO3::FromMatrix(flip * Eigen::AngleAxisd(-0.8, Vec3(1, 1, 0).normalized()).toRotationMatrix()), Vec3(-0.2, 0.1, 2.0)),
  };
  const int draws = 120;
  for (const SE3& T : poses) {
    std::vector<Vec6> errs;
    std::vector<Mat6> covs;
    const double s = 0.16;
    std::vector<TagObservation> all_obs;
    for (int i = 0; i < draws; ++i) {
      ImageEffects fx;
      fx.noise_sigma = 8;
      fx.blur_sigma = 0.8;
      fx.seed = 1000 + static_cast<uint64_t>(i);
      const cv::Mat img = renderer.Render(SE3(), {TagQuad(family, 9, s, T)}, fx);
      const Frame f = DetectAndObserve(img, det, und);
      ASSERT_EQ(f.obs.size(), 1u);
      all_obs.push_back(f.obs[0]);
    }
    const TargetPoseOptions opt;
    Vec6 mean_err = Vec6::Zero();
    for (const auto& o : all_obs) {
      const auto pose = EstimateTargetPose(2, {o}, map, und, opt);
      ASSERT_TRUE(pose.has_value());
      errs.push_back((T.Inverse() * pose->T_cam_target).Log());
      covs.push_back(pose->covariance);
      mean_err += errs.back() / draws;
    }
    Mat6 emp = Mat6::Zero();
    for (const auto& e : errs) emp += (e - mean_err) * (e - mean_err).transpose() / (draws - 1);
    double nees = 0;
    for (int i = 0; i < draws; ++i) {
      const Vec6 e = errs[i] - mean_err;
      nees += e.dot(covs[i].ldlt().solve(e)) / draws;
    }
    const Mat6 pred = covs[0];
    std::printf("edge rms %.4f px, NEES %.2f, var ratios emp/pred:", EstimateTargetPose(2, {all_obs[0]}, map, und, opt)->rms_px, nees);
    for (int k = 0; k < 6; ++k) std::printf(" %.2f", emp(k, k) / pred(k, k));
    std::printf("\n");
    EXPECT_GT(nees, 6 * 0.6);
    EXPECT_LT(nees, 6 * 1.6);
    for (int k = 0; k < 6; ++k) {
      EXPECT_GT(emp(k, k) / pred(k, k), 0.5) << k;
      EXPECT_LT(emp(k, k) / pred(k, k), 2.0) << k;
    }
  }
}

}  // namespace
}  // namespace mrloc

namespace mrloc {
namespace {

// A small, distant, nearly frontal single tag has two IPPE solutions that fit about equally: it
// is reported ambiguous. A second tag of the same target at another angle resolves it.
TEST(TargetPose, AmbiguityReportedAndResolvedByOtherTags) {
  const PinholeCamera cam = test::Camera640();
  Renderer renderer(cam);
  Undistorter und(cam);
  TagFamily family("tag36h11");
  AprilTagDetector det(DetectorOptions{});
  TargetMap map;
  map.robots[3].robot = 3;
  // Two faces of a box, 90° apart about the target's y axis.
  map.tags[20] = TagSpec{20, 3, 0.16, SE3()};
  map.tags[21] = TagSpec{21, 3, 0.16, SE3(SO3::FromAxisAngle(Vec3::UnitY(), M_PI / 2), Vec3(0.1, 0, -0.1))};
  const Mat3 flip = (Mat3() << 1, 0, 0, 0, -1, 0, 0, 0, -1).finished();
  const SE3 T_cam_target(SO3::FromMatrix(flip * Eigen::AngleAxisd(0.12, Vec3::UnitX()).toRotationMatrix()),
                         Vec3(0.02, 0.01, 3.8));
  int ambiguous_single = 0;
  for (int i = 0; i < 10; ++i) {
    ImageEffects fx;
    fx.noise_sigma = 6;
    fx.blur_sigma = 0.8;
    fx.seed = 50 + static_cast<uint64_t>(i);
    const cv::Mat img = renderer.Render(SE3(), {TagQuad(family, 20, 0.16, T_cam_target)}, fx);
    const Frame f = DetectAndObserve(img, det, und);
    ASSERT_EQ(f.obs.size(), 1u);
    const auto pose = EstimateTargetPose(3, f.obs, map, und, TargetPoseOptions{});
    ASSERT_TRUE(pose.has_value());
    ASSERT_TRUE(pose->has_alternative);
    EXPECT_GT(RotationDistance(pose->T_cam_target, pose->T_cam_target_alt), 2 * kDeg);
    ambiguous_single += pose->ambiguous;
    // Temporal consistency picks whichever branch is near the previous frame's pose.
    TargetPose p = *pose;
    if (p.ambiguous) {
      const double d_best = RotationDistance(p.T_cam_target, T_cam_target);
      const double d_alt = RotationDistance(p.T_cam_target_alt, T_cam_target);
      ASSERT_TRUE(ResolveByPrevious(&p, T_cam_target, 15 * kDeg)) << d_best << " " << d_alt;
      EXPECT_FALSE(p.ambiguous);
      EXPECT_NEAR(RotationDistance(p.T_cam_target, T_cam_target), std::min(d_best, d_alt), 1e-12);
      // Its own covariance goes with the chosen branch.
      EXPECT_EQ(p.covariance, d_alt < d_best ? pose->covariance_alt : pose->covariance);
      // A previous pose far from both branches decides nothing.
      TargetPose q = *pose;
      EXPECT_FALSE(ResolveByPrevious(&q, T_cam_target * SE3(SO3::FromAxisAngle(Vec3::UnitX(), 1.0), Vec3::Zero()),
                                     15 * kDeg));
      EXPECT_TRUE(q.ambiguous);
    }
  }
  EXPECT_GE(ambiguous_single, 5);

  // Turn the target so both faces are visible: 45° each.
  const SE3 T2 = T_cam_target * SE3(SO3::FromAxisAngle(Vec3::UnitY(), -M_PI / 4), Vec3::Zero());
  const SE3 T_near(T2.rotation(), Vec3(0.02, 0.01, 1.6));
  std::vector<TexturedQuad> quads;
  for (int id : {20, 21}) quads.push_back(TagQuad(family, id, 0.16, T_near * map.tags[id].T_target_tag));
  ImageEffects fx;
  fx.noise_sigma = 2;
  const cv::Mat img = renderer.Render(SE3(), quads, fx);
  const Frame f = DetectAndObserve(img, det, und);
  ASSERT_EQ(f.obs.size(), 2u);
  const auto pose = EstimateTargetPose(3, f.obs, map, und, TargetPoseOptions{});
  ASSERT_TRUE(pose.has_value());
  EXPECT_FALSE(pose->ambiguous);
  EXPECT_EQ(pose->tag_ids, (std::vector<int>{20, 21}));
  EXPECT_LT(RotationDistance(pose->T_cam_target, T_near), 0.3 * kDeg);
  EXPECT_LT((pose->T_cam_target.translation() - T_near.translation()).norm(), 0.005);
  // Another robot's tags are ignored; an unknown robot gives nothing.
  EXPECT_FALSE(EstimateTargetPose(7, f.obs, map, und, TargetPoseOptions{}).has_value());
}

// Partial occlusion and the image edge: a tag cut by either is not detected (or its pose is
// still right); tags elsewhere in the same image are unaffected.
TEST(TargetPose, OcclusionAndImageEdge) {
  const PinholeCamera cam = test::Camera640();
  Renderer renderer(cam);
  Undistorter und(cam);
  TagFamily family("tag36h11");
  AprilTagDetector det(DetectorOptions{});
  TargetMap map;
  for (int id : {1, 2, 3}) { map.tags[id] = TagSpec{id, id, 0.16, SE3()}; map.robots[id].robot = id; }
  const Mat3 flip = (Mat3() << 1, 0, 0, 0, -1, 0, 0, 0, -1).finished();
  const SE3 T1(SO3::FromMatrix(flip), Vec3(-0.45, 0.0, 1.5));   // occluded half
  const SE3 T2(SO3::FromMatrix(flip), Vec3(0.0, 0.0, 1.5));     // clear
  const SE3 T3(SO3::FromMatrix(flip), Vec3(0.78, 0.0, 1.5));    // cut by the right image edge
  ImageEffects fx;
  fx.noise_sigma = 2;
  const std::vector<Vec3> c1{T1.translation()};
  const Eigen::Vector2d u1 = ProjectPoints(cam, c1)[0];
  fx.occluders.push_back(cv::Rect(static_cast<int>(u1.x()) - 60, static_cast<int>(u1.y()) - 60, 60, 120));
  const cv::Mat img = renderer.Render(SE3(), {TagQuad(family, 1, 0.16, T1), TagQuad(family, 2, 0.16, T2),
                                              TagQuad(family, 3, 0.16, T3)}, fx);
  const Frame f = DetectAndObserve(img, det, und);
  const SE3 truth[] = {T1, T2, T3};
  bool saw2 = false;
  for (const auto& o : f.obs) {
    const auto pose = EstimateTargetPose(o.id, f.obs, map, und, TargetPoseOptions{});
    ASSERT_TRUE(pose.has_value());
    EXPECT_LT((pose->T_cam_target.translation() - truth[o.id - 1].translation()).norm(), 0.02) << o.id;
    saw2 |= o.id == 2;
  }
  EXPECT_TRUE(saw2);
}

}  // namespace
}  // namespace mrloc

namespace mrloc {
namespace {

// Darker, low-contrast, blurred and noisier images (and a distorted lens): still within the
// issue's bounds of 1 % of the distance and 1°.
// Study: protects against detection that holds only on clean, undistorted images.
TEST(TargetPoseStudy, BrightnessBlurAndDistortion) {
  const PinholeCamera cam = test::Camera640(/*distorted=*/true);
  Renderer renderer(cam);
  Undistorter und(cam);
  TagFamily family("tag36h11");
  AprilTagDetector det(DetectorOptions{});
  const TargetMap map = OneTagMap(2, 0.16);
  std::mt19937_64 rng(99);
  std::vector<double> pos, rot;
  for (int i = 0; i < 30; ++i) {
    const SE3 T = test::RandomTagPose(rng, cam, 0.16, 0.5, 2.5, 50 * kDeg);
    ImageEffects fx;
    fx.gain = 0.4;
    fx.offset = 30;
    fx.blur_sigma = 0.7;
    fx.noise_sigma = 3;
    fx.seed = 500 + static_cast<uint64_t>(i);
    const cv::Mat img = renderer.Render(SE3(), {TagQuad(family, 2, 0.16, T)}, fx);
    const Frame f = DetectAndObserve(img, det, und);
    ASSERT_EQ(f.obs.size(), 1u) << i;
    EXPECT_TRUE(f.obs[0].refined) << i;
    const auto pose = EstimateTargetPose(2, f.obs, map, und, TargetPoseOptions{});
    ASSERT_TRUE(pose.has_value());
    pos.push_back((pose->T_cam_target.translation() - T.translation()).norm() / T.translation().norm());
    rot.push_back(RotationDistance(pose->T_cam_target, T) / kDeg);
  }
  EXPECT_LT(Median(pos), 0.01);
  EXPECT_LT(Median(rot), 1.0);
}

}  // namespace
}  // namespace mrloc
