// Synthetic camera images of planar textured quads (AprilTags, chessboards, floors) at known poses,
// for tests with known truth and for simulated recorded runs.
//
// Pixel convention: OpenCV's (estimate/sensors/camera.h): pixel (c, r) is the square
// [c-½, c+½]×[r-½, r+½], its centre at (c, r). A pixel's value is the area average of the scene
// over that square (supersampled where the pixel is not inside one texel of one quad), so edges
// are sub-pixel correct; tests/datasets/test_renderer.cpp checks the convention.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "estimate/lie/se3.h"
#include "estimate/sensors/camera.h"
#include "estimate/sensors/target_map.h"

namespace mrloc {

class TagFamily;

// A one-sided planar rectangle with a texture. At equal depth a later quad is drawn over an
// earlier one (tags on a floor). Quad frame: centre at the origin, the quad in the
// plane z = 0, x to the right and y up as the texture is read, visible from z > 0.
struct TexturedQuad {
  SE3 T_world_quad;    // maps quad-frame points into the world frame
  double width = 0;    // metres along quad x
  double height = 0;   // metres along quad y
  cv::Mat texture;     // CV_8UC1; row 0 at y = +height/2, column 0 at x = -width/2; texels are
                       // sharp-edged rectangles (nearest sampling)
};

// What happens to the image after the scene is sampled, in this order: occluders, gain/offset,
// blur, noise, rounding to 8 bits.
struct ImageEffects {
  double background = 128;           // grey level where no quad is hit
  std::vector<cv::Rect> occluders;   // image rectangles painted over the scene
  double occluder_value = 40;        // their grey level
  double gain = 1.0;                 // brightness: I' = gain·I + offset
  double offset = 0.0;
  double blur_sigma = 0.0;           // Gaussian blur, pixels (0 = none)
  double noise_sigma = 0.0;          // additive Gaussian pixel noise, grey levels
  uint64_t seed = 0;                 // of the noise
};

class Renderer {
 public:
  // supersample: n×n samples per pixel where a pixel straddles an edge.
  explicit Renderer(const PinholeCamera& camera, int supersample = 8);

  // An 8-bit grey image of the quads seen from a camera at T_world_cam (camera-frame points into
  // the world; OpenCV camera axes: x right, y down, z forward).
  cv::Mat Render(const SE3& T_world_cam, const std::vector<TexturedQuad>& quads,
                 const ImageEffects& effects = {}) const;

  const PinholeCamera& camera() const { return camera_; }

 private:
  PinholeCamera camera_;
  int supersample_;
  cv::Mat corner_rays_;  // (H+1)×(W+1) CV_64FC2: normalised undistorted coordinates of pixel corners
};

// The printed tag `id` of `family` whose detected square has edge `size`, quiet zone included.
TexturedQuad TagQuad(const TagFamily& family, int id, double size, const SE3& T_world_tag);

// Every tag of `robot` in `map`, for the robot's body at T_world_body.
void AppendRobotTags(const TargetMap& map, const TagFamily& family, int robot,
                     const SE3& T_world_body, std::vector<TexturedQuad>* quads);

// A chessboard with cols×rows inner corners, squares of `square` metres and a one-square white
// margin. Corner (i, j) (row i from the top, column j from the left) is at ChessboardCorner(...).
TexturedQuad ChessboardQuad(int cols, int rows, double square, const SE3& T_world_board);
Vec3 ChessboardCorner(int cols, int rows, double square, int i, int j);  // in the board's quad frame

// A uniform quad (a floor, a wall, an occluding object).
TexturedQuad PlainQuad(double width, double height, double grey, const SE3& T_world_quad);

// The projection of camera-frame points with the camera's distortion (cv::projectPoints).
std::vector<Eigen::Vector2d> ProjectPoints(const PinholeCamera& camera,
                                           const std::vector<Vec3>& p_cam);

}  // namespace mrloc
