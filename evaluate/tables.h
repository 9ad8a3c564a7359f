// The tables mrloc writes (docs/formats.md §5): process's per-robot error table, and batch's
// summary.csv / summary.md / summary.tex (per-step bias, std, RMS across trials with bootstrap
// intervals, Knuth & Barooah 2013 Sec. 6) and robots.csv / robots.md.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "evaluate/bootstrap.h"
#include "evaluate/errors.h"

namespace mrloc {

// One estimate of one run: process's report.md table row.
struct RunErrorRow {
  std::string estimator;
  std::string measurements;                     // the variant, or "none"
  std::map<int, RobotErrorSummary> robots;
};
// | estimate | measurements | robot i final (m) | robot i mean (m) | ... for each of `robots`.
std::string RunErrorTable(const std::vector<int>& robots, const std::vector<RunErrorRow>& rows);

// One (variant, estimator) group of a batch.
struct GroupStatistics {
  std::string variant, estimator;
  std::vector<BootstrapStatistics::Row> rows;   // (k, robot) order
  std::vector<BootstrapStatistics::TeamRow> team;  // k order
};
// variant,estimator,k,robot,n,bias,bias_lo,bias_hi,std,std_lo,std_hi,rms,rms_lo,rms_hi,
// rot_rms,rot_rms_lo,rot_rms_hi
std::string SummaryCsv(const std::vector<GroupStatistics>& groups);
// variant,estimator,k,n,rms,rms_lo,rms_hi,rot_rms,rot_rms_lo,rot_rms_hi: the whole team
std::string TeamCsv(const std::vector<GroupStatistics>& groups);
// Robot `robot` at `steps`, Markdown with its caption, and LaTeX (the same rows).
std::string SummaryMarkdown(const std::vector<GroupStatistics>& groups, int robot, const std::vector<int>& steps,
                            long trials);
std::string SummaryLatex(const std::vector<GroupStatistics>& groups, int robot, const std::vector<int>& steps);

// One robot of one group: its final and mean-over-steps error averaged over n trials.
struct RobotTrialsRow {
  std::string variant, estimator;
  int robot = 0;
  long n = 0;
  MeanInterval final, mean;
};
std::string RobotsCsv(const std::vector<RobotTrialsRow>& rows);
std::string RobotsMarkdown(const std::vector<RobotTrialsRow>& rows, long trials);

}  // namespace mrloc
