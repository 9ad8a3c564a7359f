#include "evaluate/tables.h"

#include <cmath>
#include <cstdio>
#include <set>

#include "datasets/io/csv.h"

namespace mrloc {

namespace {

std::string Cell(double v) { return std::isfinite(v) ? FormatDouble(v) : ""; }

// Each row of robot `robot` at one of `steps`, with its group.
template <class Each>
void ForTableRows(const std::vector<GroupStatistics>& groups, int robot, const std::vector<int>& steps, Each each) {
  const std::set<int> wanted(steps.begin(), steps.end());
  for (const GroupStatistics& g : groups)
    for (const auto& r : g.rows)
      if (r.point.id.robot == robot && wanted.count(r.point.id.k)) each(g, r);
}

// "v [lo, hi]" in the printf format `f` (three doubles).
std::string Interval(const char* f, double v, double lo, double hi) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, v, lo, hi);
  return buf;
}

}  // namespace

std::string RunErrorTable(const std::vector<int>& robots, const std::vector<RunErrorRow>& rows) {
  std::string md = "| estimate | measurements |";
  for (int id : robots) md += " robot " + std::to_string(id) + " final (m) | robot " + std::to_string(id) + " mean (m) |";
  md += "\n| --- | --- |";
  for (std::size_t i = 0; i < robots.size(); ++i) md += " ---: | ---: |";
  md += "\n";
  for (const RunErrorRow& row : rows) {
    md += "| " + row.estimator + " | " + row.measurements + " |";
    for (int id : robots) {
      char buf[64];
      const auto it = row.robots.find(id);
      if (it != row.robots.end())
        std::snprintf(buf, sizeof buf, " %.3f | %.3f |", it->second.final, it->second.mean);
      else
        std::snprintf(buf, sizeof buf, " – | – |");
      md += buf;
    }
    md += "\n";
  }
  return md;
}

std::string SummaryCsv(const std::vector<GroupStatistics>& groups) {
  std::string csv =
      "variant,estimator,k,robot,n,bias,bias_lo,bias_hi,std,std_lo,std_hi,rms,rms_lo,rms_hi,rot_rms,rot_rms_lo,"
      "rot_rms_hi\n";
  CsvLineWriter w(&csv);
  for (const GroupStatistics& g : groups)
    for (const auto& r : g.rows) {
      const auto& q = r.point;
      w.Str(g.variant).Str(g.estimator).Int(q.id.k).Int(q.id.robot).Int(q.n);
      w.Str(Cell(q.bias)).Str(Cell(r.bias_lo)).Str(Cell(r.bias_hi));
      w.Str(Cell(q.std)).Str(Cell(r.std_lo)).Str(Cell(r.std_hi));
      w.Str(Cell(q.rms)).Str(Cell(r.rms_lo)).Str(Cell(r.rms_hi));
      w.Str(Cell(q.rot_rms)).Str(Cell(r.rot_rms_lo)).Str(Cell(r.rot_rms_hi)).End();
    }
  return csv;
}

std::string TeamCsv(const std::vector<GroupStatistics>& groups) {
  std::string csv = "variant,estimator,k,n,rms,rms_lo,rms_hi,rot_rms,rot_rms_lo,rot_rms_hi\n";
  CsvLineWriter w(&csv);
  for (const GroupStatistics& g : groups)
    for (const auto& r : g.team) {
      w.Str(g.variant).Str(g.estimator).Int(r.k).Int(r.n);
      w.Str(Cell(r.rms)).Str(Cell(r.rms_lo)).Str(Cell(r.rms_hi));
      w.Str(Cell(r.rot_rms)).Str(Cell(r.rot_rms_lo)).Str(Cell(r.rot_rms_hi)).End();
    }
  return csv;
}

std::string SummaryMarkdown(const std::vector<GroupStatistics>& groups, int robot, const std::vector<int>& steps,
                            long trials) {
  std::string md = "Robot " + std::to_string(robot) + ", position error over " + std::to_string(trials) +
                   " trials: bias ‖E[e]‖, std √tr Cov(e), RMS, each with its 95% bootstrap interval (Knuth & "
                   "Barooah 2013, Sec. 6).\n\n"
                   "| variant/estimator | k | n | bias [m] | std [m] | RMS [m] |\n|---|---:|---:|---:|---:|---:|\n";
  ForTableRows(groups, robot, steps, [&](const GroupStatistics& g, const BootstrapStatistics::Row& r) {
    const char* f = "%.4g [%.4g, %.4g]";
    md += "| " + g.variant + "/" + g.estimator + " | " + std::to_string(r.point.id.k) + " | " +
          std::to_string(r.point.n) + " | " + Interval(f, r.point.bias, r.bias_lo, r.bias_hi) + " | " +
          Interval(f, r.point.std, r.std_lo, r.std_hi) + " | " + Interval(f, r.point.rms, r.rms_lo, r.rms_hi) + " |\n";
  });
  return md;
}

std::string SummaryLatex(const std::vector<GroupStatistics>& groups, int robot, const std::vector<int>& steps) {
  std::string tex = "% mrloc batch: robot " + std::to_string(robot) +
                    " position error, 95% bootstrap intervals in brackets\n"
                    "\\begin{tabular}{llrrrr}\n\\hline\nmeasurements & estimator & $k$ & $n$ & bias [m] & std [m] "
                    "\\\\\n\\hline\n";
  ForTableRows(groups, robot, steps, [&](const GroupStatistics& g, const BootstrapStatistics::Row& r) {
    const char* f = "%.3f [%.3f, %.3f]";
    tex += g.variant + " & " + g.estimator + " & " + std::to_string(r.point.id.k) + " & " + std::to_string(r.point.n) +
           " & " + Interval(f, r.point.bias, r.bias_lo, r.bias_hi) + " & " + Interval(f, r.point.std, r.std_lo, r.std_hi) +
           " \\\\\n";
  });
  return tex + "\\hline\n\\end{tabular}\n";
}

std::string RobotsCsv(const std::vector<RobotTrialsRow>& rows) {
  std::string csv = "variant,estimator,robot,n,final,final_lo,final_hi,mean,mean_lo,mean_hi\n";
  CsvLineWriter w(&csv);
  for (const RobotTrialsRow& r : rows) {
    w.Str(r.variant).Str(r.estimator).Int(r.robot).Int(r.n);
    w.Double(r.final.mean).Double(r.final.lo).Double(r.final.hi).Double(r.mean.mean).Double(r.mean.lo).Double(r.mean.hi);
    w.End();
  }
  return csv;
}

std::string RobotsMarkdown(const std::vector<RobotTrialsRow>& rows, long trials) {
  std::string md = "Position error per robot over " + std::to_string(trials) +
                   " trials: final step and mean over steps, averaged over trials, 95% bootstrap intervals.\n\n"
                   "| variant/estimator | robot | n | final [m] | mean [m] |\n|---|---:|---:|---:|---:|\n";
  for (const RobotTrialsRow& r : rows) {
    const char* f = "%.3f [%.3f, %.3f]";
    md += "| " + r.variant + "/" + r.estimator + " | " + std::to_string(r.robot) + " | " + std::to_string(r.n) + " | " +
          Interval(f, r.final.mean, r.final.lo, r.final.hi) + " | " + Interval(f, r.mean.mean, r.mean.lo, r.mean.hi) +
          " |\n";
  }
  return md;
}

}  // namespace mrloc
