#include "pipeline/batch_figures.h"

#include <cmath>

#include "datasets/io/measurement_io.h"
#include "estimate/common/error.h"
#include "estimate/graph/variant.h"
#include "estimate/registry.h"
#include "evaluate/crlb.h"
#include "evaluate/plot.h"

namespace mrloc {

namespace {

constexpr std::size_t kCrlbTrials = 5;  // the trials whose bounds BatchCrlb averages

}  // namespace

std::map<int, double> BatchCrlb(const BatchRequest& request, const std::string& variant) {
  std::map<int, std::pair<double, int>> sum;
  std::size_t used = 0;
  for (std::size_t t = 0; t < request.trials.size() && used < kCrlbTrials; ++t) {
    try {
      const MeasurementSet set = ApplyVariant(ReadMeasurementSet(request.trials[t]), variant);
      if (!set.truth || set.inter_robot.empty() || set.inter_robot[0].cov.size() == 0) continue;
      for (const CrlbRow& r : Crlb(set, {}))
        if (r.id.robot == request.table_robot) {
          sum[r.id.k].first += r.position * r.position;
          sum[r.id.k].second += 1;
        }
      ++used;
    } catch (const InputError&) {
      continue;  // a row without a covariance, or truth with gaps: no bound for this trial
    }
  }
  std::map<int, double> out;
  for (const auto& [k, s] : sum) out[k] = std::sqrt(s.first / s.second);
  return out;
}

void WriteBiasStdPlots(const BatchRequest& request, const std::vector<GroupStatistics>& groups,
                       const std::map<int, double>& crlb) {
  std::vector<LinePlot> plots;
  for (const std::string metric : {"bias", "std", "rms"}) {
    std::vector<PlotSeries> series;
    bool drawn_dr = false;
    for (const GroupStatistics& g : groups) {
      const bool is_dr = !GetEstimator(g.estimator).traits.uses_inter_robot && !VariantUsesLandmarks(g.variant);
      if (is_dr && drawn_dr) continue;
      drawn_dr = drawn_dr || is_dr;
      PlotSeries ps;
      ps.label = is_dr && request.variants.size() > 1 ? g.estimator : g.variant + "/" + g.estimator;
      for (const auto& r : g.rows) {
        if (r.point.id.robot != request.table_robot) continue;
        ps.x.push_back(r.point.id.k);
        const bool b = metric == "bias", sd = metric == "std";
        ps.y.push_back(b ? r.point.bias : sd ? r.point.std : r.point.rms);
        if (request.bootstrap > 0) {  // the shaded 95 % bootstrap interval
          ps.lo.push_back(b ? r.bias_lo : sd ? r.std_lo : r.rms_lo);
          ps.hi.push_back(b ? r.bias_hi : sd ? r.std_hi : r.rms_hi);
        }
      }
      series.push_back(ps);
    }
    if (metric == "std" && !crlb.empty()) {
      PlotSeries ps;
      ps.label = "CRLB (filtering)";
      ps.style = LineStyle::kDashed;
      ps.colour = 6;  // black
      for (const auto& [k, b] : crlb) {
        ps.x.push_back(k);
        ps.y.push_back(b);
      }
      series.push_back(ps);
    }
    PlotOptions po;
    po.title = metric + " of robot " + std::to_string(request.table_robot) + "'s position error, " +
               std::to_string(request.trials.size()) + " trials";
    po.y_label = metric + " (m)";
    plots.push_back({request.out / (metric + ".png"), std::move(series), po});
  }
  WriteLinePlots(plots, request.jobs);
}

}  // namespace mrloc
