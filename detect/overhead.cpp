#include "detect/overhead.h"

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include "detect/pose_residuals.h"
#include "estimate/common/error.h"

namespace mrloc {

void OverheadOptions::Validate() const {
  if (!std::isfinite(body_z)) throw UsageError("overhead body_z must be finite");
  if (!(corner_sigma_px > 0)) throw UsageError("overhead corner_sigma_px must be > 0");
  if (!(max_rms_px > 0)) throw UsageError("overhead max_rms_px must be > 0");
  if (max_iterations < 1) throw UsageError("overhead max_iterations must be >= 1");
}

SE3 PlanarPose::T_world_body() const {
  return SE3(SO3::FromAxisAngle(Vec3::UnitZ(), heading), Vec3(x, y, z));
}

std::optional<PlanarPose> EstimatePlanarPose(int robot, const std::vector<TagObservation>& tags,
                                             const TargetMap& map, const Undistorter& und,
                                             const SE3& T_world_cam, const OverheadOptions& options) {
  using Vec2 = Eigen::Vector2d;
  std::vector<detail::TagCornersX> tc;  // corners in the body frame
  PlanarPose pose;
  pose.robot = robot;
  pose.z = options.body_z;
  for (const TagObservation& t : tags) {
    const TagSpec* spec = map.FindTag(t.id);
    if (!spec || spec->robot != robot) continue;
    pose.tag_ids.push_back(t.id);
    detail::TagCornersX c{&t, detail::SquareCorners(spec->size)};
    const SE3 T_body_tag = map.T_body_tag(*spec);
    for (auto& p : c.corners_x) p = T_body_tag * p;
    tc.push_back(c);
  }
  if (tc.empty()) return std::nullopt;

  // Initial (x, y, θ): corner rays meet the corners' known heights; 2-D Procrustes body → world.
  const Mat3 Rwc = T_world_cam.rotation().matrix();
  const Vec3 o = T_world_cam.translation();
  std::vector<Vec2> a, q;
  for (const auto& t : tc)
    for (int k = 0; k < 4; ++k) {
      const Vec3 d = Rwc * und.Ray(t.obs->ideal[k]);
      const double h = t.corners_x[k].z() + options.body_z;
      if (std::abs(d.z()) < 1e-9) continue;
      const double lam = (h - o.z()) / d.z();
      if (!(lam > 0)) continue;
      const Vec3 p = o + lam * d;
      a.emplace_back(t.corners_x[k].x(), t.corners_x[k].y());
      q.emplace_back(p.x(), p.y());
    }
  Eigen::Vector3d s(0, 0, 0);
  if (a.size() >= 2) {
    Vec2 ma = Vec2::Zero(), mq = Vec2::Zero();
    for (size_t i = 0; i < a.size(); ++i) { ma += a[i]; mq += q[i]; }
    ma /= static_cast<double>(a.size());
    mq /= static_cast<double>(a.size());
    double sc = 0, ss = 0;
    for (size_t i = 0; i < a.size(); ++i) {
      const Vec2 u = a[i] - ma, v = q[i] - mq;
      sc += u.dot(v);
      ss += u.x() * v.y() - u.y() * v.x();
    }
    s[2] = std::atan2(ss, sc);
    const Vec2 t = mq - Eigen::Rotation2Dd(s[2]).toRotationMatrix() * ma;
    s[0] = t.x();
    s[1] = t.y();
  }
  const SE3 T_cam_world = T_world_cam.Inverse();
  const Mat3 Rcw = T_cam_world.rotation().matrix();
  const double z0 = options.body_z;
  auto lin = [&](const Eigen::Vector3d& st, bool jac) {
    const double c = std::cos(st[2]), sn = std::sin(st[2]);
    return detail::Linearise<3>(tc, und, [&](const Vec3& pb, Vec3* pc, Eigen::Matrix3d* J) {
      const Vec3 pw(c * pb.x() - sn * pb.y() + st[0], sn * pb.x() + c * pb.y() + st[1], pb.z() + z0);
      *pc = T_cam_world * pw;
      Eigen::Matrix3d Jw;
      Jw.col(0) = Vec3::UnitX();
      Jw.col(1) = Vec3::UnitY();
      Jw.col(2) = Vec3(-sn * pb.x() - c * pb.y(), c * pb.x() - sn * pb.y(), 0);
      *J = Rcw * Jw;
    }, jac);
  };
  auto plus = [](const Eigen::Vector3d& st, const Eigen::Vector3d& step) { Eigen::Vector3d r = st + step; return r; };
  detail::Linearisation<3> L;
  s = detail::MinimiseLm<3>(s, lin, plus, options.max_iterations, &L, nullptr);
  if (!L.valid) return std::nullopt;
  pose.x = s[0];
  pose.y = s[1];
  pose.heading = std::remainder(s[2], 2 * M_PI);
  pose.rms_px = L.rms_px();
  pose.covariance = detail::Covariance<3>(L, options.corner_sigma_px, options.min_edge_sigma_px);
  return pose;
}

}  // namespace mrloc
