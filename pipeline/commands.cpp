// Over 400 lines: the library functions of the small commands (estimate, project, evaluate, crlb,
// simulate), one each, sharing the YAML and file helpers at the top.
#include "pipeline/commands.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <ostream>
#include <sstream>
#include <thread>

#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"
#include "datasets/io/outlier_io.h"
#include "datasets/sim/simulator.h"
#include "estimate/common/error.h"
#include "estimate/common/temporary.h"
#include "estimate/graph/project.h"
#include "datasets/io/covariance_io.h"
#include "evaluate/consistency.h"
#include "evaluate/crlb.h"
#include "evaluate/errors.h"
#include "estimate/registry.h"
#include "pipeline/config.h"
#include "pipeline/run.h"
#include "datasets/sim/recorded_run.h"
#include "datasets/sim/seed.h"
#include "pipeline/progress.h"
#include "pipeline/rejection.h"

namespace mrloc {

namespace fs = std::filesystem;

namespace {

std::ostream& NullStream() {
  static std::ostream null(nullptr);
  return null;
}

std::ostream& Log(const CommandIo& io) { return io.log ? *io.log : NullStream(); }

std::unique_ptr<Progress> MakeProgress(const CommandIo& io, std::string label, long total) {
  return std::make_unique<Progress>(std::move(label), total, Log(io), io.terminal, io.log == nullptr);
}

std::string Quoted(const fs::path& p) { return "\"" + p.string() + "\""; }

bool SamePath(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  return fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec);
}

// summary.yaml's `certificates:` block, from the solves of rpgo's solver: certified
// (SolveSummary::certificate); "" when no solve carries one.
std::string CertificatesYaml(const RunResult& result) {
  long solves = 0, certified = 0;
  double max_relative_bound = 0;
  const SolveSummary* last = nullptr;
  for (const StepOutput& s : result.steps)
    for (const SolveSummary& ss : s.solves) {
      if (!ss.certificate) continue;
      ++solves;
      certified += ss.certificate->certified;
      max_relative_bound = std::max(max_relative_bound, ss.certificate->suboptimality_bound /
                                                            std::max(ss.final_cost, std::numeric_limits<double>::min()));
      last = &ss;
    }
  if (!last) return "";
  const SolveSummary::Certificate& c = *last->certificate;
  std::ostringstream y;
  y << "certificates:  # solver: certified (SE-Sync's objective F; docs/estimators.md)\n"
    << "  solves: " << solves << "\n"
    << "  certified: " << certified << "  # solves whose global optimality was verified\n"
    << "  max_relative_suboptimality_bound: " << (std::isfinite(max_relative_bound) ? FormatDouble(max_relative_bound) : ".inf")
    << "  # (F − F*) / F ≤ this; .inf: a solve uncertified\n"
    << "  last_objective: " << FormatDouble(last->final_cost) << "  # F of the last step's estimate\n"
    << "  last_lower_bound: " << FormatDouble(c.certified ? c.lower_bound : 0.0) << "  # F* ≥ this (certified)\n"
    << "  last_certified: " << (c.certified ? "true" : "false") << "\n"
    << "  last_rank: " << c.rank << "  # the staircase's last rank\n";
  return y.str();
}

}  // namespace

std::string ListEstimators() {
  std::string s;
  for (const EstimatorEntry& e : Estimators()) {
    s += std::string(e.name) + ": " + std::string(e.description) + "\n";
    s += "  traits: " + DescribeTraits(e.traits) + "\n";
    s += std::string("  run by default: ") + (e.run_by_default ? "yes" : "no") + "\n";
    std::istringstream opts(MakeEstimator(std::string(e.name), std::nullopt).options_yaml);
    std::string line;
    std::getline(opts, line);  // "NAME:"
    s += "  options:" + (line.ends_with("{}") ? std::string(" {}") : std::string()) + "\n";
    while (std::getline(opts, line)) s += "  " + line + "\n";
  }
  return s;
}

fs::path BesidePath(const fs::path& out, const std::string& suffix) {
  fs::path p = out;
  if (p.extension() == ".csv") p.replace_extension();
  p += "." + suffix;
  return p;
}

EstimateReport RunEstimate(const EstimateRequest& request, const CommandIo& io) {
  ConfiguredEstimator configured = MakeEstimator(request.estimator, request.config);
  MeasurementSet set = ReadMeasurementSet(request.meas_dir);
  if (request.landmarks && set.landmarks.empty())
    throw InputError(request.meas_dir / "landmarks.csv", 0, "missing: --landmarks needs the landmark map (docs/formats.md §2)");
  if (!request.landmarks) set.landmark_rows.clear();
  EstimateReport report;
  report.robots = static_cast<int>(set.initial.size());
  report.steps = set.LastStep() + 1;

  auto progress = MakeProgress(io, request.estimator, report.steps);
  const auto t0 = std::chrono::steady_clock::now();
  const RunResult result = RunEstimator(*configured.estimator, set, [&](int k, int) {
    progress->Update(k + 1);
  });
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  progress->Finish();

  WritePoseTable(request.out, result.estimates, result.covariances);
  if (HasRejectionRecord(result, set)) WriteFileAtomic(BesidePath(request.out, "rejected.csv"), RejectionCsv(result, set));
  if (result.smoothed) WritePoseTable(BesidePath(request.out, "smoothed.csv"), *result.smoothed);

  // Solve and channel totals; per-step channel counts go to .comm.csv.
  long solves = 0, iterations = 0, linear_iterations = 0, messages = 0, numbers = 0, gated = 0, operations = 0;
  bool any_operations = false;
  double max_gradient = 0, max_numbers_per_message = 0;
  std::map<std::string_view, long> terminations;
  bool any_comm = false;
  for (const StepOutput& s : result.steps) {
    solves += static_cast<long>(s.solves.size());
    gated += s.landmarks_gated;
    for (const SolveSummary& ss : s.solves) {
      iterations += ss.iterations;
      linear_iterations += ss.linear_iterations;
      ++terminations[ToString(ss.termination)];
      max_gradient = std::max(max_gradient, ss.final_gradient_norm);
    }
    for (const auto& [robot, c] : s.sent) {
      messages += c.messages;
      numbers += c.numbers;
      if (c.messages > 0) {
        max_numbers_per_message = std::max(max_numbers_per_message,
                                           static_cast<double>(c.numbers) / static_cast<double>(c.messages));
      }
    }
    any_comm = any_comm || !s.sent.empty();
    for (const auto& [robot, ops] : s.operations) operations += ops;
    any_operations = any_operations || !s.operations.empty();
  }
  if (any_comm) {
    report.comm = BesidePath(request.out, "comm.csv");
    std::string text = "k,robot,messages,numbers,operations\n";
    CsvLineWriter w(&text);
    for (std::size_t k = 0; k < result.steps.size(); ++k) {
      const StepOutput& s = result.steps[k];
      for (const auto& [robot, c] : s.sent) {
        w.Int(static_cast<long>(k)).Int(robot).Int(c.messages).Int(c.numbers);
        const auto ops = s.operations.find(robot);
        if (ops != s.operations.end()) {
          w.Int(ops->second);
        } else if (any_operations) {
          w.Int(0);  // counted, and this robot computed nothing this step
        } else {
          w.Empty();  // not counted by this estimator
        }
        w.End();
      }
    }
    WriteFileAtomic(*report.comm, text);
  }

  std::ostringstream y;
  y << "# mrloc estimate: the values in effect and a summary of the run\n"
    << "estimator: " << request.estimator << "\n"
    << "input: " << Quoted(request.meas_dir) << "\n"
    << "output: " << Quoted(request.out) << "\n"
    << "options:\n";
  std::istringstream opts(configured.options_yaml);
  for (std::string line; std::getline(opts, line);) y << "  " << line << "\n";
  y << "robots: " << report.robots << "\n"
    << "steps: " << report.steps << "\n"
    << "inter_robot_rows: " << set.inter_robot.size() << "\n"
    << "landmarks: " << (request.landmarks ? "true" : "false") << "\n"
    << "landmark_rows: " << set.landmark_rows.size() << "\n"
    << "landmark_rows_gated: " << gated << "\n"
    << "rows_rejected:  # as outliers, when they arrived, by file and type (OUT.rejected.csv)\n"
    << RejectedCountsYaml(result, "  ")
    << "wall_time_s: " << FormatDouble(report.seconds) << "\n"
    << "solves: " << solves << "\n"
    << "iterations: " << iterations << "\n"
    << "linear_iterations: " << linear_iterations << "  # inner iterations, where counted (dmap: DCG)\n"
    << "max_final_gradient_norm: " << FormatDouble(max_gradient) << "\n"
    << "terminations:";
  if (terminations.empty()) y << " {}";
  for (const auto& [name, count] : terminations) y << "\n  " << name << ": " << count;
  y << "\n";
  y << CertificatesYaml(result);
  if (any_comm) {
    y << "channel:  # per robot per step in " << report.comm->filename().string() << "\n"
      << "  messages: " << messages << "\n"
      << "  numbers: " << numbers << "\n"
      << "  max_numbers_per_message: " << FormatDouble(max_numbers_per_message)
      << "  # drpgo: one message per neighbour per step; Sec. 4.1 bounds it by 15\n";
    if (any_operations) y << "  operations: " << operations << "  # arithmetic operations, all robots (team.h)\n";
  }
  report.summary = BesidePath(request.out, "summary.yaml");
  WriteFileAtomic(report.summary, y.str());
  return report;
}

ProjectReport RunProject(const ProjectRequest& request) {
  const auto type = ParseMeasurementType(request.to);
  if (!type || *type == MeasurementType::kPose) {
    throw UsageError("--to must be one of orientation, position, bearing, distance; got '" +
                     request.to + "'");
  }
  if (SamePath(request.meas_dir, request.out)) {
    throw UsageError("--out must differ from the input directory");
  }
  const MeasurementSet set = ReadMeasurementSet(request.meas_dir);
  const MeasurementSet projected = ProjectMeasurementSet(set, *type);
  ProjectReport report;
  for (const auto& row : set.inter_robot) {
    (TypeOf(row.z) == MeasurementType::kPose ? report.projected : report.kept)++;
  }
  fs::create_directories(request.out);
  // The other files are copied byte for byte (docs/formats.md §2).
  for (const char* name : {"initial.csv", "inter_time.csv", "truth.csv", "meta.yaml", "landmarks.csv", "inter_landmark.csv"}) {
    const fs::path src = request.meas_dir / name;
    std::error_code ec;
    if (fs::exists(src, ec)) WriteFileAtomic(request.out / name, ReadFileToString(src));
  }
  WriteFileAtomic(request.out / "inter_robot.csv", FormatInterRobot(projected.inter_robot));
  if (projected.outliers) {  // on the lines the rows now have
    std::map<long, long> line_of;
    for (std::size_t n = 0; n < projected.inter_robot.size(); ++n)
      line_of[projected.inter_robot[n].source_line] = static_cast<long>(n) + 2;
    std::vector<OutlierRow> outliers = *projected.outliers;
    for (OutlierRow& o : outliers) o.line = line_of.at(o.line);
    WriteFileAtomic(request.out / "outliers.csv", FormatOutliers(outliers));
  }
  return report;
}

// One line of alignment.csv: the transform x ↦ s·R·x + t fitted for a trial (robot "all" for
// the team).
void AlignmentLine(long trial, Alignment method, const FittedAlignment& a, std::string* csv) {
  CsvLineWriter w(csv);
  w.Int(trial);
  a.robot == 0 ? w.Str("all") : w.Int(a.robot);
  w.Str(kAlignmentNames[static_cast<int>(method)]).Int(a.poses).Double(a.S.s);
  w.Double(a.S.t.x()).Double(a.S.t.y()).Double(a.S.t.z());
  const Eigen::Quaterniond q = SO3::FromMatrix(a.S.R).ToQuaternion();
  w.Double(q.w()).Double(q.x()).Double(q.y()).Double(q.z()).End();
}

EvaluateReport RunEvaluate(const EvaluateRequest& request, const CommandIo& io) {
  if (request.estimates.empty()) throw UsageError("--estimates needs at least one file");
  if (request.truth.size() != 1 && request.truth.size() != request.estimates.size()) {
    throw UsageError("give one --truth for all estimates files, or one per estimates file (" +
                     std::to_string(request.estimates.size()) + "), not " +
                     std::to_string(request.truth.size()));
  }
  fs::create_directories(request.out);
  EvaluateReport report;
  ErrorStatistics stats;
  NeesStatistics nees;  // of the estimates that carry covariances
  AtomicOutputFile errors_file(request.out / "errors.csv");
  std::ostream& errors = errors_file.stream();
  errors << "trial,k,robot,ex,ey,ez,e_pos,e_rot\n";
  std::string line;
  std::optional<PoseTable> shared_truth;
  if (request.truth.size() == 1) shared_truth = ReadPoseTable(request.truth[0]);
  int last_step = 0;
  std::ostringstream trials_yaml;
  std::string alignment_csv = "trial,robot,method,poses,s,tx,ty,tz,qw,qx,qy,qz\n";
  std::string ate_csv = "trial,robot,n,ate_rmse,ate_mean,ate_max,rot_rmse\n";
  std::string rpe_csv = "trial,robot,delta,n,trans_rmse,trans_mean,rot_rmse,rot_mean\n";
  auto progress = MakeProgress(io, "evaluate", static_cast<long>(request.estimates.size()));
  for (std::size_t t = 0; t < request.estimates.size(); ++t) {
    const PoseTable truth_t = shared_truth ? PoseTable() : ReadPoseTable(request.truth[t]);
    const PoseTable& truth = shared_truth ? *shared_truth : truth_t;
    CovarianceTable cov;
    const PoseTable raw = ReadPoseTable(request.estimates[t], &cov);
    nees.AddTrial(truth, raw, cov);  // unaligned: the covariances are of the estimates in frame 0
    PoseTable estimates;
    for (const FittedAlignment& a : Align(truth, raw, request.align, &estimates))
      AlignmentLine(static_cast<long>(t + 1), request.align.method, a, &alignment_csv);
    for (const RpeRow& a : Rpe(truth, estimates, request.rpe_deltas)) {
      CsvLineWriter w(&rpe_csv);
      w.Int(static_cast<long>(t + 1)).Int(a.robot).Double(a.delta).Int(a.n);
      w.Double(a.trans_rmse).Double(a.trans_mean).Double(a.rot_rmse).Double(a.rot_mean).End();
    }
    MatchCounts counts;
    const std::vector<PoseError> trial = ComputeErrors(truth, estimates, &counts);
    for (const AteRow& a : Ate(trial)) {  // of the errors.csv rows, computed once
      CsvLineWriter w(&ate_csv);
      w.Int(static_cast<long>(t + 1));
      a.robot == 0 ? w.Str("all") : w.Int(a.robot);
      w.Int(a.n).Double(a.rmse).Double(a.mean).Double(a.max).Double(a.rot_rmse).End();
    }
    if (counts.estimates_without_truth > 0) {
      Log(io) << "warning: " << request.estimates[t].string() << ": "
              << counts.estimates_without_truth << " estimate rows have no truth row; not scored\n";
    }
    if (counts.matched == 0) {
      throw InputError(request.estimates[t], 0, "no row matches the truth at any (k, robot)");
    }
    report.unmatched_estimates += counts.estimates_without_truth;
    report.unmatched_truth += counts.truth_without_estimate;
    stats.Add(trial);
    for (const PoseError& e : trial) {
      line.clear();
      CsvLineWriter w(&line);
      w.Int(static_cast<long>(t + 1)).Int(e.id.k).Int(e.id.robot);
      w.Double(e.e_t.x()).Double(e.e_t.y()).Double(e.e_t.z()).Double(e.e_t.norm()).Double(e.e_rot);
      w.End();
      errors << line;
      last_step = std::max(last_step, e.id.k);
    }
    trials_yaml << "  - {trial: " << t + 1 << ", estimates: "
                << Quoted(request.estimates[t]) << ", truth: "
                << Quoted(request.truth[shared_truth ? 0 : t]) << ", matched: " << counts.matched
                << ", estimates_without_truth: " << counts.estimates_without_truth
                << ", truth_without_estimate: " << counts.truth_without_estimate << "}\n";
    progress->Update(static_cast<long>(t + 1));
  }
  progress->Finish();
  errors_file.Commit();
  report.trials = static_cast<int>(request.estimates.size());
  WriteFileAtomic(request.out / "alignment.csv", alignment_csv);
  WriteFileAtomic(request.out / "ate.csv", ate_csv);
  WriteFileAtomic(request.out / "rpe.csv", rpe_csv);

  const auto rows = stats.Rows();
  std::string summary = "k,robot,n,bias,std,rms,mean_x,mean_y,mean_z,rot_mean,rot_rms\n";
  CsvLineWriter w(&summary);
  for (const auto& r : rows) {
    w.Int(r.id.k).Int(r.id.robot).Int(r.n).Double(r.bias);
    std::isfinite(r.std) ? w.Double(r.std) : w.Empty();
    w.Double(r.rms).Double(r.mean.x()).Double(r.mean.y()).Double(r.mean.z());
    w.Double(r.rot_mean).Double(r.rot_rms).End();
  }
  WriteFileAtomic(request.out / "summary.csv", summary);
  if (!nees.empty()) WriteFileAtomic(request.out / "nees.csv", NeesCsv(nees.AllRows()));

  const std::vector<int> steps = request.steps.empty() ? DefaultTableSteps(last_step) : request.steps;
  report.markdown = "Position error of `" + request.label + "` over " +
                    std::to_string(report.trials) + " trial(s): bias ‖E[e]‖, std √tr Cov(e), RMS " +
                    "(Knuth & Barooah 2013, Sec. 6).\n\n" +
                    MarkdownSummaryTable(rows, steps, request.label);
  WriteFileAtomic(request.out / "summary.md", report.markdown);

  std::ostringstream y;
  y << "# mrloc evaluate: the values in effect\n"
    << "label: " << request.label << "\n"
    << "table_steps: [";
  for (std::size_t i = 0; i < steps.size(); ++i) y << (i ? ", " : "") << steps[i];
  y << "]\n"
    << "errors: {position: t_hat - t (m, world frame), orientation: d(R_hat, R) (rad)}\n"
    << "std: sample covariance, n - 1 denominator; empty when n < 2\n"
    << "align: " << kAlignmentNames[static_cast<int>(request.align.method)]
    << "  # none (the papers), first, se3, sim3 (Umeyama 1991); alignment.csv\n"
    << "align_scope: " << kAlignScopeNames[static_cast<int>(request.align.scope)]
    << "  # team: one transform for every robot; robot: one each\n"
    << "align_steps: " << request.align.steps << "  # fitted on k < align_steps; 0: every step\n"
    << "rpe_deltas: [";
  for (std::size_t i = 0; i < request.rpe_deltas.size(); ++i) y << (i ? ", " : "") << FormatDouble(request.rpe_deltas[i]);
  y << "]  # m of true path between the poses of a pair (rpe.csv)\n"
    << "trials:\n"
    << trials_yaml.str();
  WriteFileAtomic(request.out / "evaluate.yaml", y.str());
  return report;
}

// OUT/simulate.yaml: the request and the options in effect.
void WriteSimulateYaml(const SimulateRequest& request, const std::string& options_yaml) {
  fs::create_directories(request.out);
  std::ostringstream y;
  y << "# mrloc simulate: the values in effect\n"
    << "config: " << Quoted(request.config) << "\n"
    << "trials: " << request.trials << "\n"
    << "seed: " << request.seed << "  # trial t uses TrialSeed(seed, t) (datasets/sim/seed.h)\n"
    << options_yaml;
  WriteFileAtomic(request.out / "simulate.yaml", y.str());
}

CrlbReport RunCrlb(const CrlbRequest& request, const CommandIo& io) {
  if (!(request.known_prior_sigma > 0)) throw UsageError("crlb: --known-prior-sigma must be > 0");
  const MeasurementSet set = ReadMeasurementSet(request.meas_dir);
  auto progress = MakeProgress(io, "crlb", set.LastStep() + 1);
  CrlbOptions o;
  o.smoothed = request.smoothed;
  o.known_prior_sigma = request.known_prior_sigma;
  const std::vector<CrlbRow> rows = Crlb(set, o, [&](int k, int) { progress->Update(k + 1); });
  progress->Finish();
  std::string csv = "k,robot,position,orientation";
  for (const auto& c : CovarianceColumns()) csv += "," + c;
  csv += "\n";
  CrlbReport report;
  for (const CrlbRow& r : rows) {
    CsvLineWriter w(&csv);
    w.Int(r.id.k).Int(r.id.robot).Double(r.position).Double(r.orientation);
    AppendCovarianceCells(w, r.covariance);
    w.End();
    if (r.id.robot == set.initial.begin()->first) report.final_position = r.position;
  }
  report.rows = static_cast<long>(rows.size());
  WriteFileAtomic(request.out, csv);
  return report;
}

int WorkerThreads(int requested) {
  return requested > 0 ? requested : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

SimulateReport RunSimulate(const SimulateRequest& request, const CommandIo& io) {
  if (request.trials < 1) throw UsageError("--trials must be >= 1");
  if (request.only_trial && *request.only_trial < 0) throw UsageError("--trial must be >= 0");
  RemoveStaleTemporaries(request.out);  // of a simulate that was killed
  if (ConfigHasSection(request.config, "recorded_run")) {
    // Full recorded runs with images (docs/run-format.md): OUT/trial_NNNN/run.yaml, ...
    const RecordedRunOptions options = LoadRecordedRunOptions(request.config);
    WriteSimulateYaml(request, RecordedRunOptionsYaml(options));
    SimulateReport report;
    const int first = request.only_trial.value_or(0);
    const int end = request.only_trial ? first + 1 : request.trials;
    auto progress = MakeProgress(io, "simulate runs", end - first);
    for (int t = first; t < end; ++t) {
      // Written beside and renamed into place, so an interrupted trial leaves no half run.
      const fs::path final_dir = request.out / TrialName(t);
      Temporary tmp(final_dir);
      std::error_code ec;
      fs::remove_all(tmp.path(), ec);
      SimulateRecordedRun(options, TrialSeed(request.seed, static_cast<std::uint64_t>(t)), tmp.path());
      tmp.Commit();
      progress->Update(t - first + 1);
    }
    progress->Finish();
    report.trials = end - first;
    report.recorded_runs = true;
    return report;
  }
  const SimOptions options = LoadSimulateOptions(request.config);
  WriteSimulateYaml(request, SimulateOptionsYaml(options));
  SimulateReport report;
  auto progress = MakeProgress(io, "simulate", request.only_trial ? 1 : request.trials);
  const int first = request.only_trial.value_or(0);
  const int end = request.only_trial ? first + 1 : request.trials;
  for (int t = first; t < end; ++t) {
    const MeasurementSet set = SimulateTrial(options, request.seed, t);
    report.inter_robot_rows += static_cast<long>(set.inter_robot.size());
    WriteMeasurementSetAtomic(request.out / TrialName(t), set);  // whole trial or none
    progress->Update(t - first + 1);
  }
  progress->Finish();
  report.trials = end - first;
  return report;
}

}  // namespace mrloc
