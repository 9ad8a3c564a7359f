#include "estimate/graph/gate.h"

#include <cmath>
#include <numbers>
#include <string>

#include "estimate/common/check.h"
#include "estimate/common/chi_square.h"
#include "estimate/common/error.h"

namespace mrloc {

bool LandmarkGatePasses(const LandmarkRow& r, const SE3& T_0i, double max_angle) {
  if (max_angle <= 0) return true;
  Vec3 measured;
  if (const auto* b = std::get_if<BearingMeasurement>(&r.z)) measured = b->tau_ij;
  else if (const auto* p = std::get_if<PositionMeasurement>(&r.z)) measured = p->t_ij;
  else return true;  // distance
  const Vec3 predicted = T_0i.rotation().Inverse() * Vec3(r.p_0l - T_0i.translation());
  if (predicted.norm() == 0 || measured.norm() == 0) return true;
  return std::atan2(predicted.cross(measured).norm(), predicted.dot(measured)) <= max_angle;
}

long GateLandmarks(std::span<const LandmarkRow> rows, const std::function<const SE3&(int)>& pose_of,
                   double max_angle, std::vector<LandmarkRow>* kept) {
  long gated = 0;
  for (const LandmarkRow& r : rows) {
    if (LandmarkGatePasses(r, pose_of(r.observer), max_angle)) kept->push_back(r);
    else ++gated;
  }
  return gated;
}

double GateDistanceSquared(const Edge& e, const SE3& T_0u, const Mat6& P_u, const SE3& T_0v, const Mat6& P_v,
                           int* dim) {
  MRLOC_CHECK(e.cov.size() > 0, "the chi2 gate needs the row's covariance");
  const int u = e.from.robot == 0 ? kGroundedIndex : 0;
  const int v = e.kind == EdgeKind::kLandmark || e.to.robot == 0 ? kGroundedIndex : 1;
  EdgeResidual r;
  EvaluateEdge(ToCostEdge(e, u, v, {Weighting::kUnit, BearingResidual::kAngle, 1}), T_0u, T_0v, true, &r);
  const int d = r.dim;
  if (dim) *dim = d;
  Eigen::MatrixXd S = e.cov;
  if (const auto* pose = std::get_if<PoseMeasurement>(&e.z)) {
    const Mat6 A = RotationBlockDiag(pose->T_ij.rotation().matrix());
    S = A * e.cov * A.transpose();
  }
  const Eigen::MatrixXd Ju = r.J_u.topRows(d) * RotationBlockDiag(T_0u.rotation().matrix());
  const Eigen::MatrixXd Jv = r.J_v.topRows(d) * RotationBlockDiag(T_0v.rotation().matrix());
  S += Ju * P_u * Ju.transpose() + Jv * P_v * Jv.transpose();
  const Eigen::VectorXd res = r.r.head(d);
  return res.dot(S.ldlt().solve(res));
}

bool Chi2GatePasses(const Edge& e, const SE3& T_0u, const Mat6& P_u, const SE3& T_0v, const Mat6& P_v, double p) {
  if (p <= 0) return true;
  int d = 0;
  const double d2 = GateDistanceSquared(e, T_0u, P_u, T_0v, P_v, &d);
  return ChiSquarePasses(d2, d, p);
}

void ValidateChi2Gate(double p, const char* who) {
  if (!(p == 0 || (p > 0 && p < 1))) throw UsageError(std::string(who) + ": chi2_gate must be 0 (off) or in (0, 1)");
}

void ValidateLandmarkGate(double gate, const char* who) {
  if (!(gate >= 0 && gate <= std::numbers::pi))
    throw UsageError(std::string(who) + ": landmark_gate must be in [0, pi] rad");
}

}  // namespace mrloc
