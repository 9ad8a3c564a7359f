#include "pipeline/batch.h"

#include <algorithm>
#include <atomic>
#include <map>
#include <random>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <mutex>
#include <ostream>
#include <set>
#include <sstream>
#include <thread>

#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"
#include "estimate/common/error.h"
#include "estimate/graph/project.h"
#include "evaluate/bootstrap.h"
#include "evaluate/plot.h"
#include "pipeline/config.h"
#include "pipeline/process.h"
#include "pipeline/progress.h"

namespace mrloc {

namespace fs = std::filesystem;

namespace {

struct Run {
  std::size_t trial;
  std::string variant;
  std::string estimator;
};

fs::path RunPath(const BatchRequest& r, const Run& run) {
  return r.out / "runs" / r.trials[run.trial].filename() / run.variant / (run.estimator + ".csv");
}

}  // namespace

namespace {

MeasurementSet Variant(const fs::path& dir, const std::string& variant) {
  return ApplyVariant(ReadMeasurementSet(dir), variant);
}

std::string Cell(double v) { return std::isfinite(v) ? FormatDouble(v) : ""; }

}  // namespace

// Aggregates OUT/runs into summary.csv, summary.md, summary.tex and bias/std plots.
std::string AggregateBatch(const BatchRequest& request) {
  // Aggregate: one (variant, estimator) group at a time, trials in order.
  std::string summary =
      "variant,estimator,k,robot,n,bias,bias_lo,bias_hi,std,std_lo,std_hi,rms,rms_lo,rms_hi\n";
  std::string md;
  int last_step = 0;
  std::vector<std::pair<std::string, std::vector<BootstrapStatistics::Row>>> groups;
  std::map<std::pair<std::string, int>, std::vector<std::pair<double, double>>> per_robot;  // (final, mean) per trial
  for (const auto& v : request.variants) {
    for (const auto& e : request.estimators) {
      BootstrapStatistics stats(request.bootstrap, request.seed);
      for (std::size_t t = 0; t < request.trials.size(); ++t) {
        const fs::path p = RunPath(request, {t, v, e});
        std::error_code ec;
        if (!fs::exists(p, ec)) continue;  // failed: reported above
        const std::vector<PoseError> errors =
            ComputeErrors(ReadPoseTable(request.trials[t] / "truth.csv"), ReadPoseTable(p));
        stats.AddTrial(t, errors);
        // Per robot: the final step's position error and the mean over steps, for robots.csv.
        std::map<int, std::pair<int, double>> last;
        std::map<int, std::pair<double, int>> mean;
        for (const PoseError& pe : errors) {
          const double err = pe.e_t.norm();
          const bool first = !last.count(pe.id.robot);
          auto& l = last[pe.id.robot];
          if (first || pe.id.k >= l.first) l = {pe.id.k, err};
          mean[pe.id.robot].first += err;
          mean[pe.id.robot].second += 1;
        }
        for (const auto& [robot, l] : last)
          per_robot[{v + "/" + e, robot}].push_back({l.second, mean[robot].first / mean[robot].second});
      }
      const auto rows = stats.Rows();
      CsvLineWriter w(&summary);
      for (const auto& r : rows) {
        const auto& q = r.point;
        last_step = std::max(last_step, q.id.k);
        w.Str(v).Str(e).Int(q.id.k).Int(q.id.robot).Int(q.n);
        w.Str(Cell(q.bias)).Str(Cell(r.bias_lo)).Str(Cell(r.bias_hi));
        w.Str(Cell(q.std)).Str(Cell(r.std_lo)).Str(Cell(r.std_hi));
        w.Str(Cell(q.rms)).Str(Cell(r.rms_lo)).Str(Cell(r.rms_hi)).End();
      }
      groups.emplace_back(v + "/" + e, rows);
    }
  }
  WriteFileAtomic(request.out / "summary.csv", summary);

  const std::vector<int> steps = request.table_steps.empty() ? DefaultTableSteps(last_step) : request.table_steps;
  const std::set<int> wanted(steps.begin(), steps.end());
  md = "Robot " + std::to_string(request.table_robot) + ", position error over " +
       std::to_string(static_cast<int>(request.trials.size())) + " trials: bias ‖E[e]‖, std √tr Cov(e), RMS, each with its 95% " +
       "bootstrap interval (Knuth & Barooah 2013, Sec. 6).\n\n"
       "| variant/estimator | k | n | bias [m] | std [m] | RMS [m] |\n|---|---:|---:|---:|---:|---:|\n";
  char buf[320];
  for (const auto& [name, rows] : groups) {
    for (const auto& r : rows) {
      if (r.point.id.robot != request.table_robot || !wanted.count(r.point.id.k)) continue;
      std::snprintf(buf, sizeof buf, "| %s | %d | %ld | %.4g [%.4g, %.4g] | %.4g [%.4g, %.4g] | %.4g [%.4g, %.4g] |\n",
                    name.c_str(), r.point.id.k, r.point.n, r.point.bias, r.bias_lo, r.bias_hi, r.point.std,
                    r.std_lo, r.std_hi, r.point.rms, r.rms_lo, r.rms_hi);
      md += buf;
    }
  }
  WriteFileAtomic(request.out / "summary.md", md);


  // robots.csv / robots.md: per robot, the mean over trials of the final and of the mean-over-steps
  // position error, with percentile-bootstrap 95 % intervals over trials.
  {
    std::string csv = "variant,estimator,robot,n,final,final_lo,final_hi,mean,mean_lo,mean_hi\n";
    std::string rmd = "Position error per robot over " + std::to_string(request.trials.size()) +
                      " trials: final step and mean over steps, averaged over trials, 95% bootstrap intervals.\n\n"
                      "| variant/estimator | robot | n | final [m] | mean [m] |\n|---|---:|---:|---:|---:|\n";
    for (const auto& [key, vals] : per_robot) {
      std::mt19937_64 rng(request.seed);  // the same resamples for every group: comparable intervals
      const int n = static_cast<int>(vals.size());
      auto avg = [&](const std::vector<int>& idx, bool final_error) {
        double sum = 0;
        for (int i : idx) sum += final_error ? vals[i].first : vals[i].second;
        return sum / static_cast<double>(idx.size());
      };
      std::vector<int> all(n);
      for (int i = 0; i < n; ++i) all[i] = i;
      const double f = avg(all, true), m = avg(all, false);
      double flo = f, fhi = f, mlo = m, mhi = m;
      if (request.bootstrap > 0 && n > 1) {
        std::vector<double> fs, ms;
        std::uniform_int_distribution<int> pick(0, n - 1);
        std::vector<int> idx(n);
        for (int b = 0; b < request.bootstrap; ++b) {
          for (int& i : idx) i = pick(rng);
          fs.push_back(avg(idx, true));
          ms.push_back(avg(idx, false));
        }
        std::sort(fs.begin(), fs.end());
        std::sort(ms.begin(), ms.end());
        const auto q = [](const std::vector<double>& x, double p) {
          return x[std::min(x.size() - 1, static_cast<size_t>(p * static_cast<double>(x.size())))];
        };
        flo = q(fs, 0.025); fhi = q(fs, 0.975); mlo = q(ms, 0.025); mhi = q(ms, 0.975);
      }
      const auto slash = key.first.find('/');
      CsvLineWriter w(&csv);
      w.Str(key.first.substr(0, slash)).Str(key.first.substr(slash + 1)).Int(key.second).Int(n);
      w.Double(f).Double(flo).Double(fhi).Double(m).Double(mlo).Double(mhi).End();
      std::snprintf(buf, sizeof buf, "| %s | %d | %d | %.3f [%.3f, %.3f] | %.3f [%.3f, %.3f] |\n", key.first.c_str(),
                    key.second, n, f, flo, fhi, m, mlo, mhi);
      rmd += buf;
    }
    WriteFileAtomic(request.out / "robots.csv", csv);
    WriteFileAtomic(request.out / "robots.md", rmd);
  }
  // LaTeX: the same rows as summary.md.
  std::string tex = "% mrloc batch: robot " + std::to_string(request.table_robot) +
                    " position error, 95% bootstrap intervals in brackets\n"
                    "\\begin{tabular}{llrrrr}\n\\hline\nmeasurements & estimator & $k$ & $n$ & bias [m] & std [m] \\\\\n\\hline\n";
  for (const auto& [name, rows] : groups) {
    const auto slash = name.find('/');
    for (const auto& r : rows) {
      if (r.point.id.robot != request.table_robot || !wanted.count(r.point.id.k)) continue;
      std::snprintf(buf, sizeof buf, "%s & %s & %d & %ld & %.3f [%.3f, %.3f] & %.3f [%.3f, %.3f] \\\\\n",
                    name.substr(0, slash).c_str(), name.substr(slash + 1).c_str(), r.point.id.k, r.point.n,
                    r.point.bias, r.bias_lo, r.bias_hi, r.point.std, r.std_lo, r.std_hi);
      tex += buf;
    }
  }
  tex += "\\hline\n\\end{tabular}\n";
  WriteFileAtomic(request.out / "summary.tex", tex);
  // Fig. 14 style: bias and std of the robot's position error against time, one line per group.
  for (const std::string metric : {"bias", "std"}) {
    std::vector<PlotSeries> series;
    bool drawn_dr = false;
    for (const auto& [name, rows] : groups) {
      // An estimator that ignores inter-robot rows (dr) gives the same curve on every variant:
      // draw it once, under its name (with landmarks it is another estimate, drawn per variant).
      const auto slash = name.find('/');
      const std::string variant = name.substr(0, slash), estimator = name.substr(slash + 1);
      const bool is_dr = !GetEstimator(estimator).traits.uses_inter_robot && !VariantUsesLandmarks(variant);
      if (is_dr && drawn_dr) continue;
      drawn_dr = drawn_dr || is_dr;
      PlotSeries ps;
      ps.label = is_dr && request.variants.size() > 1 ? estimator : name;
      for (const auto& r : rows) {
        if (r.point.id.robot != request.table_robot) continue;
        ps.x.push_back(r.point.id.k);
        ps.y.push_back(metric == "bias" ? r.point.bias : r.point.std);
      }
      series.push_back(ps);
    }
    PlotOptions po;
    po.title = metric + " of robot " + std::to_string(request.table_robot) + "'s position error, " +
               std::to_string(request.trials.size()) + " trials";
    po.y_label = metric + " (m)";
    WriteLinePlot(request.out / (metric + ".png"), series, po);
  }
  return md;
}

BatchReport RunBatch(const BatchRequest& original, const CommandIo& io) {
  if (original.trials.empty()) throw UsageError("batch: no trials given");
  BatchRequest request = original;
  // A trial is named by its directory: "runs/a/" (a shell glob's trailing slash) is "runs/a".
  for (fs::path& t : request.trials)
    while (!t.has_filename() && t.has_relative_path()) t = t.parent_path();
  // Recorded run directories (run.yaml) are processed into measurement sets first (cached), at
  // OUT/sets/NAME; their default variants are the pose rows and the four projections.
  bool any_run = false;
  std::vector<std::string> process_failures;
  std::vector<fs::path> kept;
  for (fs::path t : request.trials) {
    std::error_code ec;
    if (!fs::exists(t / "run.yaml", ec)) {
      kept.push_back(t);
      continue;
    }
    any_run = true;
    try {
    ProcessRequest pr;
    pr.run_dir = t;
    pr.out = request.out / "processed" / t.filename();
    pr.estimate = false;
    pr.jobs = request.jobs;
    if (io.log) *io.log << "batch: processing run " << t.string() << "\n";
    const ProcessReport rep = RunProcess(pr, CommandIo{nullptr, false});
    for (const auto& w : rep.warnings)
      if (io.log) *io.log << "batch: " << t.filename().string() << ": warning: " << w << "\n";
    const fs::path set = request.out / "sets" / t.filename();
    fs::create_directories(set);
    fs::copy(rep.measurements, set, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    kept.push_back(set);
    } catch (const std::exception& e) {
      // A run that cannot be processed is reported; the others go on.
      process_failures.push_back(t.string() + " process: " + e.what());
      if (io.log) *io.log << "warning: " << process_failures.back() << "\n";
    }
  }
  request.trials = kept;
  if (request.trials.empty()) throw InputError("batch: no trial could be processed (" + process_failures.front() + ")");
  if (request.variants.empty()) {
    if (any_run) request.variants = {"pose", "orientation", "position", "bearing", "distance"};
    else request.variants = {"as-is"};
  }
  if (request.estimators.empty()) throw UsageError("batch: no estimators given");
  for (const std::string& v : request.variants) CheckVariant(v, "batch");
  std::set<std::string> names;
  for (const fs::path& t : request.trials) {
    if (!names.insert(t.filename().string()).second) {
      throw UsageError("batch: two trials are named '" + t.filename().string() + "'");
    }
    std::error_code ec;
    if (!fs::exists(t / "truth.csv", ec)) throw InputError(t / "truth.csv", 0, "batch needs the truth of every trial");
  }
  // Fail fast on bad estimator names or options, before any work.
  std::ostringstream options;
  for (const std::string& e : request.estimators) options << MakeEstimator(e, request.config).options_yaml;

  std::vector<Run> runs;
  for (std::size_t t = 0; t < request.trials.size(); ++t) {
    for (const auto& v : request.variants) {
      for (const auto& e : request.estimators) runs.push_back({t, v, e});
    }
  }
  BatchReport report;
  report.trials = static_cast<int>(request.trials.size());
  report.failures = process_failures;
  std::vector<const Run*> todo;
  for (const Run& r : runs) {
    std::error_code ec;
    if (fs::exists(RunPath(request, r), ec)) ++report.skipped;
    else todo.push_back(&r);
  }

  std::ostream* log = io.log;
  std::mutex mu;
  Progress progress("batch", static_cast<long>(todo.size()), log ? *log : std::cerr, io.terminal, log == nullptr);
  std::atomic<std::size_t> next{0};
  long done = 0;
  auto worker = [&] {
    while (true) {
      const std::size_t i = next++;
      if (i >= todo.size()) return;
      const Run& run = *todo[i];
      std::string failure;
      try {
        const MeasurementSet set = Variant(request.trials[run.trial], run.variant);
        ConfiguredEstimator est = MakeEstimator(run.estimator, request.config);
        WritePoseTable(RunPath(request, run), RunEstimator(*est.estimator, set).estimates);
      } catch (const std::exception& e) {
        failure = request.trials[run.trial].string() + " " + run.variant + "/" + run.estimator + ": " + e.what();
      }
      std::lock_guard lock(mu);
      if (!failure.empty()) {
        report.failures.push_back(failure);
        if (log) *log << "warning: " << failure << "\n";
      }
      progress.Update(++done);
    }
  };
  int jobs = WorkerThreads(request.jobs);
  jobs = std::max(1, std::min<int>(jobs, static_cast<int>(std::max<std::size_t>(1, todo.size()))));
  std::vector<std::thread> pool;
  for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
  for (auto& th : pool) th.join();
  progress.Finish();
  report.runs = static_cast<long>(todo.size() - (report.failures.size() - process_failures.size()));

  {
    std::string t = "trial,path\n";
    for (const auto& p : request.trials) t += p.filename().string() + "," + fs::absolute(p).string() + "\n";
    WriteFileAtomic(request.out / "trials.csv", t);
  }
  report.markdown = AggregateBatch(request);
  std::string failures = "trial_variant_estimator_error\n";
  for (const auto& f : report.failures) failures += f + "\n";
  WriteFileAtomic(request.out / "failures.csv", failures);
  std::ostringstream y;
  y << "# mrloc batch: the values in effect\n"
    << "trials: " << report.trials << "\n"
    << "variants: [";
  for (std::size_t i = 0; i < request.variants.size(); ++i) y << (i ? ", " : "") << request.variants[i];
  y << "]\nestimators:\n";
  std::istringstream opts(options.str());
  for (std::string line; std::getline(opts, line);) y << "  " << line << "\n";
  y << "bootstrap_replicates: " << request.bootstrap << "\n"
    << "bootstrap_seed: " << request.seed << "\n"
    << "runs_done: " << report.runs << "\n"
    << "runs_skipped_as_already_done: " << report.skipped << "\n"
    << "runs_failed: " << report.failures.size() << "\n";
  WriteFileAtomic(request.out / "batch.yaml", y.str());
  return report;
}

std::string RunTables(const TablesRequest& t) {
  BatchRequest r;
  r.out = t.dir;
  r.bootstrap = t.bootstrap;
  r.seed = t.seed;
  r.table_steps = t.table_steps;
  r.table_robot = t.table_robot;
  const fs::path list = t.dir / "trials.csv";
  std::error_code ec;
  if (!fs::exists(list, ec)) throw InputError(list, 0, "not a batch directory (no trials.csv): run mrloc batch first");
  CsvReader reader(list, {"trial", "path"});
  while (reader.Next()) r.trials.emplace_back(std::string(reader.Str(1)));
  if (r.trials.empty()) throw InputError(list, 0, "no trials");
  // Variants and estimators: whatever the runs hold, in the usual order.
  const std::vector<std::string> order{"as-is", "pose", "orientation", "position", "bearing", "distance"};
  std::set<std::string> variants, estimators;
  for (const auto& trial : r.trials) {
    const fs::path d = t.dir / "runs" / trial.filename();
    if (!fs::is_directory(d, ec)) continue;
    for (const auto& v : fs::directory_iterator(d)) {
      if (!v.is_directory()) continue;
      variants.insert(v.path().filename().string());
      for (const auto& e : fs::directory_iterator(v.path()))
        if (e.path().extension() == ".csv") estimators.insert(e.path().stem().string());
    }
  }
  if (variants.empty()) throw InputError(t.dir / "runs", 0, "no per-trial results");
  r.variants.clear();
  r.estimators.clear();
  for (const auto& v : order) if (variants.count(v)) r.variants.push_back(v);
  r.estimators = InRegistryOrder({estimators.begin(), estimators.end()});
  return AggregateBatch(r);
}

}  // namespace mrloc
