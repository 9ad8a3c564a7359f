// Shared synthetic scenes for the detect tests: cameras, random target poses in view.
#pragma once

#include <cmath>
#include <random>

#include "datasets/render/renderer.h"
#include "estimate/lie/se3.h"

namespace mrloc::test {

// The camera: 640×480, f = 600 px, centred (OpenCV convention: (W-1)/2, (H-1)/2).
inline PinholeCamera Camera640(bool distorted = false) {
  PinholeCamera c;
  c.width = 640; c.height = 480; c.fx = 600; c.fy = 600; c.cx = 319.5; c.cy = 239.5;
  if (distorted) c.distortion = {-0.25, 0.08, 0.001, -0.0015, -0.01};
  return c;
}

// A rotation whose z axis is `z` (unit), with a roll angle about it.
inline Mat3 FrameWithZ(const Vec3& z, double roll) {
  Vec3 x = Vec3::UnitX() - z * z.x();
  if (x.norm() < 1e-6) x = Vec3::UnitY() - z * z.y();
  x.normalize();
  const Vec3 y = z.cross(x);
  Mat3 R;
  R << x, y, z;
  return R * Eigen::AngleAxisd(roll, Vec3::UnitZ()).toRotationMatrix();
}

// A random T_cam_tag: distance in [dmin, dmax] along a ray into the image, the tag normal at
// `angle` in [0, max_angle] from the line of sight, random roll; all four corners of a tag of
// `size` at least `margin` px inside the image.
inline SE3 RandomTagPose(std::mt19937_64& rng, const PinholeCamera& cam, double size, double dmin,
                         double dmax, double max_angle, double margin = 8, double* angle_out = nullptr) {
  std::uniform_real_distribution<double> U(0, 1);
  for (int attempt = 0; attempt < 10000; ++attempt) {
    const double d = dmin + (dmax - dmin) * U(rng);
    const double u = margin + (cam.width - 2 * margin) * U(rng), v = margin + (cam.height - 2 * margin) * U(rng);
    const Vec3 ray = Vec3((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1).normalized();
    const double angle = max_angle * std::sqrt(U(rng));
    const double az = 2 * M_PI * U(rng);
    const Mat3 R0 = FrameWithZ(-ray, 0);
    const Vec3 axis = R0 * Vec3(std::cos(az), std::sin(az), 0);
    const Mat3 R = Eigen::AngleAxisd(angle, axis).toRotationMatrix() * FrameWithZ(-ray, 2 * M_PI * U(rng));
    const SE3 T(SO3::FromMatrix(R), d * ray);
    const Vec3 obj[4] = {{-size / 2, size / 2, 0}, {size / 2, size / 2, 0}, {size / 2, -size / 2, 0}, {-size / 2, -size / 2, 0}};
    std::vector<Vec3> pc;
    for (const Vec3& p : obj) pc.push_back(T * p);
    bool inside = true;
    for (const auto& q : ProjectPoints(cam, pc))
      if (q.x() < margin || q.y() < margin || q.x() > cam.width - 1 - margin || q.y() > cam.height - 1 - margin) inside = false;
    if (!inside) continue;
    if (angle_out) *angle_out = angle;
    return T;
  }
  return SE3::Identity();
}

}  // namespace mrloc::test
