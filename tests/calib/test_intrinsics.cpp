// Intrinsic calibration on rendered chessboard views of a known, distorted camera.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "calib/intrinsics.h"
#include "datasets/render/renderer.h"
#include "detect/synthetic.h"
#include "estimate/common/error.h"

namespace mrloc {
namespace {

std::vector<CalibrationView> BoardViews(const PinholeCamera& cam, int n, uint64_t seed) {
  Renderer renderer(cam);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<CalibrationView> views;
  const Mat3 flip = (Mat3() << 1, 0, 0, 0, -1, 0, 0, 0, -1).finished();
  for (int i = 0; i < n; ++i) {
    // Board facing the camera, tilted up to ~35°, spread over the image.
    const Mat3 R = flip * Eigen::AngleAxisd(0.6 * U(rng), Vec3::UnitX()).toRotationMatrix() *
                   Eigen::AngleAxisd(0.6 * U(rng), Vec3::UnitY()).toRotationMatrix() *
                   Eigen::AngleAxisd(0.3 * U(rng), Vec3::UnitZ()).toRotationMatrix();
    const double z = 0.55 + 0.15 * U(rng);
    const SE3 T(SO3::FromMatrix(R), Vec3(0.12 * U(rng), 0.08 * U(rng), z));
    // The whole board, margin included, inside the image.
    const TexturedQuad q = ChessboardQuad(9, 6, 0.03, T);
    std::vector<Vec3> outline;
    for (double sx : {-0.5, 0.5})
      for (double sy : {-0.5, 0.5}) outline.push_back(T * Vec3(sx * q.width, sy * q.height, 0));
    bool inside = true;
    for (const auto& u : ProjectPoints(cam, outline))
      inside &= u.x() > 5 && u.y() > 5 && u.x() < cam.width - 6 && u.y() < cam.height - 6;
    if (!inside) { --i; continue; }
    ImageEffects fx;
    fx.noise_sigma = 2;
    fx.background = 90;
    fx.seed = seed + static_cast<uint64_t>(i);
    views.push_back({"view" + std::to_string(i) + ".png",
                     renderer.Render(SE3(), {ChessboardQuad(9, 6, 0.03, T)}, fx)});
  }
  return views;
}

TEST(Intrinsics, BoardSpecParsing) {
  const BoardSpec b = BoardSpec::Parse("chessboard:9x6:0.025");
  EXPECT_EQ(b.cols, 9);
  EXPECT_EQ(b.rows, 6);
  EXPECT_DOUBLE_EQ(b.square, 0.025);
  for (const char* bad : {"chessboard:9x6", "charuco:9x6:0.02", "chessboard:9y6:0.02", "chessboard:1x6:0.02",
                          "chessboard:9x6:-1", "chessboard:9x6:0.02mm"})
    EXPECT_THROW(BoardSpec::Parse(bad), UsageError) << bad;
}

// The test: 15 views; fx, fy, cx, cy within 0.5 %, RMS below 0.3 px. Plus a blank view,
// an unreadable one and a view of another camera, which are reported and left out.
TEST(Intrinsics, RecoversCameraAndRejectsBadViews) {
  const PinholeCamera truth = test::Camera640(/*distorted=*/true);
  std::vector<CalibrationView> views = BoardViews(truth, 15, 100);
  PinholeCamera other = truth;
  other.fx = other.fy = 700;
  other.distortion = {0.3, 0, 0, 0, 0};
  views.push_back(BoardViews(other, 1, 900)[0]);
  views.back().name = "other_camera.png";
  views.push_back({"blank.png", cv::Mat(480, 640, CV_8UC1, cv::Scalar(128))});
  views.push_back({"unreadable.png", cv::Mat()});
  IntrinsicsOptions opt;
  opt.board = BoardSpec::Parse("chessboard:9x6:0.03");
  opt.max_view_rms_px = 0.5;
  const IntrinsicsResult r = CalibrateIntrinsics(views, opt);
  const PinholeCamera& c = r.camera;
  std::printf("fx %.3f fy %.3f cx %.3f cy %.3f k1 %.4f rms %.4f used %d\n", c.fx, c.fy, c.cx, c.cy,
              c.distortion[0], r.rms_px, r.used_views());
  EXPECT_NEAR(c.fx, truth.fx, 0.005 * truth.fx);
  EXPECT_NEAR(c.fy, truth.fy, 0.005 * truth.fy);
  EXPECT_NEAR(c.cx, truth.cx, 0.005 * truth.cx);
  EXPECT_NEAR(c.cy, truth.cy, 0.005 * truth.cy);
  EXPECT_NEAR(c.distortion[0], truth.distortion[0], 0.02);
  EXPECT_LT(r.rms_px, 0.3);
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  ASSERT_EQ(r.views.size(), 18u);
  EXPECT_EQ(r.used_views(), 15);
  for (int i = 0; i < 15; ++i) {
    EXPECT_TRUE(r.views[i].used) << r.views[i].rejection;
    EXPECT_LT(r.views[i].rms_px, 0.3);
  }
  EXPECT_FALSE(r.views[15].used);
  EXPECT_NE(r.views[15].rejection.find("reprojection RMS"), std::string::npos) << r.views[15].rejection;
  EXPECT_EQ(r.views[16].rejection, "board not found");
  EXPECT_EQ(r.views[17].rejection, "unreadable image");
}

TEST(Intrinsics, TooFewViewsIsAnInputError) {
  std::vector<CalibrationView> views = BoardViews(test::Camera640(), 2, 5);
  IntrinsicsOptions opt;
  opt.board = BoardSpec::Parse("chessboard:9x6:0.03");
  try {
    CalibrateIntrinsics(views, opt);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("found in 2 of 2 views"), std::string::npos) << e.what();
  }
}

// Issue 12, defect 2: one view of another size first in the list is rejected alone; the camera's
// size is the one most views share, or the one given.
TEST(Intrinsics, OddSizedFirstViewIsRejectedAlone) {
  const PinholeCamera cam = test::Camera640();
  std::vector<CalibrationView> views{{"small.png", cv::Mat(240, 320, CV_8UC1, cv::Scalar(90))}};
  for (auto& v : BoardViews(cam, 6, 7)) views.push_back(v);
  IntrinsicsOptions opt;
  opt.board = BoardSpec::Parse("chessboard:9x6:0.03");
  const IntrinsicsResult r = CalibrateIntrinsics(views, opt);
  EXPECT_EQ(r.used_views(), 6);
  EXPECT_EQ(r.camera.width, 640);
  EXPECT_EQ(r.camera.height, 480);
  EXPECT_EQ(r.views[0].rejection, "image size 320x240 differs from 640x480");
  // Given a size no view has, every view is rejected, and the failure carries each reason.
  opt.image_width = 800;
  opt.image_height = 600;
  try {
    CalibrateIntrinsics(views, opt);
    FAIL() << "expected CalibrationFailed";
  } catch (const CalibrationFailed& e) {
    ASSERT_EQ(e.views().size(), views.size());
    EXPECT_EQ(e.views()[1].rejection, "image size 640x480 differs from 800x600");
    const std::string table = ViewTable(e.views());
    EXPECT_EQ(table.rfind("view,used,rms_px,note\nsmall.png,0,,image size 320x240 differs from 800x600\n", 0), 0u)
        << table;
  }
  opt.image_height = 0;
  EXPECT_THROW(opt.Validate(), UsageError);
}

}  // namespace
}  // namespace mrloc
