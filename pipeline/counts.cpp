#include "pipeline/counts.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "datasets/io/csv.h"
#include "evaluate/bootstrap.h"

namespace mrloc {

std::vector<RobotCounts> CountRun(const RunResult& result) {
  long solves = 0, iterations = 0, linear = 0;
  for (const StepOutput& s : result.steps) {
    solves += static_cast<long>(s.solves.size());
    for (const SolveSummary& ss : s.solves) {
      iterations += ss.iterations;
      linear += ss.linear_iterations;
    }
  }
  std::map<int, RobotCounts> by_robot;
  bool any_operations = false;
  for (const StepOutput& s : result.steps) {
    for (const auto& [robot, c] : s.sent) {
      RobotCounts& r = by_robot[robot];
      r.messages += c.messages;
      r.numbers += c.numbers;
    }
    any_operations = any_operations || !s.operations.empty();
  }
  if (any_operations) {
    for (auto& [robot, r] : by_robot) r.operations = 0;
    for (const StepOutput& s : result.steps)
      for (const auto& [robot, ops] : s.operations)
        if (by_robot.count(robot)) by_robot[robot].operations += ops;
  }
  std::vector<RobotCounts> out;
  for (auto& [robot, r] : by_robot) {
    r.robot = robot;
    r.steps = static_cast<long>(result.steps.size());
    r.solves = solves;
    r.iterations = iterations;
    r.linear_iterations = linear;
    out.push_back(r);
  }
  return out;
}

namespace {
constexpr const char* kColumns[] = {"robot",    "steps",   "solves",  "iterations", "linear_iterations",
                                    "messages", "numbers", "operations"};

// A count: a whole, non-negative number that a double holds exactly (operations pass 2^31).
long CountCell(const CsvReader& r, std::size_t col) {
  const double v = r.Double(col);
  if (v < 0 || v != std::floor(v) || v > 9.0e15) r.Fail(std::string(kColumns[col]) + " must be a whole count >= 0");
  return static_cast<long>(v);
}
}  // namespace

std::string CountsCsv(const std::vector<RobotCounts>& rows) {
  std::string csv = "robot,steps,solves,iterations,linear_iterations,messages,numbers,operations\n";
  CsvLineWriter w(&csv);
  for (const RobotCounts& r : rows) {
    w.Int(r.robot).Int(r.steps).Int(r.solves).Int(r.iterations).Int(r.linear_iterations).Int(r.messages).Int(r.numbers);
    if (r.operations >= 0) w.Int(r.operations);
    else w.Empty();
    w.End();
  }
  return csv;
}

std::vector<RobotCounts> ReadCountsCsv(const std::filesystem::path& path) {
  CsvReader r(path, std::vector<std::string_view>(std::begin(kColumns), std::end(kColumns)));
  std::vector<RobotCounts> rows;
  while (r.Next()) {
    RobotCounts c;
    c.robot = r.Int(0);
    if (c.robot < 0) r.Fail("robot must be >= 0");
    c.steps = CountCell(r, 1);
    c.solves = CountCell(r, 2);
    c.iterations = CountCell(r, 3);
    c.linear_iterations = CountCell(r, 4);
    c.messages = CountCell(r, 5);
    c.numbers = CountCell(r, 6);
    c.operations = r.Empty(7) ? -1 : CountCell(r, 7);
    rows.push_back(c);
  }
  if (rows.empty()) r.Fail("no robots");
  return rows;
}

CountsSummary SummarizeCounts(const std::string& variant, const std::string& estimator,
                              const std::vector<std::vector<RobotCounts>>& trials, int replicates,
                              std::uint64_t seed) {
  CountsSummary s;
  s.variant = variant;
  s.estimator = estimator;
  s.trials = static_cast<long>(trials.size());
  if (trials.empty()) return s;
  bool operations = true;
  for (const auto& t : trials)
    for (const RobotCounts& r : t) operations = operations && r.operations >= 0;
  std::vector<std::pair<std::string, long RobotCounts::*>> fields{{"iterations", &RobotCounts::iterations},
                                                                  {"linear_iterations", &RobotCounts::linear_iterations},
                                                                  {"messages", &RobotCounts::messages},
                                                                  {"numbers", &RobotCounts::numbers}};
  if (operations) fields.emplace_back("operations", &RobotCounts::operations);
  // Columns 2q: the robots' mean in each trial; 2q + 1: the largest robot's.
  std::vector<std::vector<double>> columns(2 * fields.size());
  for (const auto& t : trials) {
    for (std::size_t q = 0; q < fields.size(); ++q) {
      double sum = 0, max = 0;
      for (const RobotCounts& r : t) {
        const double v = static_cast<double>(r.*fields[q].second);
        sum += v;
        max = std::max(max, v);
      }
      columns[2 * q].push_back(sum / static_cast<double>(t.size()));
      columns[2 * q + 1].push_back(max);
    }
  }
  const std::vector<MeanInterval> m = BootstrapMeans(columns, replicates, seed);
  for (std::size_t q = 0; q < fields.size(); ++q) {
    s.quantities.push_back({fields[q].first, m[2 * q].mean, m[2 * q].lo, m[2 * q].hi, m[2 * q + 1].mean, m[2 * q + 1].lo,
                            m[2 * q + 1].hi});
  }
  return s;
}

std::string CountsSummaryCsv(const std::vector<CountsSummary>& summaries) {
  std::string csv = "variant,estimator,trials,quantity,mean,mean_lo,mean_hi,max,max_lo,max_hi\n";
  CsvLineWriter w(&csv);
  for (const CountsSummary& s : summaries)
    for (const auto& q : s.quantities) {
      w.Str(s.variant).Str(s.estimator).Int(s.trials).Str(q.name);
      w.Double(q.mean).Double(q.lo).Double(q.hi).Double(q.max_mean).Double(q.max_lo).Double(q.max_hi).End();
    }
  return csv;
}

std::string CountsSummaryMarkdown(const std::vector<CountsSummary>& summaries) {
  std::string md =
      "What each robot computed and sent over a whole run (team totals for the iterations): the mean over the "
      "robots, then over the trials, with 95% bootstrap intervals over the trials.\n\n"
      "| variant/estimator | trials | iterations | linear iterations | messages | numbers | operations |\n"
      "|---|---:|---:|---:|---:|---:|---:|\n";
  auto cell = [](const CountsSummary& s, const std::string& name) {
    for (const auto& q : s.quantities) {
      if (q.name != name) continue;
      char buf[96];
      std::snprintf(buf, sizeof buf, "%.3g [%.3g, %.3g]", q.mean, q.lo, q.hi);
      return std::string(buf);
    }
    return std::string("–");
  };
  for (const CountsSummary& s : summaries) {
    md += "| " + s.variant + "/" + s.estimator + " | " + std::to_string(s.trials) + " | " + cell(s, "iterations") +
          " | " + cell(s, "linear_iterations") + " | " + cell(s, "messages") + " | " + cell(s, "numbers") + " | " +
          cell(s, "operations") + " |\n";
  }
  return md;
}

}  // namespace mrloc
