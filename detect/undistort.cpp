#include "detect/undistort.h"

#include <opencv2/calib3d.hpp>

#include "estimate/common/error.h"

namespace mrloc {

Undistorter::Undistorter(const PinholeCamera& camera) : camera_(camera) {
  const std::string problem = camera.Problem();
  if (!problem.empty()) throw UsageError("camera: " + problem);
}

std::vector<Eigen::Vector2d> Undistorter::Undistort(const std::vector<Eigen::Vector2d>& px) const {
  std::vector<Eigen::Vector2d> out;
  out.reserve(px.size());
  if (!camera_.HasDistortion() || px.empty()) {
    out = px;
    return out;
  }
  std::vector<cv::Point2d> src, dst;
  src.reserve(px.size());
  for (const auto& p : px) src.emplace_back(p.x(), p.y());
  const cv::Matx33d K(camera_.fx, 0, camera_.cx, 0, camera_.fy, camera_.cy, 0, 0, 1);
  cv::undistortPoints(src, dst, K, camera_.distortion, cv::noArray(), K,
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-14));
  for (const auto& q : dst) out.emplace_back(q.x, q.y);
  return out;
}

Eigen::Vector2d Undistorter::Undistort(const Eigen::Vector2d& px, Eigen::Matrix2d* J_ideal_px) const {
  if (!camera_.HasDistortion()) {
    if (J_ideal_px) J_ideal_px->setIdentity();
    return px;
  }
  if (!J_ideal_px) return Undistort(std::vector<Eigen::Vector2d>{px})[0];
  const double h = 0.25;
  const auto q = Undistort(std::vector<Eigen::Vector2d>{
      px, px + Eigen::Vector2d(h, 0), px - Eigen::Vector2d(h, 0), px + Eigen::Vector2d(0, h), px - Eigen::Vector2d(0, h)});
  J_ideal_px->col(0) = (q[1] - q[2]) / (2 * h);
  J_ideal_px->col(1) = (q[3] - q[4]) / (2 * h);
  return q[0];
}

Eigen::Vector2d Undistorter::ProjectIdeal(const Vec3& p, Eigen::Matrix<double, 2, 3>* J) const {
  const double iz = 1.0 / p.z();
  if (J) {
    *J << camera_.fx * iz, 0, -camera_.fx * p.x() * iz * iz,
          0, camera_.fy * iz, -camera_.fy * p.y() * iz * iz;
  }
  return Eigen::Vector2d(camera_.fx * p.x() * iz + camera_.cx, camera_.fy * p.y() * iz + camera_.cy);
}

Vec3 Undistorter::Ray(const Eigen::Vector2d& ideal) const {
  return Vec3((ideal.x() - camera_.cx) / camera_.fx, (ideal.y() - camera_.cy) / camera_.fy, 1.0);
}

}  // namespace mrloc
