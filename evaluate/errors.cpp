#include "evaluate/errors.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

namespace mrloc {

std::vector<PoseError> ComputeErrors(const PoseTable& truth, const PoseTable& estimates,
                                     MatchCounts* counts) {
  std::vector<PoseError> errors;
  errors.reserve(std::min(truth.size(), estimates.size()));
  MatchCounts c;
  for (const auto& [id, T_est] : estimates) {
    auto it = truth.find(id);
    if (it == truth.end()) {
      ++c.estimates_without_truth;
      continue;
    }
    const SE3& T_true = it->second;
    errors.push_back({id, T_est.translation() - T_true.translation(),
                      SO3::Distance(T_est.rotation(), T_true.rotation())});
  }
  c.matched = static_cast<long>(errors.size());
  c.truth_without_estimate = static_cast<long>(truth.size()) - c.matched;
  if (counts) *counts = c;
  return errors;
}

void ErrorStatistics::Add(const PoseError& e) {
  Accumulator& a = acc_[e.id];
  ++a.n;
  const Vec3 delta = e.e_t - a.mean;
  a.mean += delta / static_cast<double>(a.n);
  a.m2 += delta.cwiseProduct(e.e_t - a.mean);
  a.sum_sq += e.e_t.squaredNorm();
  a.rot_sum += e.e_rot;
  a.rot_sum_sq += e.e_rot * e.e_rot;
}

std::vector<ErrorStatistics::Row> ErrorStatistics::Rows() const {
  std::vector<Row> rows;
  rows.reserve(acc_.size());
  for (const auto& [id, a] : acc_) {
    Row r;
    r.id = id;
    r.n = a.n;
    const double n = static_cast<double>(a.n);
    r.mean = a.mean;
    r.bias = a.mean.norm();
    r.std = a.n >= 2 ? std::sqrt(std::max(0.0, a.m2.sum() / (n - 1)))
                     : std::numeric_limits<double>::quiet_NaN();
    r.rms = std::sqrt(a.sum_sq / n);
    r.rot_mean = a.rot_sum / n;
    r.rot_rms = std::sqrt(a.rot_sum_sq / n);
    rows.push_back(r);
  }
  return rows;
}

std::map<int, RobotErrorSummary> PerRobotErrors(const std::vector<PoseError>& errors) {
  std::map<int, RobotErrorSummary> out;
  for (const PoseError& e : errors) {
    const double err = e.e_t.norm();
    RobotErrorSummary& s = out[e.id.robot];
    if (s.n == 0 || e.id.k >= s.final_k) {
      s.final_k = e.id.k;
      s.final = err;
    }
    s.mean += err;  // the sum until the end
    ++s.n;
  }
  for (auto& [robot, s] : out) s.mean /= static_cast<double>(s.n);
  return out;
}

std::vector<int> DefaultTableSteps(int last_step) {
  std::set<int> s;
  for (int q = 0; q <= 4; ++q) s.insert(static_cast<int>(static_cast<long>(last_step) * q / 4));
  return {s.begin(), s.end()};
}

std::string MarkdownSummaryTable(const std::vector<ErrorStatistics::Row>& rows,
                                 const std::vector<int>& steps, const std::string& label) {
  std::string out;
  char buf[256];
  out += "| estimator | k | robot | trials | bias [m] | std [m] | RMS [m] | rot RMS [rad] |\n";
  out += "|---|---:|---:|---:|---:|---:|---:|---:|\n";
  const std::set<int> wanted(steps.begin(), steps.end());
  for (const auto& r : rows) {
    if (!wanted.count(r.id.k)) continue;
    std::string std_cell = "–";
    if (std::isfinite(r.std)) {
      std::snprintf(buf, sizeof buf, "%.4g", r.std);
      std_cell = buf;
    }
    std::snprintf(buf, sizeof buf, "| %s | %d | %d | %ld | %.4g | %s | %.4g | %.4g |\n",
                  label.c_str(), r.id.k, r.id.robot, r.n, r.bias, std_cell.c_str(), r.rms,
                  r.rot_rms);
    out += buf;
  }
  return out;
}

}  // namespace mrloc
