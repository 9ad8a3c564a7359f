#include "pipeline/sweep_table.h"

#include <cstdio>
#include <map>

#include "datasets/io/csv.h"

namespace mrloc {

namespace {

// (variant, estimator) groups in first-seen order, each in sweep order.
std::vector<std::vector<FinalPoint>> Curves(const std::vector<FinalPoint>& points) {
  std::vector<std::vector<FinalPoint>> curves;
  std::map<std::pair<std::string, std::string>, std::size_t> index;
  for (const FinalPoint& p : points) {
    auto [it, inserted] = index.try_emplace({p.variant, p.estimator}, curves.size());
    if (inserted) curves.emplace_back();
    curves[it->second].push_back(p);
  }
  return curves;
}

std::string Label(const FinalPoint& p) { return (p.variant == "as-is" ? "" : p.variant + " ") + p.estimator; }

}  // namespace

std::string FinalCsv(const std::vector<FinalPoint>& points, const std::string& sweep) {
  std::string out = sweep + ",variant,estimator,rms,rms_lo,rms_hi,rejected,outliers,precision,recall\n";
  CsvLineWriter w(&out);
  for (const FinalPoint& p : points) {
    w.Str(p.value).Str(p.variant).Str(p.estimator).Double(p.rms).Double(p.rms_lo).Double(p.rms_hi);
    w.Str(p.rejected).Str(p.outliers).Str(p.precision).Str(p.recall);
    w.End();
  }
  return out;
}

std::string BreakdownValue(const std::vector<FinalPoint>& curve) {
  if (curve.empty()) return "";
  for (const FinalPoint& p : curve)
    if (p.rms > 2 * curve.front().rms) return p.value;
  return "";
}

std::string FinalMarkdown(const std::vector<FinalPoint>& points, const std::string& sweep) {
  std::string md = "| curve | " + sweep + " | final RMS position [m] | rejected | outliers | precision | recall |\n"
                   "|---|---:|---:|---:|---:|---:|---:|\n";
  char buf[200];
  const auto curves = Curves(points);
  for (const auto& c : curves) {
    for (const FinalPoint& p : c) {
      std::snprintf(buf, sizeof buf, "%.3g [%.3g, %.3g]", p.rms, p.rms_lo, p.rms_hi);
      md += "| " + Label(p) + " | " + p.value + " | " + buf + " | " + p.rejected + " | " + p.outliers + " | " +
            p.precision + " | " + p.recall + " |\n";
    }
  }
  md += "\nBreakdown: the first " + sweep + " at which the final RMS exceeds twice its value at " + sweep + " = " +
        (points.empty() ? std::string("?") : points.front().value) + ".\n\n| curve | breakdown |\n|---|---:|\n";
  for (const auto& c : curves) {
    const std::string b = BreakdownValue(c);
    md += "| " + Label(c.front()) + " | " + (b.empty() ? "none up to " + c.back().value : b) + " |\n";
  }
  return md;
}

std::vector<PlotSeries> FinalSeries(const std::vector<FinalPoint>& points, bool with_intervals) {
  std::vector<PlotSeries> series;
  for (const auto& c : Curves(points)) {
    PlotSeries mean{Label(c.front()), {}, {}}, lo{Label(c.front()) + " 95% lo", {}, {}}, hi{Label(c.front()) + " 95% hi", {}, {}};
    for (const FinalPoint& p : c) {
      char* end = nullptr;
      const double x = std::strtod(p.value.c_str(), &end);
      if (end == p.value.c_str() || *end != '\0') continue;
      mean.x.push_back(x), mean.y.push_back(p.rms);
      lo.x.push_back(x), lo.y.push_back(p.rms_lo);
      hi.x.push_back(x), hi.y.push_back(p.rms_hi);
    }
    if (mean.x.empty()) continue;
    series.push_back(mean);
    if (with_intervals) {
      series.push_back(lo);
      series.push_back(hi);
    }
  }
  return series;
}

}  // namespace mrloc
