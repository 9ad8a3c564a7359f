// The renderer: pixel-centre convention, area sampling, effects, visibility, chessboard geometry.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "datasets/render/renderer.h"

namespace mrloc {
namespace {

const Mat3 kFacing = (Mat3() << 1, 0, 0, 0, -1, 0, 0, 0, -1).finished();  // quad z toward the camera

PinholeCamera Cam100() {
  PinholeCamera c;
  c.width = c.height = 100;
  c.fx = c.fy = 100;
  c.cx = c.cy = 49.5;
  return c;
}

// A white rectangle at depth 1 whose image spans [u0, u1] × [v0, v1] (image coordinates).
TexturedQuad ImageRect(const PinholeCamera& c, double u0, double u1, double v0, double v1) {
  const double x0 = (u0 - c.cx) / c.fx, x1 = (u1 - c.cx) / c.fx;
  const double y0 = (v0 - c.cy) / c.fy, y1 = (v1 - c.cy) / c.fy;
  return PlainQuad(x1 - x0, y1 - y0, 255, SE3(SO3::FromMatrix(kFacing), Vec3((x0 + x1) / 2, (y0 + y1) / 2, 1)));
}

// OpenCV's convention: pixel (c, r) covers [c-½, c+½]; its value is the covered fraction.
TEST(Renderer, PixelCentreConvention) {
  const PinholeCamera cam = Cam100();
  ImageEffects fx;
  fx.background = 0;
  // Left edge through the centre of column 20, right edge on the boundary of columns 69 and 70;
  // top edge a quarter into row 30, bottom edge on the boundary of rows 59 and 60.
  const cv::Mat img = Renderer(cam).Render(SE3(), {ImageRect(cam, 20.0, 69.5, 29.75, 59.5)}, fx);
  const int r = 45, c = 45;
  EXPECT_EQ(img.at<uint8_t>(r, 19), 0);
  EXPECT_NEAR(img.at<uint8_t>(r, 20), 127.5, 1.0);
  EXPECT_EQ(img.at<uint8_t>(r, 21), 255);
  EXPECT_EQ(img.at<uint8_t>(r, 69), 255);
  EXPECT_EQ(img.at<uint8_t>(r, 70), 0);
  EXPECT_EQ(img.at<uint8_t>(29, c), 0);
  EXPECT_NEAR(img.at<uint8_t>(30, c), 0.75 * 255, 1.0);
  EXPECT_EQ(img.at<uint8_t>(59, c), 255);
  EXPECT_EQ(img.at<uint8_t>(60, c), 0);
  // A corner pixel: a quarter of (20.0, 29.75)'s pixel... half across × three quarters down.
  EXPECT_NEAR(img.at<uint8_t>(30, 20), 0.5 * 0.75 * 255, 1.5);
  // Total brightness equals the covered area (area sampling), to rounding.
  const double area = (69.5 - 20.0) * (59.5 - 29.75);
  EXPECT_NEAR(cv::sum(img)[0] / 255.0, area, 0.5);
}

TEST(Renderer, EffectsAreDeterministicAndAsSpecified) {
  const PinholeCamera cam = Cam100();
  Renderer renderer(cam);
  ImageEffects fx;
  fx.background = 100;
  fx.gain = 1.5;
  fx.offset = 10;
  cv::Mat img = renderer.Render(SE3(), {}, fx);
  EXPECT_EQ(cv::countNonZero(img != 160), 0);
  fx = ImageEffects{};
  fx.noise_sigma = 5;
  fx.seed = 7;
  const cv::Mat a = renderer.Render(SE3(), {}, fx), b = renderer.Render(SE3(), {}, fx);
  EXPECT_EQ(cv::countNonZero(a != b), 0);
  fx.seed = 8;
  EXPECT_GT(cv::countNonZero(a != renderer.Render(SE3(), {}, fx)), 5000);
  cv::Scalar mean, sd;
  cv::meanStdDev(a, mean, sd);
  EXPECT_NEAR(mean[0], 128, 0.2);
  EXPECT_NEAR(sd[0], 5, 0.15);
  // Occluders are painted over the scene; blur smooths an edge symmetrically.
  fx = ImageEffects{};
  fx.background = 0;
  fx.occluders = {cv::Rect(40, 40, 10, 10)};
  fx.occluder_value = 77;
  img = renderer.Render(SE3(), {ImageRect(cam, 29.5, 69.5, 29.5, 69.5)}, fx);
  EXPECT_EQ(img.at<uint8_t>(45, 45), 77);
  EXPECT_EQ(img.at<uint8_t>(35, 35), 255);
  fx = ImageEffects{};
  fx.background = 0;
  fx.blur_sigma = 1.0;
  img = renderer.Render(SE3(), {ImageRect(cam, 49.5, 99.5, -0.5, 99.5)}, fx);
  EXPECT_NEAR(img.at<uint8_t>(50, 49) + img.at<uint8_t>(50, 50), 255, 2);  // symmetric about 49.5
  EXPECT_GT(img.at<uint8_t>(50, 49), 40);
}

TEST(Renderer, VisibilityAndDepthOrder) {
  const PinholeCamera cam = Cam100();
  Renderer renderer(cam);
  ImageEffects fx;
  fx.background = 0;
  // Seen from behind: nothing.
  const SE3 away(SO3(), Vec3(0, 0, 1));  // quad z along camera z: its back faces the camera
  EXPECT_EQ(cv::countNonZero(renderer.Render(SE3(), {PlainQuad(1, 1, 255, away)}, fx)), 0);
  // A nearer quad hides a farther one, whatever the list order.
  const TexturedQuad near_q = PlainQuad(0.2, 0.2, 50, SE3(SO3::FromMatrix(kFacing), Vec3(0, 0, 1)));
  const TexturedQuad far_q = PlainQuad(2, 2, 200, SE3(SO3::FromMatrix(kFacing), Vec3(0, 0, 2)));
  EXPECT_EQ(renderer.Render(SE3(), {near_q, far_q}, fx).at<uint8_t>(50, 50), 50);
  EXPECT_EQ(renderer.Render(SE3(), {far_q, near_q}, fx).at<uint8_t>(50, 50), 50);
  EXPECT_EQ(renderer.Render(SE3(), {far_q, near_q}, fx).at<uint8_t>(50, 2), 200);
  // At equal depth the later quad is drawn over (a tag on a floor).
  const TexturedQuad decal = PlainQuad(0.2, 0.2, 90, SE3(SO3::FromMatrix(kFacing), Vec3(0, 0, 2)));
  EXPECT_EQ(renderer.Render(SE3(), {far_q, decal}, fx).at<uint8_t>(50, 50), 90);
  // Moving the camera is moving the scene the other way.
  const SE3 T_world_cam(SO3(), Vec3(0.1, 0, 0));
  const SE3 shifted(SO3::FromMatrix(kFacing), Vec3(-0.1, 0, 1));
  EXPECT_EQ(cv::countNonZero(renderer.Render(T_world_cam, {near_q}, fx) != renderer.Render(SE3(), {PlainQuad(0.2, 0.2, 50, shifted)}, fx)), 0);
}

// The chessboard's inner corners are where ChessboardCorner says, to the pixel convention:
// OpenCV's cornerSubPix finds them with no mean offset (< 0.05 px) and within 0.2 px each.
TEST(Renderer, ChessboardCornersWhereProjected) {
  PinholeCamera cam;
  cam.width = 640; cam.height = 480; cam.fx = cam.fy = 600; cam.cx = 319.5; cam.cy = 239.5;
  cam.distortion = {-0.2, 0.05, 0, 0, 0};
  const SE3 T(SO3::FromMatrix(kFacing * Eigen::AngleAxisd(0.3, Vec3::UnitY()).toRotationMatrix()), Vec3(0.02, 0.01, 0.6));
  ImageEffects fx;
  fx.background = 90;
  const cv::Mat img = Renderer(cam).Render(SE3(), {ChessboardQuad(9, 6, 0.03, T)}, fx);
  std::vector<cv::Point2f> found;
  ASSERT_TRUE(cv::findChessboardCorners(img, cv::Size(9, 6), found));
  cv::cornerSubPix(img, found, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 50, 1e-4));
  std::vector<Vec3> pts;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 9; ++j) pts.push_back(T * ChessboardCorner(9, 6, 0.03, i, j));
  const auto truth = ProjectPoints(cam, pts);
  // OpenCV may number from either end; compare with the nearer ordering.
  double fwd = 0, rev = 0;
  Eigen::Vector2d mean_f = Eigen::Vector2d::Zero(), mean_r = Eigen::Vector2d::Zero();
  for (size_t k = 0; k < truth.size(); ++k) {
    const size_t r = truth.size() - 1 - k;
    const Eigen::Vector2d ef(found[k].x - truth[k].x(), found[k].y - truth[k].y());
    const Eigen::Vector2d er(found[r].x - truth[k].x(), found[r].y - truth[k].y());
    fwd = std::max(fwd, ef.norm());
    rev = std::max(rev, er.norm());
    mean_f += ef / static_cast<double>(truth.size());
    mean_r += er / static_cast<double>(truth.size());
  }
  EXPECT_LT(std::min(fwd, rev), 0.2);
  EXPECT_LT((fwd < rev ? mean_f : mean_r).norm(), 0.05);  // a ½-px convention error would be 0.7
}

}  // namespace
}  // namespace mrloc
