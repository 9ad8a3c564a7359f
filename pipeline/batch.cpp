// Over 400 lines: batch is one pipeline (process the recorded runs, list the runs, run this rank's
// share, aggregate), and its steps share the request and the run list; `tables` re-runs the last step.
#include "pipeline/batch.h"

#include <algorithm>
#include <map>
#include <iostream>
#include <optional>
#include <ostream>
#include <set>
#include <sstream>
#include <tuple>

#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"
#include "estimate/common/error.h"
#include "estimate/common/temporary.h"
#include "estimate/graph/project.h"
#include "evaluate/bootstrap.h"
#include "evaluate/consistency.h"
#include "evaluate/tables.h"
#include "estimate/registry.h"
#include "pipeline/batch_figures.h"
#include "pipeline/cluster.h"
#include "pipeline/config.h"
#include "pipeline/counts.h"
#include "pipeline/rejection.h"
#include "pipeline/process.h"
#include "pipeline/progress.h"
#include "pipeline/stage.h"
#include "pipeline/worker_pool.h"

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

// Beside a run's estimates: ESTIMATOR.counts.csv, what each robot of a distributed run computed
// and sent (counts.h); ESTIMATOR.rejected.csv, when the run rejected rows or the set has planted
// outliers (rejection.h).
fs::path CountsPath(const BatchRequest& r, const Run& run) {
  return fs::path(RunPath(r, run)).replace_extension(".counts.csv");
}
fs::path RejectedPath(const BatchRequest& r, const Run& run) {
  return fs::path(RunPath(r, run)).replace_extension(".rejected.csv");
}
// ESTIMATOR.key: the fingerprint of what the run's outputs depend on (RunKey). A run is done when
// its estimates file exists beside a key that matches; a changed trial file or option reruns
// exactly the runs that read it.
fs::path KeyPath(const BatchRequest& r, const Run& run) {
  return fs::path(RunPath(r, run)).replace_extension(".key");
}

// The trial's files, names and bytes (a measurement set is one flat directory).
std::string TrialFingerprint(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && !IsTemporaryName(e.path())) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  Fingerprint f;
  for (const fs::path& p : files) f.Add(p.filename().string()).Add(ReadFileToString(p));
  return f.Hex();
}

std::string RunKey(const std::string& trial_fingerprint, const std::string& variant, const std::string& options_yaml) {
  return "trial: " + trial_fingerprint + "\nvariant: " + variant + "\noptions: " +
         Fingerprint().Add(options_yaml).Hex() + "\n";
}

bool RunDone(const BatchRequest& request, const Run& run, const std::string& key) {
  std::error_code ec;
  if (!fs::exists(RunPath(request, run), ec) || !fs::exists(KeyPath(request, run), ec)) return false;
  return ReadFileToString(KeyPath(request, run)) == key;
}

MeasurementSet Variant(const fs::path& dir, const std::string& variant) {
  return ApplyVariant(ReadMeasurementSet(dir), variant);
}

}  // namespace

// Aggregates OUT/runs into summary.csv/md/tex, robots.csv/md and the bias/std plots, one
// (variant, estimator) group at a time, trials in order (evaluate/tables.h).
std::string AggregateBatch(const BatchRequest& request) {
  int last_step = 0;
  std::vector<GroupStatistics> groups;
  // Per (group, robot): the final and the mean-over-steps error of each trial, for robots.csv.
  std::map<std::pair<std::string, int>, std::vector<RobotErrorSummary>> per_robot;
  std::string nees_csv;  // groups whose estimates carry covariances
  std::vector<std::pair<std::string, std::vector<NeesStatistics::Row>>> nees_groups;  // for nees.png
  std::vector<CountsSummary> counts;  // distributed groups
  std::vector<RejectionGroup> rejection;  // groups with a rejected.csv
  for (const auto& v : request.variants) {
    for (const auto& e : request.estimators) {
      if (!RunsOnVariant(e, v)) continue;
      BootstrapStatistics stats(request.bootstrap, request.seed);
      NeesStatistics nees;
      std::vector<std::vector<RobotCounts>> counted;
      // Trials are read and scored in parallel, kChunk at a time (memory stays flat in the number
      // of trials), then accumulated in trial order (the statistics do not depend on the jobs).
      constexpr std::size_t kChunk = 64;
      struct Loaded {
        bool done = false;
        PoseTable truth, est;
        CovarianceTable cov;
        std::vector<PoseError> errors;
        std::optional<std::vector<RobotCounts>> counts;
        std::optional<RejectionTotals> rejection;
      };
      RejectionGroup rejected{v, e, {}};
      for (std::size_t first = 0; first < request.trials.size(); first += kChunk) {
        const std::size_t n = std::min(kChunk, request.trials.size() - first);
        std::vector<Loaded> chunk(n);
        ParallelFor(static_cast<long>(n), request.jobs, OnError::kStop, [&](long i, int) {
          const std::size_t t = first + static_cast<std::size_t>(i);
          const fs::path p = RunPath(request, {t, v, e});
          std::error_code ec;
          if (!fs::exists(p, ec)) return;  // failed: reported by the run
          Loaded& l = chunk[i];
          const fs::path c = CountsPath(request, {t, v, e});
          if (fs::exists(c, ec)) l.counts = ReadCountsCsv(c);
          const fs::path rj = RejectedPath(request, {t, v, e});
          if (fs::exists(rj, ec)) l.rejection = ReadRejectionFile(rj);
          l.truth = ReadPoseTable(request.trials[t] / "truth.csv");
          l.est = ReadPoseTable(p, &l.cov);
          l.errors = ComputeErrors(l.truth, l.est);
          l.done = true;
        });
        for (std::size_t i = 0; i < n; ++i) {
          const Loaded& l = chunk[i];
          if (!l.done) continue;
          if (l.counts) counted.push_back(*l.counts);
          if (l.rejection) rejected.totals += *l.rejection;
          stats.AddTrial(first + i, l.errors);
          nees.AddTrial(l.truth, l.est, l.cov);
          for (const auto& [robot, s] : PerRobotErrors(l.errors)) per_robot[{v + "/" + e, robot}].push_back(s);
        }
      }
      groups.push_back({v, e, stats.Rows(), stats.TeamRows()});
      if (!counted.empty()) counts.push_back(SummarizeCounts(v, e, counted, request.bootstrap, request.seed));
      if (rejected.totals.trials > 0) rejection.push_back(rejected);
      if (!nees.empty()) {
        nees_groups.emplace_back(v + "/" + e, nees.Rows());
        const std::string csv = NeesCsv(nees.AllRows(), "variant,estimator,", v + "," + e + ",");
        nees_csv += nees_csv.empty() ? csv : csv.substr(csv.find('\n') + 1);
      }
      for (const auto& r : groups.back().rows) last_step = std::max(last_step, r.point.id.k);
    }
  }
  const std::vector<int> steps = request.table_steps.empty() ? DefaultTableSteps(last_step) : request.table_steps;
  const long trials = static_cast<long>(request.trials.size());
  std::string md = SummaryMarkdown(groups, request.table_robot, steps, trials);
  if (!counts.empty()) {
    WriteFileAtomic(request.out / "counts.csv", CountsSummaryCsv(counts));
    md += "\n" + CountsSummaryMarkdown(counts);
  }
  if (!rejection.empty()) {
    WriteFileAtomic(request.out / "rejection.csv", RejectionSummaryCsv(rejection));
    md += "\nRows rejected as outliers, totals over the trials (rejection.csv):\n\n" + RejectionSummaryMarkdown(rejection);
  }
  WriteFileAtomic(request.out / "summary.csv", SummaryCsv(groups));
  WriteFileAtomic(request.out / "team.csv", TeamCsv(groups));
  if (!nees_csv.empty()) WriteFileAtomic(request.out / "nees.csv", nees_csv);
  WriteNeesPlot(request.out / "nees.png", nees_groups, request.table_robot);
  WriteFileAtomic(request.out / "summary.md", md);
  WriteFileAtomic(request.out / "summary.tex", SummaryLatex(groups, request.table_robot, steps));
  // Means over trials with percentile-bootstrap 95 % intervals, the same resamples for every group.
  std::vector<RobotTrialsRow> robots;
  for (const auto& [key, trials_of] : per_robot) {
    std::vector<std::vector<double>> columns(2);
    for (const RobotErrorSummary& s : trials_of) {
      columns[0].push_back(s.final);
      columns[1].push_back(s.mean);
    }
    const auto m = BootstrapMeans(columns, request.bootstrap, request.seed);
    const auto slash = key.first.find('/');
    robots.push_back({key.first.substr(0, slash), key.first.substr(slash + 1), key.second,
                      static_cast<long>(trials_of.size()), m[0], m[1]});
  }
  WriteFileAtomic(request.out / "robots.csv", RobotsCsv(robots));
  WriteFileAtomic(request.out / "robots.md", RobotsMarkdown(robots, trials));
  // The bound of the first variant whose sets carry covariances, drawn on std.png and in crlb.csv.
  std::map<int, double> crlb;
  if (request.crlb) {
    for (const auto& v : request.variants)
      if (crlb.empty() && v.find("landmarks") == std::string::npos) crlb = BatchCrlb(request, v);
  }
  if (!crlb.empty()) {
    std::string csv = "k,robot,position\n";
    for (const auto& [k, b] : crlb) csv += std::to_string(k) + "," + std::to_string(request.table_robot) + "," + FormatDouble(b) + "\n";
    WriteFileAtomic(request.out / "crlb.csv", csv);
  }
  WriteBiasStdPlots(request, groups, crlb);
  return md;
}

namespace {

// Recorded run directories (run.yaml) are processed into measurement sets first (cached), at
// OUT/sets/NAME; the other trials are kept as they are. Appends what could not be processed to
// *failures. Returns the trials, and whether any was a recorded run.
std::pair<std::vector<fs::path>, bool> ProcessRuns(const BatchRequest& request, const CommandIo& io,
                                                   std::vector<std::string>* failures) {
  bool any_run = false;
  std::vector<std::string>& process_failures = *failures;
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
    {
      fs::create_directories(set.parent_path());
      Temporary tmp(set);  // whole or not at all
      fs::remove_all(tmp.path());
      fs::copy(rep.measurements, tmp.path(), fs::copy_options::recursive);
      tmp.Commit();
    }
    kept.push_back(set);
    } catch (const std::exception& e) {
      // A run that cannot be processed is reported; the others go on.
      process_failures.push_back(t.string() + " process: " + e.what());
      if (io.log) *io.log << "warning: " << process_failures.back() << "\n";
    }
  }
  return {kept, any_run};
}

}  // namespace

BatchReport RunBatch(const BatchRequest& original, const CommandIo& io_in) {
  if (original.trials.empty()) throw UsageError("batch: no trials given");
  // Under mpirun (cluster.h) every rank runs its share of the runs; rank 0 alone processes the
  // recorded runs first, reports progress and writes the tables.
  const Cluster& cluster = ThisCluster();
  const CommandIo io = cluster.root() ? io_in : CommandIo{nullptr, false};
  BatchRequest request = original;
  if (cluster.size() > 1 && request.jobs == 0) request.jobs = 1;  // a rank per core
  if (cluster.root()) RemoveStaleTemporaries(request.out);  // of a batch that was killed
  // A trial is named by its directory: "runs/a/" (a shell glob's trailing slash) is "runs/a".
  for (fs::path& t : request.trials)
    while (!t.has_filename() && t.has_relative_path()) t = t.parent_path();
  std::vector<std::string> process_failures;
  std::vector<fs::path> kept;
  bool any_run = false;
  if (cluster.root()) std::tie(kept, any_run) = ProcessRuns(request, io, &process_failures);
  {  // rank 0's trials and failures on every rank
    std::vector<std::string> k;
    for (const auto& p : kept) k.push_back(p.string());
    const std::vector<std::string> trials = cluster.BroadcastList(k);
    kept.assign(trials.begin(), trials.end());
    any_run = cluster.Broadcast(any_run ? "1" : "0") == "1";
    process_failures = cluster.BroadcastList(process_failures);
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
    if (IsTemporaryName(t))
      throw InputError(t, 0, "is the temporary of an interrupted write, not a trial (the next simulate removes it)");
    if (!fs::exists(t / "truth.csv", ec)) throw InputError(t / "truth.csv", 0, "batch needs the truth of every trial");
  }
  // Fail fast on bad estimator names or options, before any work.
  std::ostringstream options;
  std::map<std::string, std::string> options_of;
  for (const std::string& e : request.estimators) {
    options_of[e] = MakeEstimator(e, request.config).options_yaml;
    options << options_of[e];
  }

  std::vector<Run> runs;
  for (std::size_t t = 0; t < request.trials.size(); ++t) {
    for (const auto& v : request.variants) {
      for (const auto& e : request.estimators)
        if (RunsOnVariant(e, v)) runs.push_back({t, v, e});
    }
  }
  BatchReport report;
  report.trials = static_cast<int>(request.trials.size());
  report.failures = process_failures;
  // Every trial's files are read and hashed, and every run's key compared, in the worker pool:
  // serial, this was a tenth of a Fig. 5 study on 2 cores (docs/performance.md).
  std::vector<std::string> trial_fingerprints(request.trials.size());
  ParallelFor(static_cast<long>(request.trials.size()), request.jobs, OnError::kStop,
              [&](long t, int) { trial_fingerprints[t] = TrialFingerprint(request.trials[t]); });
  std::vector<std::string> run_keys(runs.size());
  std::vector<char> already(runs.size(), 0);
  ParallelFor(static_cast<long>(runs.size()), request.jobs, OnError::kStop, [&](long i, int) {
    const Run& r = runs[i];
    run_keys[i] = RunKey(trial_fingerprints[r.trial], r.variant, options_of.at(r.estimator));
    already[i] = RunDone(request, r, run_keys[i]);
  });
  std::vector<const Run*> todo;
  std::vector<std::string> keys;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (already[i]) {
      ++report.skipped;
    } else {
      todo.push_back(&runs[i]);
      keys.push_back(std::move(run_keys[i]));
    }
  }

  std::ostream* log = io.log;
  Progress progress("batch", static_cast<long>(todo.size()), log ? *log : std::cerr, io.terminal, log == nullptr);
  auto name = [&](long i) {
    const Run& run = *todo[i];
    return request.trials[run.trial].string() + " " + run.variant + "/" + run.estimator;
  };
  PoolCallbacks callbacks;
  callbacks.on_done = [&](long done) { progress.Update(done); };
  callbacks.on_failure = [&](long i, const std::string& what) {
    if (log) *log << "warning: " << name(i) << ": " << what << "\n";
  };
  // This rank's share of the runs, by index; no rank writes before every rank has its list.
  std::vector<long> mine;
  for (long i = 0; i < static_cast<long>(todo.size()); ++i)
    if (cluster.Mine(i)) mine.push_back(i);
  cluster.Barrier();
  const auto failed_here = ParallelFor(static_cast<long>(mine.size()), request.jobs, OnError::kCollect, [&](long m, int) {
    const long i = mine[static_cast<std::size_t>(m)];
    const Run& run = *todo[i];
    const MeasurementSet set = Variant(request.trials[run.trial], run.variant);
    ConfiguredEstimator est = MakeEstimator(run.estimator, request.config);
    // The old outputs go first, then the key, then the new outputs, the estimates last: an
    // estimates file beside a matching key is always the key's.
    std::error_code ec;
    for (const fs::path& p : {RunPath(request, run), CountsPath(request, run), RejectedPath(request, run)})
      fs::remove(p, ec);
    WriteFileAtomic(KeyPath(request, run), keys[i]);
    const RunResult result = RunEstimator(*est.estimator, set);
    const std::vector<RobotCounts> counts = CountRun(result);
    if (!counts.empty()) WriteFileAtomic(CountsPath(request, run), CountsCsv(counts));
    if (HasRejectionRecord(result, set)) WriteFileAtomic(RejectedPath(request, run), RejectionCsv(result, set));
    WritePoseTable(RunPath(request, run), result.estimates, result.covariances);
  }, callbacks);
  progress.Finish();
  // Every rank's failures, in run order, on rank 0 (as one process would list them), then on all.
  std::vector<std::string> lines;
  for (const PoolFailure& f : failed_here) {
    const long i = mine[static_cast<std::size_t>(f.index)];
    lines.push_back(std::to_string(i) + ' ' + name(i) + ": " + f.what);
  }
  std::vector<std::pair<long, std::string>> failed;
  for (const std::string& l : cluster.GatherList(lines)) failed.emplace_back(std::stol(l), l.substr(l.find(' ') + 1));
  std::sort(failed.begin(), failed.end());
  for (const auto& [i, what] : failed)  // the other ranks' failures, which only rank 0 reports
    if (!cluster.Mine(i) && log) *log << "warning: " << what << "\n";
  for (const auto& f : failed) report.failures.push_back(f.second);
  report.failures = cluster.BroadcastList(report.failures);
  // The runs done by every rank together: todo's size unless a rank ran what was not its share.
  report.runs = cluster.Sum(static_cast<long>(mine.size() - failed_here.size()));
  if (!cluster.root()) return report;  // rank 0 writes the rest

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
        // ESTIMATOR.csv; not ESTIMATOR.counts.csv beside it
        if (e.path().extension() == ".csv" && e.path().stem().extension().empty())
          estimators.insert(e.path().stem().string());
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
