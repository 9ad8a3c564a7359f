#include "pipeline/noise_command.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"
#include "datasets/io/truth.h"
#include "datasets/odometry/diff_drive.h"
#include "estimate/common/error.h"
#include "pipeline/run.h"

namespace mrloc {
namespace fs = std::filesystem;
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}
double RobustSigma(const std::vector<double>& e) {
  std::vector<double> a;
  for (double x : e) a.push_back(std::abs(x));
  return 1.4826 * Median(a);
}
double Wrap(double a) { return std::remainder(a, 2 * M_PI); }
double Heading(const SE3& T) { return T.rotation().Log().z(); }

struct Residuals {
  std::vector<double> ds, dtheta, e_s, e_theta;  // odometry, per step
  std::vector<double> turn_sq;                   // |e_xy|²/|dθ| of the spans turning in place
  std::vector<double> robot_range, robot_bearing, landmark_range, landmark_bearing;
};

void OdometryResiduals(const RunConfig& run, const TruthSamples& truth, double horizon, Residuals* out) {
  const double span = run.dt + 2 * run.Tolerance();
  const int m = horizon > 0 ? std::max(1, static_cast<int>(std::lround(horizon / run.dt))) : 1;
  for (const RunRobotConfig& r : run.robots) {
    const auto it = truth.find(r.id);
    if (it == truth.end()) continue;
    const OdometryIntegrator odo(r.odometry_type, r.wheel, ReadOdometry(run.Path(r.odometry), r.odometry_type));
    const int steps = run.steps > 0 ? run.steps : static_cast<int>((odo.t_end() - run.t0) / run.dt);
    for (int k = m; k < steps; k += m) {
      const double ta = run.t0 + (k - m) * run.dt, tb = run.t0 + k * run.dt;
      if (!odo.Covers(ta, tb)) continue;
      const auto Ta = TruthAt(it->second, ta, span), Tb = TruthAt(it->second, tb, span);
      if (!Ta || !Tb) continue;
      const SE3 T = Ta->Inverse() * *Tb;
      const PlanarIncrement inc = odo.Between(ta, tb);
      const double ds = T.translation().head<2>().norm();
      out->ds.push_back(ds);
      out->dtheta.push_back(std::abs(Heading(T)));
      out->e_s.push_back(std::hypot(inc.x, inc.y) - ds);
      out->e_theta.push_back(Wrap(inc.theta - Heading(T)));
      // Turning in place: the odometry moved under 1 mm per step and turned over 0.05 rad.
      const double turned = std::abs(inc.theta);
      if (std::hypot(inc.x, inc.y) < 1e-3 * m && turned > 0.05)
        out->turn_sq.push_back((Eigen::Vector2d(inc.x, inc.y) - T.translation().head<2>()).squaredNorm() / turned);
    }
  }
}

// relative.csv or landmark_relative.csv: range and bearing errors against the truth at each time.
void SightingResiduals(const RunConfig& run, const TruthSamples& truth, const std::string& file, bool landmarks,
                       const std::map<int, Vec3>& map, std::vector<double>* range, std::vector<double>* bearing) {
  if (file.empty()) return;
  CsvReader r(run.Path(file), {"t", "observer", landmarks ? "landmark" : "target", "type", "x", "y", "z", "qw", "qx",
                               "qy", "qz", "d"});
  while (r.Next()) {
    const double t = r.Double(0);
    const auto obs = truth.find(r.Int(1));
    if (obs == truth.end()) continue;
    const auto Ti = TruthAt(obs->second, t, 0.5);
    if (!Ti) continue;
    Vec3 p;
    if (landmarks) {
      const auto l = map.find(r.Int(2));
      if (l == map.end()) continue;
      p = l->second;
    } else {
      const auto tgt = truth.find(r.Int(2));
      if (tgt == truth.end()) continue;
      const auto Tj = TruthAt(tgt->second, t, 0.5);
      if (!Tj) continue;
      p = Tj->translation();
    }
    const Vec3 rel = Ti->rotation().Inverse() * (p - Ti->translation());
    const Measurement z = ReadMeasurementCells(r);
    if (const auto* d = std::get_if<DistanceMeasurement>(&z)) range->push_back(d->d_ij - rel.norm());
    if (const auto* b = std::get_if<BearingMeasurement>(&z))
      bearing->push_back(Wrap(std::atan2(b->tau_ij.y(), b->tau_ij.x()) - std::atan2(rel.y(), rel.x())));
  }
}

// k_yaw, k_yaw_per_m: least squares of e_θ² on (|dθ|, |ds|), the largest 5 % left out.
std::pair<double, double> FitYaw(const Residuals& r) {
  std::vector<double> sq;
  for (double e : r.e_theta) sq.push_back(e * e);
  if (sq.size() < 3) return {0, 0};
  std::vector<double> sorted = sq;
  std::sort(sorted.begin(), sorted.end());
  const double cut = sorted[static_cast<std::size_t>(0.95 * static_cast<double>(sorted.size() - 1))];
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < sq.size(); ++i) {
    if (sq[i] > cut) continue;
    const Eigen::Vector2d a(r.dtheta[i], r.ds[i]);
    A += a * a.transpose();
    b += a * sq[i];
  }
  Eigen::Vector2d k = A.ldlt().solve(b);
  if (k[0] < 0) k = Eigen::Vector2d(0, A(1, 1) > 0 ? std::max(0.0, b[1] / A(1, 1)) : 0);
  if (k[1] < 0) k = Eigen::Vector2d(A(0, 0) > 0 ? std::max(0.0, b[0] / A(0, 0)) : 0, 0);
  // Leaving out the top 5 % of Gaussian squares keeps E[x²; |x| < 1.96σ]/0.95 = 0.7588 σ² of
  // the variance: undo that.
  constexpr double kTrimmed = 0.7588;
  return {k[0] / kTrimmed, k[1] / kTrimmed};
}

}  // namespace

CalibrateNoiseReport RunCalibrateNoise(const CalibrateNoiseRequest& req, const CommandIo&) {
  if (!(req.horizon >= 0) || !std::isfinite(req.horizon))
    throw InputError("calibrate noise: the horizon must be a finite number of seconds >= 0");
  const RunConfig run = LoadRunConfig(req.run_dir);
  if (run.truth_source != TruthSource::kFile)
    throw InputError(run.dir / "run.yaml", 0, "calibrate noise needs ground truth from a file (ground_truth.source: file)");
  long duplicates = 0;
  const TruthSamples truth = ReadTruthSamples(run.Path(run.truth_file), &duplicates);
  const std::map<int, Vec3> map = run.landmarks.empty() ? std::map<int, Vec3>() : ReadLandmarkMap(run.Path(run.landmarks));
  Residuals res;
  OdometryResiduals(run, truth, req.horizon, &res);
  SightingResiduals(run, truth, run.relative, false, map, &res.robot_range, &res.robot_bearing);
  SightingResiduals(run, truth, run.landmark_relative, true, map, &res.landmark_range, &res.landmark_bearing);
  if (res.e_s.size() < 10) throw InputError(run.dir / "run.yaml", 0, "fewer than 10 odometry steps with truth at both ends");
  CalibrateNoiseReport rep;
  std::vector<double> ratio;
  for (std::size_t i = 0; i < res.e_s.size(); ++i)
    if (res.ds[i] > 1e-3) ratio.push_back(res.e_s[i] * res.e_s[i] / res.ds[i]);
  MrclamNoise& n = rep.noise;
  n.k_wheel = Median(ratio) / 0.4549;
  std::tie(n.k_yaw, n.k_yaw_per_m) = FitYaw(res);
  n.k_turn = Median(res.turn_sq) / 1.3863;  // the median of χ²₂, 2 ln 2
  n.robot_range_sigma = RobustSigma(res.robot_range);
  n.robot_bearing_sigma = RobustSigma(res.robot_bearing);
  n.landmark_range_sigma = RobustSigma(res.landmark_range);
  n.landmark_bearing_sigma = RobustSigma(res.landmark_bearing);
  rep.odometry_steps = static_cast<long>(res.e_s.size());
  rep.robot_ranges = static_cast<long>(res.robot_range.size());
  rep.robot_bearings = static_cast<long>(res.robot_bearing.size());
  rep.landmark_ranges = static_cast<long>(res.landmark_range.size());
  rep.landmark_bearings = static_cast<long>(res.landmark_bearing.size());
  std::ostringstream t;
  t << "| stream | samples | value |\n| --- | ---: | --- |\n"
    << "| odometry along-track | " << rep.odometry_steps << " | k_wheel " << FormatDouble(n.k_wheel) << " m²/m |\n"
    << "| odometry heading | " << rep.odometry_steps << " | k_yaw " << FormatDouble(n.k_yaw) << " rad²/rad, k_yaw_per_m "
    << FormatDouble(n.k_yaw_per_m) << " rad²/m |\n"
    << "| odometry turning in place | " << res.turn_sq.size() << " | k_turn " << FormatDouble(n.k_turn) << " m²/rad |\n"
    << "| robot range | " << rep.robot_ranges << " | σ " << FormatDouble(n.robot_range_sigma) << " m |\n"
    << "| robot bearing | " << rep.robot_bearings << " | σ " << FormatDouble(n.robot_bearing_sigma) << " rad |\n"
    << "| landmark range | " << rep.landmark_ranges << " | σ " << FormatDouble(n.landmark_range_sigma) << " m |\n"
    << "| landmark bearing | " << rep.landmark_bearings << " | σ " << FormatDouble(n.landmark_bearing_sigma) << " rad |\n";
  rep.table = t.str();
  WriteFileAtomic(req.out, "# mrloc calibrate noise " + req.run_dir.string() +
                               ": robust estimates from residuals against ground truth (docs/mrclam.md)\n" +
                               MrclamNoiseYaml(n));
  return rep;
}

}  // namespace mrloc
