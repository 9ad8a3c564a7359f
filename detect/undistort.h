// Pixel ↔ ideal-pixel mapping of a PinholeCamera: "ideal" pixels are those of the same camera
// without distortion (u = fx·X/Z + cx), where pose estimation works.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "estimate/lie/types.h"
#include "estimate/sensors/camera.h"

namespace mrloc {

class Undistorter {
 public:
  explicit Undistorter(const PinholeCamera& camera);  // throws UsageError for an invalid camera

  // Ideal pixel coordinates of an image point; J_ideal_px (optional) is the 2×2 derivative,
  // by central differences of OpenCV's iterative inverse (identity without distortion).
  Eigen::Vector2d Undistort(const Eigen::Vector2d& px, Eigen::Matrix2d* J_ideal_px = nullptr) const;
  std::vector<Eigen::Vector2d> Undistort(const std::vector<Eigen::Vector2d>& px) const;

  // Ideal pixel projection of a camera-frame point, and its derivative (2×3).
  Eigen::Vector2d ProjectIdeal(const Vec3& p_cam, Eigen::Matrix<double, 2, 3>* J = nullptr) const;
  // The unit-depth ray (x, y, 1) through an ideal pixel.
  Vec3 Ray(const Eigen::Vector2d& ideal) const;

  const PinholeCamera& camera() const { return camera_; }

 private:
  PinholeCamera camera_;
};

}  // namespace mrloc
