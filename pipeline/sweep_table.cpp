#include "pipeline/sweep_table.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <optional>
#include <tuple>

#include "datasets/io/csv.h"
#include "estimate/registry.h"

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

// A sweep value or a rejection ratio as a number; NaN where the text is not one (empty cells).
double Number(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  return end == text.c_str() || *end != '\0' ? std::numeric_limits<double>::quiet_NaN() : v;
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

std::string GapMarkdown(const std::vector<FinalPoint>& points, const std::string& sweep, const std::string& from,
                        const std::vector<std::string>& to) {
  std::vector<std::string> values;
  std::map<std::tuple<std::string, std::string, std::string>, double> rms;  // (value, variant, estimator)
  for (const FinalPoint& p : points) {
    if (std::find(values.begin(), values.end(), p.value) == values.end()) values.push_back(p.value);
    rms[{p.value, p.variant, p.estimator}] = p.rms;
  }
  auto gap = [&](const std::string& value, const std::string& variant) -> std::optional<std::pair<double, double>> {
    const auto f = rms.find({value, variant, from});
    double best = std::numeric_limits<double>::infinity();
    for (const std::string& e : to)
      if (auto it = rms.find({value, variant, e}); it != rms.end()) best = std::min(best, it->second);
    if (f == rms.end() || !std::isfinite(best)) return std::nullopt;
    return std::pair{f->second, best};
  };
  std::string md = "| curve |";
  std::string rule = "|---|";
  for (const std::string& v : values) md += " " + sweep + " = " + v + " |", rule += "---:|";
  md += "\n" + rule + "\n";
  char buf[64];
  const auto curves = Curves(points);
  std::vector<std::string> variants;
  for (const auto& c : curves) {
    const FinalPoint& head = c.front();
    if (std::find(variants.begin(), variants.end(), head.variant) == variants.end()) variants.push_back(head.variant);
    if (head.estimator == from || std::find(to.begin(), to.end(), head.estimator) != to.end()) continue;
    md += "| " + Label(head) + " |";
    for (const std::string& v : values) {
      const auto g = gap(v, head.variant);
      const auto x = rms.find({v, head.variant, head.estimator});
      if (!g || x == rms.end() || !(g->first - g->second > 0)) {
        md += " – |";
        continue;
      }
      std::snprintf(buf, sizeof buf, " %.0f %% |", 100 * (g->first - x->second) / (g->first - g->second));
      md += buf;
    }
    md += "\n";
  }
  for (const std::string& variant : variants) {
    md += "| " + (variant == "as-is" ? std::string("") : variant + " ") + "gap [m] |";
    for (const std::string& v : values) {
      const auto g = gap(v, variant);
      if (!g) {
        md += " – |";
        continue;
      }
      std::snprintf(buf, sizeof buf, " %.3g |", g->first - g->second);
      md += buf;
    }
    md += "\n";
  }
  return md;
}

std::vector<PlotSeries> FinalSeries(const std::vector<FinalPoint>& points, bool with_intervals) {
  std::vector<PlotSeries> series;
  for (const auto& c : Curves(points)) {
    PlotSeries s{Label(c.front()), {}, {}};
    for (const FinalPoint& p : c) {
      const double x = Number(p.value);
      if (!std::isfinite(x)) continue;
      s.x.push_back(x), s.y.push_back(p.rms);
      if (with_intervals) s.lo.push_back(p.rms_lo), s.hi.push_back(p.rms_hi);
    }
    if (!s.x.empty()) series.push_back(std::move(s));
  }
  return series;
}

std::vector<FinalFigure> FinalFigures(const std::vector<FinalPoint>& points, const std::string& reference) {
  std::vector<FinalPoint> ref;
  for (const FinalPoint& p : points)
    if (p.estimator == reference) ref.push_back(p);
  std::vector<PlotSeries> ref_series = FinalSeries(ref, false);
  double y_cap = 0;
  for (PlotSeries& s : ref_series) {
    s.style = LineStyle::kDashed;
    s.colour = 0;
    for (double y : s.y) y_cap = std::max(y_cap, 2 * y);
  }
  std::vector<FinalFigure> figures;
  std::map<std::string, std::size_t> index;
  for (const auto& c : Curves(points)) {
    const std::string base(BaseEstimatorName(c.front().estimator));
    if (c.front().estimator == reference) continue;
    auto rms = FinalSeries(c, true);
    if (rms.empty()) continue;  // no numeric sweep value
    auto [it, inserted] = index.try_emplace(base, figures.size());
    if (inserted) figures.push_back({base, ref_series, {}, y_cap});
    FinalFigure& f = figures[it->second];
    const int colour = static_cast<int>(f.rms.size() - ref_series.size()) + 1;
    rms.front().colour = colour;
    f.rms.push_back(std::move(rms.front()));
    PlotSeries precision{Label(c.front()) + " precision", {}, {}}, recall{Label(c.front()) + " recall", {}, {}};
    precision.colour = recall.colour = colour;
    recall.style = LineStyle::kDashed;
    bool any = false;
    for (const FinalPoint& p : c) {
      const double x = Number(p.value);
      if (!std::isfinite(x)) continue;
      precision.x.push_back(x), precision.y.push_back(Number(p.precision));
      recall.x.push_back(x), recall.y.push_back(Number(p.recall));
      any = any || std::isfinite(precision.y.back());  // rejected something at this value
    }
    if (any) f.rejection.push_back(std::move(precision)), f.rejection.push_back(std::move(recall));
  }
  return figures;
}

}  // namespace mrloc
