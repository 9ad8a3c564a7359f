// Outlier-rejection accounting (docs/formats.md §3 and §6): which rows a run rejected, against the
// planted outliers of a simulated set (outliers.csv) where it has them.
//   OUT.rejected.csv   file,line,k,observer,target,type,rejected,outlier: one line per row that was
//                      rejected or is a planted outlier (file: inter_robot or inter_landmark;
//                      rejected 0/1; outlier 0/1, 0 for landmark rows, empty where the set has no
//                      outliers.csv)
//   rejection.csv      (batch) variant,estimator,trials,rejected,outliers,true_rejections,
//                      precision,recall: totals over the trials, precision = true/rejected and
//                      recall = true/outliers (empty when undefined)
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "estimate/estimator.h"

namespace mrloc {

// The rows of OUT.rejected.csv for a run on `set` (the variant it ran on).
std::string RejectionCsv(const RunResult& result, const MeasurementSet& set);
// Whether a run has anything for that file: a rejected row, or planted outliers.
bool HasRejectionRecord(const RunResult& result, const MeasurementSet& set);

// "inter_robot: {pose: 3}\n  inter_landmark: {}" counts by file and type, for OUT.summary.yaml.
std::string RejectedCountsYaml(const RunResult& result, const std::string& indent);

struct RejectionTotals {
  long rejected = 0, outliers = 0, true_rejections = 0;
  bool has_truth = false;  // every trial's file had outlier truth
  long trials = 0;
  // Sums; the truth holds only if it held for both.
  RejectionTotals& operator+=(const RejectionTotals& other);
};
// One OUT.rejected.csv as totals of one trial.
RejectionTotals ReadRejectionFile(const std::filesystem::path& path);

// The cells rejection.csv shows for totals: rejected, outliers, precision, recall (the last three
// empty without truth, a ratio empty where undefined).
struct RejectionCells {
  std::string rejected, outliers, precision, recall;
};
RejectionCells CellsOf(const RejectionTotals& t);

struct RejectionGroup {
  std::string variant, estimator;
  RejectionTotals totals;
};
std::string RejectionSummaryCsv(const std::vector<RejectionGroup>& groups);
std::vector<RejectionGroup> ReadRejectionSummary(const std::filesystem::path& path);
std::string RejectionSummaryMarkdown(const std::vector<RejectionGroup>& groups);

}  // namespace mrloc
