#include "pipeline/reproduce.h"


#include <cmath>
#include <cstdio>
#include <array>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"
#include "datasets/sim/simulator.h"
#include "estimate/common/error.h"
#include "estimate/common/temporary.h"
#include "evaluate/errors.h"
#include "evaluate/plot.h"
#include "pipeline/batch.h"
#include "pipeline/cluster.h"
#include "pipeline/config.h"
#include "pipeline/progress.h"
#include "pipeline/rejection.h"
#include "pipeline/sweep_table.h"
#include "pipeline/worker_pool.h"

#ifndef MRLOC_CONFIG_DIR
#define MRLOC_CONFIG_DIR "configs"
#endif

namespace mrloc {

namespace fs = std::filesystem;

fs::path FindStudyConfig(const std::string& name) {
  std::error_code ec;
  if (fs::is_regular_file(name, ec)) return name;
  std::string file = name;
  // PAPER-FIG names configs/PAPER/FIG.yaml (knuth2013-fig4, nerurkar2009-fig5, ...).
  for (const std::string paper : {"knuth2013", "nerurkar2009"}) {
    const std::string prefix = paper + "-";
    if (file.rfind(prefix, 0) == 0) file = paper + "/" + file.substr(prefix.size());
  }
  if (fs::path(file).extension() != ".yaml") file += ".yaml";
  const std::vector<fs::path> candidates = {fs::path(MRLOC_CONFIG_DIR) / file, fs::path("configs") / file};
  for (const auto& c : candidates) {
    if (fs::is_regular_file(c, ec)) return c;
  }
  std::string where;
  for (const auto& c : candidates) where += (where.empty() ? "" : ", ") + c.string();
  throw UsageError("no study '" + name + "' (looked for " + where + ")");
}

namespace {

struct SummaryRow {
  std::string value, variant, estimator;
  int k = 0, robot = 0;
  long n = 0;
  double bias = NAN, bias_lo = NAN, bias_hi = NAN, std = NAN, std_lo = NAN, std_hi = NAN, rms = NAN,
         rms_lo = NAN, rms_hi = NAN, rot_rms = NAN, rot_rms_lo = NAN, rot_rms_hi = NAN;
};

std::vector<SummaryRow> ReadBatchSummary(const fs::path& path, const std::string& value) {
  CsvReader r(path, {"variant", "estimator", "k", "robot", "n", "bias", "bias_lo", "bias_hi", "std",
                     "std_lo", "std_hi", "rms", "rms_lo", "rms_hi", "rot_rms", "rot_rms_lo", "rot_rms_hi"});
  std::vector<SummaryRow> rows;
  auto d = [&](std::size_t c) { return r.Empty(c) ? NAN : r.Double(c); };
  while (r.Next()) {
    rows.push_back({value, std::string(r.Str(0)), std::string(r.Str(1)), r.Int(2), r.Int(3), r.Int(4), d(5), d(6),
                    d(7), d(8), d(9), d(10), d(11), d(12), d(13), d(14), d(15), d(16)});
  }
  return rows;
}

// Batch's team.csv as rows of robot 0 (the whole team; only the RMS columns).
std::vector<SummaryRow> ReadBatchTeam(const fs::path& path, const std::string& value) {
  CsvReader r(path, {"variant", "estimator", "k", "n", "rms", "rms_lo", "rms_hi", "rot_rms", "rot_rms_lo", "rot_rms_hi"});
  std::vector<SummaryRow> rows;
  auto d = [&](std::size_t c) { return r.Empty(c) ? NAN : r.Double(c); };
  while (r.Next()) {
    SummaryRow row;
    row.value = value, row.variant = r.Str(0), row.estimator = r.Str(1), row.k = r.Int(2), row.robot = 0;
    row.n = r.Int(3);
    row.rms = d(4), row.rms_lo = d(5), row.rms_hi = d(6), row.rot_rms = d(7), row.rot_rms_lo = d(8), row.rot_rms_hi = d(9);
    rows.push_back(row);
  }
  return rows;
}

// Batch's crlb.csv (k,robot,position; docs/formats.md §6) as a std-plot series; none when the
// batch wrote no bound (its trials carry no covariances).
std::optional<PlotSeries> ReadBatchCrlb(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return std::nullopt;
  CsvReader r(path, {"k", "robot", "position"});
  PlotSeries s;
  s.label = "CRLB (filtering)";
  s.style = LineStyle::kDashed;
  while (r.Next()) {
    s.x.push_back(r.Int(0));
    s.y.push_back(r.Double(2));
  }
  return s;
}

std::string Cell(double v) { return std::isfinite(v) ? FormatDouble(v) : ""; }

// The final step against the sweep (sweep_table.h): writes final.csv and returns the Markdown,
// with each value's rejection totals from its batch's rejection.csv; its figures (final.png,
// final-BASE.png, rejection-BASE.png) go to *plots.
std::string FinalView(const StudyOptions& study, const fs::path& out, const std::vector<SummaryRow>& all, int last_step,
                      std::vector<LinePlot>* plots) {
  std::map<std::tuple<std::string, std::string, std::string>, RejectionCells> rejection;
  for (const std::string& value : study.values) {
    const fs::path path = out / (study.sweep + "=" + value) / "batch" / "rejection.csv";
    std::error_code ec;
    if (!fs::exists(path, ec)) continue;
    for (const RejectionGroup& g : ReadRejectionSummary(path)) rejection[{value, g.variant, g.estimator}] = CellsOf(g.totals);
  }
  std::vector<FinalPoint> points;
  for (const SummaryRow& r : all) {
    if (r.robot != study.robot || r.k != last_step) continue;
    FinalPoint p{r.value, r.variant, r.estimator, r.rms, r.rms_lo, r.rms_hi, "", "", "", ""};
    if (auto it = rejection.find({r.value, r.variant, r.estimator}); it != rejection.end()) {
      const RejectionCells& c = it->second;
      std::tie(p.rejected, p.outliers, p.precision, p.recall) = std::tie(c.rejected, c.outliers, c.precision, c.recall);
    }
    points.push_back(std::move(p));
  }
  WriteFileAtomic(out / "final.csv", FinalCsv(points, study.sweep));
  // final.png: every curve. Then per base estimator, with intervals and dead reckoning (the
  // estimator that uses no inter-robot row) dashed: final-BASE.png, and rejection-BASE.png where
  // any of its curves rejects. All capped at twice dead reckoning's largest error (sweep_table.h).
  std::string reference;
  for (const std::string& e : study.estimators)
    if (!GetEstimator(e).traits.uses_inter_robot) reference = e;
  const std::vector<FinalFigure> by_base = FinalFigures(points, reference);
  const double y_cap = by_base.empty() ? 0 : by_base.front().y_cap;
  const std::string at = ", final step k = " + std::to_string(last_step);
  const auto series = FinalSeries(points, false);
  if (!series.empty())
    plots->push_back({out / "final.png", series, {study.title + at, study.sweep, "RMS position error [m]", 900, 560, false, y_cap}});
  std::string figures;
  for (const FinalFigure& f : by_base) {
    plots->push_back({out / ("final-" + f.base + ".png"), f.rms,
                      {study.title + " - " + f.base + at, study.sweep, "RMS position error [m], 95% interval", 900, 560,
                       false, f.y_cap}});
    figures += ", final-" + f.base + ".png";
    if (f.rejection.empty()) continue;
    plots->push_back({out / ("rejection-" + f.base + ".png"), f.rejection,
                      {study.title + " - " + f.base + ", rejected rows", study.sweep, "precision (solid), recall (dashed)",
                       900, 560}});
    figures += ", rejection-" + f.base + ".png";
  }
  std::string md = "### The final step k = " + std::to_string(last_step) + " against " + study.sweep +
                   " (final.csv, final.png" + figures + ")\n\n" + FinalMarkdown(points, study.sweep);
  if (!study.gap_from.empty()) {
    std::string best;
    for (const std::string& e : study.gap_to) best += (best.empty() ? "" : ", ") + e;
    md += "\nShare of the gap each estimator closes between " + study.gap_from + " and the best of " + best +
          " (final RMS): (" + study.gap_from + " − X) / (" + study.gap_from + " − best).\n\n" +
          GapMarkdown(points, study.sweep, study.gap_from, study.gap_to);
  }
  return md;
}

}  // namespace

ReproduceReport RunReproduce(const ReproduceRequest& request, const CommandIo& io) {
  ReproduceReport report;
  report.config = FindStudyConfig(request.name);
  StudyOptions study = LoadStudyOptions(report.config);
  if (request.trials) study.trials = *request.trials;
  study.Validate();
  report.out = request.out.empty() ? fs::path("out") / fs::path(request.name).stem() : request.out;
  // Under mpirun (cluster.h) every rank simulates its share of the trials and runs its share of
  // each batch; rank 0 alone writes the rest.
  const Cluster& cluster = ThisCluster();
  const int jobs = cluster.size() > 1 && request.jobs == 0 ? 1 : request.jobs;
  fs::create_directories(report.out);
  if (cluster.root()) RemoveStaleTemporaries(report.out);  // of a study that was killed
  std::ostream& log = io.log ? *io.log : std::cerr;

  std::vector<std::string> values = study.values;
  if (values.empty()) values.push_back("");
  std::vector<SummaryRow> all;
  std::vector<PlotSeries> crlb;  // per sweep value, when its trials carry covariances
  std::ostringstream sims;
  for (const std::string& value : values) {
    std::vector<std::pair<std::string, std::string>> overrides;
    if (!study.sweep.empty()) overrides.emplace_back(study.sweep, value);
    const SimOptions sim = LoadSimulateOptions(report.config, overrides);
    sims << "# " << (study.sweep.empty() ? "simulate" : study.sweep + " = " + value) << "\n"
         << SimulateOptionsYaml(sim);
    const fs::path dir = report.out / (study.sweep.empty() ? "all" : study.sweep + "=" + value);
    const std::string label = study.sweep.empty() ? "" : study.sweep + "=" + value;
    // The trials were simulated with the options of sim/simulate.yaml: other options (a changed
    // config value) simulate them all again, and batch then reruns what reads them.
    const std::string sim_yaml = "seed: " + std::to_string(study.seed) + "\n" + SimulateOptionsYaml(sim);
    if (cluster.root()) {
      std::error_code ec;
      const fs::path written = dir / "sim" / "simulate.yaml";
      if (!fs::exists(written, ec) || ReadFileToString(written) != sim_yaml) {
        fs::remove_all(dir / "sim", ec);
        WriteFileAtomic(written, sim_yaml);
      }
    }
    // Simulate the missing trials; a trial directory appears whole or not at all.
    // Trials are independent (trial t's seed is TrialSeed(seed, t)), so they are simulated in
    // parallel, in the worker pool of batch.
    std::vector<fs::path> trials;
    for (int t = 0; t < study.trials; ++t) trials.push_back(dir / "sim" / TrialName(t));
    Progress progress("simulate " + (label.empty() ? "trials" : label), study.trials, log, io.terminal,
                      io.log == nullptr);
    PoolCallbacks on;
    on.on_done = [&](long done) { progress.Update(done); };
    cluster.Barrier();  // rank 0 has cleared what is stale
    ParallelFor(study.trials, jobs, OnError::kStop, [&](long t, int) {
      std::error_code ec;
      if (!cluster.Mine(t) || fs::exists(trials[t], ec)) return;
      WriteMeasurementSetAtomic(trials[t], SimulateTrial(sim, static_cast<std::uint64_t>(study.seed), static_cast<int>(t)));
    }, on);
    progress.Finish();
    cluster.Barrier();  // every trial is written
    BatchRequest batch;
    batch.trials = trials;
    batch.out = dir / "batch";
    batch.estimators = study.estimators;
    batch.variants = study.variants;
    batch.config = report.config;
    batch.jobs = jobs;
    batch.bootstrap = study.bootstrap;
    batch.seed = static_cast<std::uint64_t>(study.seed);
    batch.table_steps = study.table_steps;
    batch.table_robot = std::max(study.robot, 1);
    batch.crlb = study.crlb;
    const BatchReport b = RunBatch(batch, io);
    if (!b.failures.empty()) {
      throw std::runtime_error(std::to_string(b.failures.size()) + " runs failed in " + batch.out.string() +
                               " (see failures.csv)");
    }
    if (!cluster.root()) continue;  // rank 0 reads the batch and writes the study's files
    const auto rows = ReadBatchSummary(batch.out / "summary.csv", value);
    all.insert(all.end(), rows.begin(), rows.end());
    if (study.robot == 0) {  // the whole team: batch's team.csv, as rows of robot 0
      const auto team = ReadBatchTeam(batch.out / "team.csv", value);
      all.insert(all.end(), team.begin(), team.end());
    }
    if (auto bound = ReadBatchCrlb(batch.out / "crlb.csv")) {
      bound->label = (label.empty() ? "" : label + " ") + bound->label;
      crlb.push_back(std::move(*bound));
    }
  }

  if (!cluster.root()) return report;
  // Combined summary.
  std::string csv = (study.sweep.empty() ? std::string("value") : study.sweep) +
                    ",variant,estimator,k,robot,n,bias,bias_lo,bias_hi,std,std_lo,std_hi,rms,rms_lo,rms_hi,rot_rms,"
                    "rot_rms_lo,rot_rms_hi\n";
  CsvLineWriter w(&csv);
  int last_step = 0;
  for (const auto& r : all) {
    last_step = std::max(last_step, r.k);
    w.Str(r.value).Str(r.variant).Str(r.estimator).Int(r.k).Int(r.robot).Int(r.n);
    for (double v : {r.bias, r.bias_lo, r.bias_hi, r.std, r.std_lo, r.std_hi, r.rms, r.rms_lo, r.rms_hi, r.rot_rms,
                     r.rot_rms_lo, r.rot_rms_hi})
      w.Str(Cell(v));
    w.End();
  }
  WriteFileAtomic(report.out / "summary.csv", csv);

  // Curves: one per (value, estimator, variant); an estimator that uses no inter-robot row (dr)
  // is drawn once, for the first value, unless the sweep changes the robots' motion.
  const bool dr_once = study.sweep == "type" || study.sweep == "meas_kappa" || study.sweep == "range" ||
                       study.sweep == "drop_fraction" || study.sweep == "meas_trans_sigma";
  struct Curve {
    std::vector<double> k;
    std::array<std::vector<double>, 4> y, lo, hi;  // bias, std, rms, rot_rms and their 95 % intervals
  };
  std::map<std::string, Curve> curves;
  std::vector<std::string> order;
  auto no_inter_robot = [](const std::string& e) { return !GetEstimator(e).traits.uses_inter_robot; };
  for (const auto& r : all) {
    if (r.robot != study.robot) continue;
    if (r.k % study.plot_every != 0 && r.k != last_step) continue;
    if (dr_once && no_inter_robot(r.estimator) && r.value != values.front()) continue;
    std::string label = r.estimator;
    if (r.variant != "as-is") label = r.variant + " " + label;
    if (!r.value.empty() && !(dr_once && no_inter_robot(r.estimator))) label = study.sweep + "=" + r.value + " " + label;
    if (!curves.count(label)) order.push_back(label);
    auto& c = curves[label];
    c.k.push_back(r.k);
    const std::array<std::array<double, 3>, 4> m = {{{r.bias, r.bias_lo, r.bias_hi},
                                                     {r.std, r.std_lo, r.std_hi},
                                                     {r.rms, r.rms_lo, r.rms_hi},
                                                     {r.rot_rms, r.rot_rms_lo, r.rot_rms_hi}}};
    for (std::size_t i = 0; i < 4; ++i) {
      c.y[i].push_back(m[i][0]);
      c.lo[i].push_back(m[i][1]);
      c.hi[i].push_back(m[i][2]);
    }
  }
  const std::map<std::string, std::pair<int, std::string>> metric = {
      {"bias", {0, "bias ||E[e]|| [m]"}},
      {"std", {1, "std sqrt(tr Cov e) [m]"}},
      {"rms", {2, "RMS position error [m]"}},
      {"rot_rms", {3, "RMS orientation error [rad]"}}};
  const std::string who = study.robot == 0 ? std::string("every robot") : "robot " + std::to_string(study.robot);
  std::vector<LinePlot> plots;  // drawn side by side below (WriteLinePlots)
  for (const std::string& m : study.metrics) {
    std::vector<PlotSeries> series;
    for (const auto& label : order) {
      const auto& c = curves[label];
      const auto i = static_cast<std::size_t>(metric.at(m).first);
      PlotSeries ps{label, c.k, c.y[i]};
      if (study.bootstrap > 0) ps.lo = c.lo[i], ps.hi = c.hi[i];  // the shaded 95 % interval
      series.push_back(std::move(ps));
    }
    if (m == "std") series.insert(series.end(), crlb.begin(), crlb.end());
    plots.push_back({report.out / (m + ".png"), std::move(series),
                     {study.title + " - " + who + ", " + std::to_string(study.trials) + " trials", "step k",
                      metric.at(m).second, 900, 560}});
  }

  // Table.
  const std::vector<int> steps = study.table_steps.empty() ? DefaultTableSteps(last_step) : study.table_steps;
  const std::set<int> wanted(steps.begin(), steps.end());
  std::string md;
  char buf[400];
  if (study.robot == 0) {
    md = "## " + study.title + "\n\nEvery robot: RMS over the robots and " + std::to_string(study.trials) +
         " trials per curve, with 95% bootstrap intervals.\n\n"
         "| curve | k | RMS position [m] | RMS orientation [rad] |\n|---|---:|---:|---:|\n";
  } else {
    md = "## " + study.title + "\n\nRobot " + std::to_string(study.robot) + ", position error over " +
         std::to_string(study.trials) + " trials per curve, with 95% bootstrap intervals.\n\n"
         "| curve | k | bias [m] | std [m] | RMS [m] |\n|---|---:|---:|---:|---:|\n";
  }
  for (const auto& r : all) {
    if (r.robot != study.robot || !wanted.count(r.k)) continue;
    std::string label = (r.value.empty() ? "" : study.sweep + "=" + r.value + " ") +
                        (r.variant == "as-is" ? "" : r.variant + " ") + r.estimator;
    if (study.robot == 0) {
      std::snprintf(buf, sizeof buf, "| %s | %d | %.3g [%.3g, %.3g] | %.3g [%.3g, %.3g] |\n", label.c_str(), r.k, r.rms,
                    r.rms_lo, r.rms_hi, r.rot_rms, r.rot_rms_lo, r.rot_rms_hi);
    } else {
      std::snprintf(buf, sizeof buf, "| %s | %d | %.3g [%.3g, %.3g] | %.3g [%.3g, %.3g] | %.3g [%.3g, %.3g] |\n",
                    label.c_str(), r.k, r.bias, r.bias_lo, r.bias_hi, r.std, r.std_lo, r.std_hi, r.rms, r.rms_lo,
                    r.rms_hi);
    }
    md += buf;
  }
  if (!study.sweep.empty()) md += "\n" + FinalView(study, report.out, all, last_step, &plots);
  WriteLinePlots(plots, jobs);
  report.markdown = md;
  WriteFileAtomic(report.out / "summary.md", md);

  std::ostringstream y;
  y << "# mrloc reproduce: the values in effect\n"
    << "config: \"" << report.config.string() << "\"\n"
    << StudyOptionsYaml(study) << sims.str();
  for (const auto& e : study.estimators) y << MakeEstimator(e, report.config).options_yaml;
  WriteFileAtomic(report.out / "study.yaml", y.str());
  return report;
}

}  // namespace mrloc
