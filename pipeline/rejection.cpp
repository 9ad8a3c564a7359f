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

RejectionTotals& RejectionTotals::operator+=(const RejectionTotals& o) {
  has_truth = (trials == 0 || has_truth) && (o.trials == 0 || o.has_truth);
  rejected += o.rejected;
  outliers += o.outliers;
  true_rejections += o.true_rejections;
  trials += o.trials;
  return *this;
}

RejectionTotals ReadRejectionFile(const std::filesystem::path& path) {
  CsvReader r(path, kRejectedHeader);
  RejectionTotals t;
  t.trials = 1;
  t.has_truth = true;
  while (r.Next()) {
    const bool rejected = r.Int(6) != 0;
    if (r.Empty(7)) t.has_truth = false;  // no outliers.csv behind this run
    const bool outlier = !r.Empty(7) && r.Int(7) != 0;
    t.rejected += rejected;
    t.outliers += outlier;
    t.true_rejections += rejected && outlier;
  }
  return t;
}

namespace {

const std::vector<std::string_view> kSummaryHeader = {"variant",  "estimator",       "trials",    "rejected",
                                                      "outliers", "true_rejections", "precision", "recall"};

std::string Ratio(long num, long den) { return den > 0 ? FormatFixed(static_cast<double>(num) / static_cast<double>(den), 3) : ""; }

}  // namespace

RejectionCells CellsOf(const RejectionTotals& t) {
  if (!t.has_truth) return {std::to_string(t.rejected), "", "", ""};
  return {std::to_string(t.rejected), std::to_string(t.outliers), Ratio(t.true_rejections, t.rejected),
          Ratio(t.true_rejections, t.outliers)};
}

std::string RejectionSummaryCsv(const std::vector<RejectionGroup>& groups) {
  std::string out = CsvHeaderLine(kSummaryHeader);
  for (const RejectionGroup& g : groups) {
    const RejectionCells c = CellsOf(g.totals);
    out += g.variant + "," + g.estimator + "," + std::to_string(g.totals.trials) + "," + c.rejected + "," + c.outliers +
           "," + (g.totals.has_truth ? std::to_string(g.totals.true_rejections) : "") + "," + c.precision + "," +
           c.recall + "\n";
  }
  return out;
}

std::vector<RejectionGroup> ReadRejectionSummary(const std::filesystem::path& path) {
  CsvReader r(path, kSummaryHeader);
  std::vector<RejectionGroup> groups;
  while (r.Next()) {
    RejectionTotals t;
    t.trials = r.Int(2);
    t.rejected = r.Int(3);
    t.has_truth = !r.Empty(4);
    if (t.has_truth) t.outliers = r.Int(4), t.true_rejections = r.Int(5);
    groups.push_back({std::string(r.Str(0)), std::string(r.Str(1)), t});
  }
  return groups;
}

std::string RejectionSummaryMarkdown(const std::vector<RejectionGroup>& groups) {
  std::string md = "| variant | estimator | trials | rejected | outliers | precision | recall |\n| --- | --- | --- | --- | --- | --- | --- |\n";
  for (const RejectionGroup& g : groups) {
    const RejectionCells c = CellsOf(g.totals);
    md += "| " + g.variant + " | " + g.estimator + " | " + std::to_string(g.totals.trials) + " | " + c.rejected + " | " +
          c.outliers + " | " + c.precision + " | " + c.recall + " |\n";
  }
  return md;
}

}  // namespace mrloc
