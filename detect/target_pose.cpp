#include "detect/target_pose.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <opencv2/calib3d.hpp>

#include "detect/pose_residuals.h"
#include "estimate/common/error.h"

namespace mrloc {
namespace {

using Vec2 = Eigen::Vector2d;

std::array<Vec3, 4> TagCorners(double s) {
  return {Vec3(-s / 2, s / 2, 0), Vec3(s / 2, s / 2, 0), Vec3(s / 2, -s / 2, 0), Vec3(-s / 2, -s / 2, 0)};
}

SE3 FromRvecTvec(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Matx33d Rcv;
  cv::Rodrigues(rvec, Rcv);
  Mat3 R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = Rcv(r, c);
  cv::Mat t;
  tvec.convertTo(t, CV_64F);
  return SE3(SO3::FromMatrix(R), Vec3(t.at<double>(0), t.at<double>(1), t.at<double>(2)));
}

double ReprojectionRms(const TagObservation& tag, double size, const SE3& T, const Undistorter& und) {
  const auto obj = TagCorners(size);
  double sum = 0;
  for (int k = 0; k < 4; ++k) {
    const Vec3 p = T * obj[k];
    if (!(p.z() > 0)) return std::numeric_limits<double>::infinity();
    sum += (und.ProjectIdeal(p) - tag.ideal[k]).squaredNorm();
  }
  return std::sqrt(sum / 4);
}

}  // namespace

double RotationDistance(const SE3& a, const SE3& b) {
  return (a.rotation().Inverse() * b.rotation()).Angle();
}

std::array<TagPoseSolution, 2> SolveTagIppe(const TagObservation& tag, double size, const Undistorter& und) {
  const auto obj = TagCorners(size);
  std::vector<cv::Point3d> o;
  std::vector<cv::Point2d> img;
  for (int k = 0; k < 4; ++k) {
    o.emplace_back(obj[k].x(), obj[k].y(), obj[k].z());
    img.emplace_back(tag.ideal[k].x(), tag.ideal[k].y());
  }
  const PinholeCamera& c = und.camera();
  const cv::Matx33d K(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  std::vector<cv::Mat> rvecs, tvecs;
  cv::solvePnPGeneric(o, img, K, cv::noArray(), rvecs, tvecs, false, cv::SOLVEPNP_IPPE_SQUARE);
  std::array<TagPoseSolution, 2> out;
  const double inf = std::numeric_limits<double>::infinity();
  out[0].rms_px = out[1].rms_px = inf;
  for (size_t i = 0; i < rvecs.size() && i < 2; ++i) {
    out[i].T_cam_tag = FromRvecTvec(rvecs[i], tvecs[i]);
    out[i].rms_px = ReprojectionRms(tag, size, out[i].T_cam_tag, und);
  }
  if (rvecs.size() == 1) out[1] = out[0];
  if (out[1].rms_px < out[0].rms_px) std::swap(out[0], out[1]);
  return out;
}

void TargetPoseOptions::Validate() const {
  if (!(corner_sigma_px > 0)) throw UsageError("target pose corner_sigma_px must be > 0");
  if (!(ambiguity_ratio >= 1)) throw UsageError("target pose ambiguity_ratio must be >= 1");
  if (!(ambiguity_floor_px > 0)) throw UsageError("target pose ambiguity_floor_px must be > 0");
  if (!(min_edge_sigma_px > 0)) throw UsageError("target pose min_edge_sigma_px must be > 0");
  if (!(max_rms_px > 0)) throw UsageError("target pose max_rms_px must be > 0");
  if (max_iterations < 1) throw UsageError("target pose max_iterations must be >= 1");
}

PnpRefinement RefinePose(const std::vector<const TagObservation*>& tags, const std::vector<SE3>& T_x_tag,
                         const std::vector<double>& sizes, const SE3& initial, const Undistorter& und,
                         const TargetPoseOptions& options) {
  std::vector<detail::TagCornersX> tc;
  for (size_t t = 0; t < tags.size(); ++t) {
    detail::TagCornersX c{tags[t], detail::SquareCorners(sizes[t])};
    for (auto& p : c.corners_x) p = T_x_tag[t] * p;
    tc.push_back(c);
  }
  auto lin = [&](const SE3& T, bool jac) {
    const Mat3 R = T.rotation().matrix();
    return detail::Linearise<6>(tc, und, [&](const Vec3& px, Vec3* pc, Eigen::Matrix<double, 3, 6>* J) {
      *pc = T * px;
      J->leftCols<3>() = R;                        // T·Exp(ξ)·p ≈ R(p + ρ + φ×p) + t
      J->rightCols<3>() = -R * SO3::Hat(px);
    }, jac);
  };
  auto plus = [](const SE3& T, const Vec6& step) { return T * SE3::Exp(step); };
  detail::Linearisation<6> L;
  PnpRefinement out;
  out.T_cam_x = detail::MinimiseLm<6>(initial, lin, plus, options.max_iterations, &L, &out.iterations);
  if (!L.valid) {
    out.rms_px = std::numeric_limits<double>::infinity();
    out.covariance.setConstant(std::numeric_limits<double>::quiet_NaN());
    return out;
  }
  out.rms_px = L.rms_px();
  out.covariance = detail::Covariance<6>(L, options.corner_sigma_px, options.min_edge_sigma_px);
  return out;
}

std::optional<TargetPose> EstimateTargetPose(int robot, const std::vector<TagObservation>& tags,
                                             const TargetMap& map, const Undistorter& und,
                                             const TargetPoseOptions& options) {
  std::vector<const TagObservation*> mine;
  std::vector<SE3> T_target_tag;
  std::vector<double> sizes;
  for (const TagObservation& t : tags) {
    const TagSpec* spec = map.FindTag(t.id);
    if (!spec || spec->robot != robot) continue;
    mine.push_back(&t);
    T_target_tag.push_back(spec->T_target_tag);
    sizes.push_back(spec->size);
  }
  if (mine.empty()) return std::nullopt;

  struct Candidate {
    PnpRefinement r;
  };
  std::vector<Candidate> cands;
  for (size_t t = 0; t < mine.size(); ++t) {
    const auto sols = SolveTagIppe(*mine[t], sizes[t], und);
    for (const auto& s : sols) {
      if (!std::isfinite(s.rms_px)) continue;
      const SE3 init = s.T_cam_tag * T_target_tag[t].Inverse();
      bool seen = false;
      for (const auto& c : cands)
        if (RotationDistance(c.r.T_cam_x, init) < 1e-3 &&
            (c.r.T_cam_x.translation() - init.translation()).norm() < 1e-4 * init.translation().norm())
          seen = true;
      if (seen) continue;
      cands.push_back({RefinePose(mine, T_target_tag, sizes, init, und, options)});
    }
  }
  if (cands.empty()) return std::nullopt;
  std::sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) { return a.r.rms_px < b.r.rms_px; });
  TargetPose pose;
  pose.robot = robot;
  pose.T_cam_target = cands[0].r.T_cam_x;
  pose.covariance = cands[0].r.covariance;
  pose.rms_px = cands[0].r.rms_px;
  for (const auto* t : mine) pose.tag_ids.push_back(t->id);
  constexpr double kDistinctRad = 2.0 * M_PI / 180.0;
  for (size_t i = 1; i < cands.size(); ++i) {
    if (RotationDistance(cands[i].r.T_cam_x, pose.T_cam_target) > kDistinctRad && std::isfinite(cands[i].r.rms_px)) {
      pose.has_alternative = true;
      pose.T_cam_target_alt = cands[i].r.T_cam_x;
      pose.rms_alt_px = cands[i].r.rms_px;
      pose.covariance_alt = cands[i].r.covariance;
      break;
    }
  }
  pose.ambiguous = pose.has_alternative &&
                   pose.rms_alt_px < options.ambiguity_ratio * std::max(pose.rms_px, options.ambiguity_floor_px);
  return pose;
}

bool ResolveByPrevious(TargetPose* pose, const SE3& previous, double max_angle_rad) {
  if (!pose->ambiguous || !pose->has_alternative) return false;
  const double d_best = RotationDistance(pose->T_cam_target, previous);
  const double d_alt = RotationDistance(pose->T_cam_target_alt, previous);
  const double closer = std::min(d_best, d_alt), farther = std::max(d_best, d_alt);
  if (closer > max_angle_rad || farther < 2 * closer) return false;  // no clear preference
  if (d_alt < d_best) {
    std::swap(pose->T_cam_target, pose->T_cam_target_alt);
    std::swap(pose->rms_px, pose->rms_alt_px);
    std::swap(pose->covariance, pose->covariance_alt);
  }
  pose->ambiguous = false;
  return true;
}

RelativePose ComposeRelativePose(const SE3& T_bi_ci, const TargetPose& target, const SE3& T_bj_target) {
  const SE3 C = T_bj_target.Inverse();  // T_target_bj
  RelativePose out;
  out.T_bi_bj = T_bi_ci * target.T_cam_target * C;
  // T·Exp(ξ)·C = T·C·Exp(Ad_{C⁻¹} ξ)
  const Mat6 Ad = C.Inverse().Adjoint();
  out.covariance = Ad * target.covariance * Ad.transpose();
  return out;
}

}  // namespace mrloc
