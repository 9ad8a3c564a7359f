#include "pipeline/rejection.h"

#include <set>

#include "datasets/io/csv.h"

namespace mrloc {

namespace {

const std::vector<std::string_view> kRejectedHeader = {"file", "line", "k", "observer", "target", "type", "rejected", "outlier"};

struct Key {
  bool landmark;
  long line;
  friend auto operator<=>(const Key&, const Key&) = default;
};

}  // namespace

bool HasRejectionRecord(const RunResult& result, const MeasurementSet& set) {
  if (set.outliers) return true;
  for (const StepOutput& s : result.steps)
    if (!s.rejected.empty()) return true;
  return false;
}

std::string RejectionCsv(const RunResult& result, const MeasurementSet& set) {
  struct Entry {
    int k = 0, observer = 0, target = 0;
    MeasurementType type = MeasurementType::kPose;
    bool rejected = false, outlier = false;
  };
  std::map<Key, Entry> rows;
  for (const StepOutput& s : result.steps)
    for (const RejectedRow& r : s.rejected) rows[{r.landmark, r.line}] = {r.k, r.observer, r.target, r.type, true, false};
  if (set.outliers) {
    std::set<long> present;  // a variant may have dropped some rows
    for (const InterRobotRow& r : set.inter_robot) present.insert(r.source_line);
    for (const OutlierRow& o : *set.outliers) {
      if (!present.count(o.line)) continue;
      auto [it, inserted] = rows.try_emplace({false, o.line}, Entry{o.k, o.observer, o.target, o.type, false, true});
      it->second.outlier = true;
    }
  }
  std::string out = CsvHeaderLine(kRejectedHeader);
  CsvLineWriter w(&out);
  for (const auto& [key, e] : rows) {
    w.Str(key.landmark ? "inter_landmark" : "inter_robot").Int(key.line).Int(e.k).Int(e.observer).Int(e.target);
    w.Str(ToString(e.type)).Int(e.rejected ? 1 : 0);
    if (set.outliers) w.Int(e.outlier ? 1 : 0);  // landmark rows are never planted
    else w.Empty();
    w.End();
  }
  return out;
}

std::string RejectedCountsYaml(const RunResult& result, const std::string& indent) {
  std::map<std::string_view, std::map<std::string_view, long>> counts;
  counts["inter_robot"];
  counts["inter_landmark"];
  for (const StepOutput& s : result.steps)
    for (const RejectedRow& r : s.rejected) ++counts[r.landmark ? "inter_landmark" : "inter_robot"][ToString(r.type)];
  std::string y;
  for (const auto& [file, by_type] : counts) {
    y += indent + std::string(file) + ": {";
    bool first = true;
    for (const auto& [type, n] : by_type) {
      y += (first ? "" : ", ") + std::string(type) + ": " + std::to_string(n);
      first = false;
    }
    y += "}\n";
  }
  return y;
}

void AddRejectionFile(const std::filesystem::path& path, RejectionTotals* t) {
  CsvReader r(path, kRejectedHeader);
  bool truth = true;
  while (r.Next()) {
    const bool rejected = r.Int(6) != 0;
    if (r.Empty(7)) truth = false;  // no outliers.csv behind this run
    const bool outlier = !r.Empty(7) && r.Int(7) != 0;
    t->rejected += rejected;
    t->outliers += outlier;
    t->true_rejections += rejected && outlier;
  }
  t->has_truth = (t->trials == 0 || t->has_truth) && truth;
  ++t->trials;
}

namespace {

std::string Ratio(long num, long den) { return den > 0 ? FormatFixed(static_cast<double>(num) / static_cast<double>(den), 3) : ""; }

}  // namespace

std::string RejectionSummaryCsv(const std::vector<RejectionGroup>& groups) {
  std::string out = "variant,estimator,trials,rejected,outliers,true_rejections,precision,recall\n";
  for (const RejectionGroup& g : groups) {
    const RejectionTotals& t = g.totals;
    out += g.variant + "," + g.estimator + "," + std::to_string(t.trials) + "," + std::to_string(t.rejected) + ",";
    if (t.has_truth) {
      out += std::to_string(t.outliers) + "," + std::to_string(t.true_rejections) + "," +
             Ratio(t.true_rejections, t.rejected) + "," + Ratio(t.true_rejections, t.outliers) + "\n";
    } else {
      out += ",,,\n";
    }
  }
  return out;
}

std::string RejectionSummaryMarkdown(const std::vector<RejectionGroup>& groups) {
  std::string md = "| variant | estimator | trials | rejected | outliers | precision | recall |\n| --- | --- | --- | --- | --- | --- | --- |\n";
  for (const RejectionGroup& g : groups) {
    const RejectionTotals& t = g.totals;
    md += "| " + g.variant + " | " + g.estimator + " | " + std::to_string(t.trials) + " | " + std::to_string(t.rejected) +
          " | " + (t.has_truth ? std::to_string(t.outliers) : "") + " | " +
          (t.has_truth ? Ratio(t.true_rejections, t.rejected) : "") + " | " +
          (t.has_truth ? Ratio(t.true_rejections, t.outliers) : "") + " |\n";
  }
  return md;
}

}  // namespace mrloc
