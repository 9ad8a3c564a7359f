#include "datasets/odometry/fusion.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <Eigen/Eigenvalues>

#include "datasets/io/csv.h"
#include "estimate/common/error.h"

namespace mrloc {

namespace {

// The VO row spanning [ta, tb], both ends within `tol`, or null.
const VisualOdometryRow* SpanningRow(const std::vector<VisualOdometryRow>& rows, double ta, double tb, double tol) {
  auto it = std::lower_bound(rows.begin(), rows.end(), ta - tol,
                             [](const VisualOdometryRow& v, double t) { return v.t0 < t; });
  for (; it != rows.end() && it->t0 <= ta + tol; ++it)
    if (std::abs(it->t1 - tb) <= tol) return &*it;
  return nullptr;
}

// The file keeps S's upper triangle. If that matrix is not safely positive definite (a velocity
// stream standing still has zero noise in the model of diff_drive.h), its diagonal is raised so
// that its smallest eigenvalue is 1e-10: known to 1e-5 m and rad, not exactly, so that it can be
// whitened.
Mat6 Regularized(const Mat6& S) {
  Mat6 U = S.triangularView<Eigen::Upper>();
  U = U.selfadjointView<Eigen::Upper>();
  const double lambda_min = Eigen::SelfAdjointEigenSolver<Mat6>(U, Eigen::EigenvaluesOnly).eigenvalues()(0);
  if (lambda_min >= 1e-10) return S;
  U.diagonal().array() += 1e-10 - lambda_min;
  return U;
}

}  // namespace

FusedOdometry FuseOdometry(const std::vector<OdometryStreams>& robots, const StepClock& clock, int steps) {
  FusedOdometry out;
  std::map<int, OdometryIntegrator> odo;
  std::map<int, std::vector<OdometrySample>> gyro;
  std::map<int, std::vector<VisualOdometryRow>> vo;
  int reach = std::numeric_limits<int>::max();
  for (const OdometryStreams& r : robots) {
    auto samples = ReadOdometry(r.odometry, r.kind);
    if (samples.size() < 2) throw InputError(r.odometry, 0, "needs at least two samples");
    OdometryIntegrator it(r.kind, r.wheel, std::move(samples));
    if (it.t_begin() > clock.t0 + 1e-9)
      throw InputError(r.odometry, 0, "starts at t = " + FormatDouble(it.t_begin()) + ", after step 0 (t0 = " +
                                          FormatDouble(clock.t0) + ")");
    for (const auto& [t, len] : it.Gaps())
      out.warnings.push_back("robot " + std::to_string(r.robot) + ": odometry gap of " + FormatDouble(len) +
                             " s at t = " + FormatDouble(t) + " (integrated across)");
    reach = std::min(reach, static_cast<int>(std::floor((it.t_end() - clock.t0) / clock.dt + 1e-9)) + 1);
    if (!r.gyro.empty()) gyro[r.robot] = ReadGyro(r.gyro);
    if (!r.visual_odometry.empty()) vo[r.robot] = ReadVisualOdometry(r.visual_odometry);
    odo.emplace(r.robot, std::move(it));
  }
  if (steps == 0) steps = reach;
  if (steps > reach) {
    out.warnings.push_back("odometry reaches step " + std::to_string(reach - 1) + " only; run.steps " +
                           std::to_string(steps) + " cut to " + std::to_string(reach));
    steps = reach;
  }
  out.steps = steps;
  std::map<int, long> vo_used;
  for (int k = 1; k < steps; ++k)
    for (const OdometryStreams& r : robots) {
      const double ta = clock.t0 + (k - 1) * clock.dt, tb = clock.t0 + k * clock.dt;
      PlanarIncrement inc = odo.at(r.robot).Between(ta, tb);
      if (gyro.count(r.robot))
        FuseYaw(&inc, IntegrateGyro(gyro[r.robot], ta, tb), r.gyro_sigma * r.gyro_sigma * clock.dt);
      if (vo.count(r.robot))
        if (const VisualOdometryRow* v = SpanningRow(vo[r.robot], ta, tb, clock.tolerance)) {
          FuseIncrement(&inc, v->z, v->var.asDiagonal());
          ++vo_used[r.robot];
        }
      out.rows.push_back({k, r.robot, inc.ToSE3(), Regularized(inc.TangentCovariance())});
    }
  for (const auto& [id, rows] : vo) {
    const long used = vo_used[id];
    if (used < static_cast<long>(rows.size()))
      out.warnings.push_back("robot " + std::to_string(id) + ": " + std::to_string(rows.size() - used) + " of " +
                             std::to_string(rows.size()) + " visual-odometry rows do not span a polling step within " +
                             FormatDouble(clock.tolerance) + " s (not fused)");
  }
  return out;
}

}  // namespace mrloc
