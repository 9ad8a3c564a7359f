#include "evaluate/consistency.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "datasets/io/csv.h"
#include "estimate/common/check.h"
#include "evaluate/plot.h"

namespace mrloc {

NeesValue Nees(const SE3& truth, const SE3& estimate, const Mat6& cov) {
  NeesValue v;
  const Vec6 xi = (estimate.Inverse() * truth).Log();
  v.pose = xi.dot(cov.ldlt().solve(xi));
  const Mat3 R = estimate.rotation().matrix();
  const Mat3 S = R * cov.topLeftCorner<3, 3>() * R.transpose();
  const Vec3 e = estimate.translation() - truth.translation();
  v.position = e.dot(S.ldlt().solve(e));
  return v;
}

void NeesStatistics::AddTrial(const PoseTable& truth, const PoseTable& estimates, const CovarianceTable& cov) {
  for (const auto& [id, P] : cov) {
    const auto t = truth.find(id);
    const auto e = estimates.find(id);
    if (t == truth.end() || e == estimates.end()) continue;
    const NeesValue v = Nees(t->second, e->second, P);
    Acc& a = acc_[id];
    ++a.n;
    a.pose += v.pose;
    a.position += v.position;
  }
}

namespace {

NeesStatistics::Row Bounded(PoseId id, long n, double pose_sum, double position_sum) {
  NeesStatistics::Row r;
  r.id = id;
  r.n = n;
  const double dn = static_cast<double>(n);
  r.pose = pose_sum / dn;
  r.position = position_sum / dn;
  r.pose_lo = ChiSquareQuantile(0.025, 6 * dn) / dn;
  r.pose_hi = ChiSquareQuantile(0.975, 6 * dn) / dn;
  r.position_lo = ChiSquareQuantile(0.025, 3 * dn) / dn;
  r.position_hi = ChiSquareQuantile(0.975, 3 * dn) / dn;
  return r;
}

}  // namespace

std::vector<NeesStatistics::Row> NeesStatistics::Rows() const {
  std::vector<Row> rows;
  for (const auto& [id, a] : acc_) rows.push_back(Bounded(id, a.n, a.pose, a.position));
  return rows;
}

std::vector<NeesStatistics::Row> NeesStatistics::AverageOverSteps() const {
  struct Mean {
    long steps = 0, trials = 0;  // trials: the fewest of any step
    double pose = 0, position = 0;
  };
  std::map<int, Mean> per_robot;
  for (const auto& [id, a] : acc_) {
    Mean& m = per_robot[id.robot];
    m.trials = m.steps == 0 ? a.n : std::min(m.trials, a.n);
    ++m.steps;
    m.pose += a.pose / static_cast<double>(a.n);
    m.position += a.position / static_cast<double>(a.n);
  }
  std::vector<Row> rows;
  for (const auto& [robot, m] : per_robot) {
    // The bounds of one step's mean over `trials`: the steps of a trial share its noise, so the
    // mean over steps is no better resolved than one step (conservative).
    Row r = Bounded(PoseId{robot, -1}, m.trials, 0, 0);
    r.pose = m.pose / static_cast<double>(m.steps);
    r.position = m.position / static_cast<double>(m.steps);
    rows.push_back(r);
  }
  return rows;
}

std::vector<NeesStatistics::Row> NeesStatistics::AllRows() const {
  std::vector<Row> rows = Rows();
  for (const Row& r : AverageOverSteps()) rows.push_back(r);
  return rows;
}

std::string NeesCsv(const std::vector<NeesStatistics::Row>& rows, const std::string& prefix_header,
                    const std::string& prefix) {
  std::string csv = prefix_header + "k,robot,n,nees,nees_lo,nees_hi,position_nees,position_lo,position_hi\n";
  for (const auto& r : rows) {
    std::string line = prefix;
    CsvLineWriter w(&line);
    if (r.id.k >= 0) w.Int(r.id.k); else w.Str("all");
    w.Int(r.id.robot).Int(r.n).Double(r.pose).Double(r.pose_lo).Double(r.pose_hi);
    w.Double(r.position).Double(r.position_lo).Double(r.position_hi).End();
    csv += line;
  }
  return csv;
}

void WriteNeesPlot(const std::filesystem::path& path,
                   const std::vector<std::pair<std::string, std::vector<NeesStatistics::Row>>>& groups, int robot) {
  std::vector<PlotSeries> series;
  PlotSeries lo{"95% chi-square bounds", {}, {}}, hi{"", {}, {}};  // dashed black, one legend entry
  lo.style = hi.style = LineStyle::kDashed;
  lo.colour = hi.colour = 6;
  for (const auto& [name, rows] : groups) {
    PlotSeries s{name, {}, {}};
    for (const NeesStatistics::Row& r : rows) {
      if (r.id.robot != robot) continue;
      s.x.push_back(r.id.k);
      s.y.push_back(r.pose);
      if (series.empty()) {
        lo.x.push_back(r.id.k), lo.y.push_back(r.pose_lo);
        hi.x.push_back(r.id.k), hi.y.push_back(r.pose_hi);
      }
    }
    if (!s.x.empty()) series.push_back(std::move(s));
  }
  if (series.empty()) return;
  const double band_top = hi.y.empty() ? 0 : *std::max_element(hi.y.begin(), hi.y.end());
  series.push_back(std::move(lo));
  series.push_back(std::move(hi));
  PlotOptions o;
  o.title = "Robot " + std::to_string(robot) + ": average pose NEES over the trials, with the 95% chi-square band";
  o.y_label = "NEES";
  o.y_cap = kNeesPlotCap * band_top;  // an overconfident curve leaves the top instead of flattening the band
  WriteLinePlot(path, series, o);
}

}  // namespace mrloc
