// The `mrloc` binary: parses options into request structs (commands.h) and calls the library.
// This is the only file that includes CLI11, and the only place that turns errors into an exit
// code: 0 success, 2 bad usage or bad input (one line on stderr saying what and where), 1 other.
#include <CLI/CLI.hpp>

#include <iostream>

#include "estimate/common/error.h"
#include "pipeline/batch.h"
#include "pipeline/commands.h"
#include "pipeline/config.h"
#include "pipeline/progress.h"
#include "pipeline/reproduce.h"

namespace {

using namespace mrloc;

std::string EstimatorList() {
  std::string s;
  for (const auto& e : KnownEstimators()) s += "\n  " + e.name + ": " + e.description;
  return s;
}

int Main(int argc, char** argv) {
  CLI::App app{
      "mrloc: offline multi-robot collaborative localization.\n"
      "Measurement sets, estimates and truth are CSV files described in docs/formats.md.",
      "mrloc"};
  app.set_version_flag("--version", "mrloc 0.1.0");
  app.require_subcommand(1);
  app.fallthrough();  // -q works before or after the subcommand
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "no progress output");
  CommandIo io{&std::cerr, StderrIsTerminal()};

  EstimateRequest est;
  std::string est_config;
  auto* c_est = app.add_subcommand(
      "estimate", "Run one estimator on a measurement set; writes the causal estimates (k,robot,"
                  "pose), and beside them OUT.summary.yaml with the options in effect.");
  c_est->add_option("MEAS_DIR", est.meas_dir, "measurement set directory")->required();
  c_est->add_option("--estimator", est.estimator, "estimator name:" + EstimatorList())->required();
  c_est->add_option("--out", est.out, "estimates CSV to write")->required();
  c_est->add_option("--config", est_config, "YAML file; section NAME overrides the options");

  ProjectRequest proj;
  auto* c_proj = app.add_subcommand(
      "project", "Replace every inter-robot pose row by its orientation, position, bearing or "
                 "distance part; the other files are copied.");
  c_proj->add_option("MEAS_DIR", proj.meas_dir, "measurement set directory")->required();
  c_proj->add_option("--to", proj.to, "orientation | position | bearing | distance")->required();
  c_proj->add_option("--out", proj.out, "measurement set directory to write")->required();

  EvaluateRequest eval;
  auto* c_eval = app.add_subcommand(
      "evaluate",
      "Score estimates against truth: per-step errors (errors.csv), per-step bias, std and RMS "
      "across trials for every robot (summary.csv, summary.md). Each estimates file is a trial.");
  c_eval->add_option("--truth", eval.truth,
                     "truth CSV: one for all trials, or one per estimates file")->required();
  c_eval->add_option("--estimates", eval.estimates, "estimates CSV, one per trial")->required();
  c_eval->add_option("--out", eval.out, "output directory")->required();
  c_eval->add_option("--steps", eval.steps, "steps for summary.md (default 0, K/4, K/2, 3K/4, K)")
      ->delimiter(',');
  c_eval->add_option("--label", eval.label, "estimator name shown in the tables");

  SimulateRequest sim;
  auto* c_sim = app.add_subcommand(
      "simulate", "Write synthetic measurement sets (with truth.csv and meta.yaml), one per trial, "
                  "as OUT/trial_NNNN.");
  c_sim->add_option("--config", sim.config, "YAML file with a 'simulate' section")->required();
  c_sim->add_option("--trials", sim.trials, "number of trials")->check(CLI::PositiveNumber);
  c_sim->add_option("--out", sim.out, "output directory")->required();
  c_sim->add_option("--seed", sim.seed, "master seed; trial t uses a seed derived from it");
  int sim_trial = -1;
  c_sim->add_option("--trial", sim_trial, "write only trial T, exactly as a full run writes it")
      ->check(CLI::NonNegativeNumber);

  BatchRequest batch;
  std::string batch_config;
  auto* c_batch = app.add_subcommand(
      "batch", "Run estimators on many trials (in parallel, resumable), then aggregate per-step "
               "bias, std and RMS across trials with 95% bootstrap intervals (summary.csv, summary.md).");
  c_batch->add_option("TRIAL_DIR", batch.trials, "measurement sets, each with truth.csv")->required();
  c_batch->add_option("--out", batch.out, "output directory")->required();
  c_batch->add_option("--estimators", batch.estimators, "estimators to run (default dr,drpgo)")->delimiter(',');
  c_batch->add_option("--variants", batch.variants,
                      "as-is (default), or pose/orientation/position/bearing/distance projections")
      ->delimiter(',');
  c_batch->add_option("--config", batch_config, "YAML file with estimator sections");
  c_batch->add_option("--jobs", batch.jobs, "worker threads (default: every core)")->check(CLI::NonNegativeNumber);
  c_batch->add_option("--bootstrap", batch.bootstrap, "bootstrap replicates (default 200; 0: no intervals)")
      ->check(CLI::NonNegativeNumber);
  c_batch->add_option("--seed", batch.seed, "seed of the bootstrap weights");
  c_batch->add_option("--steps", batch.table_steps, "steps of summary.md")->delimiter(',');
  c_batch->add_option("--robot", batch.table_robot, "robot of summary.md (default 1)");

  ReproduceRequest repro;
  int repro_trials = 0;
  auto* c_repro = app.add_subcommand(
      "reproduce", "Run a Monte Carlo study end to end (simulate, batch, tables, plots), e.g. "
                   "knuth2013-fig4, -fig5, -fig6, -fig11, or a study config file.");
  c_repro->add_option("NAME", repro.name, "study name or config file")->required();
  c_repro->add_option("--out", repro.out, "output directory (default out/NAME)");
  c_repro->add_option("--trials", repro_trials, "override the study's number of trials")->check(CLI::PositiveNumber);
  c_repro->add_option("--jobs", repro.jobs, "worker threads (default: every core)")->check(CLI::NonNegativeNumber);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  if (quiet) io.log = nullptr;
  static std::ostream null_stream(nullptr);
  std::ostream& info = quiet ? null_stream : std::cerr;

  if (c_est->parsed()) {
    if (!est_config.empty()) est.config = est_config;
    const EstimateReport r = RunEstimate(est, io);
    info << "mrloc estimate: " << est.estimator << " on " << r.robots << " robots x "
              << r.steps << " steps in " << r.seconds << " s -> " << est.out.string() << "\n";
  } else if (c_proj->parsed()) {
    const ProjectReport r = RunProject(proj);
    info << "mrloc project: " << r.projected << " pose rows -> " << proj.to << ", "
              << r.kept << " other rows kept -> " << proj.out.string() << "\n";
  } else if (c_eval->parsed()) {
    const EvaluateReport r = RunEvaluate(eval, io);
    std::cout << r.markdown;
  } else if (c_batch->parsed()) {
    if (!batch_config.empty()) batch.config = batch_config;
    const BatchReport r = RunBatch(batch, io);
    std::cout << r.markdown;
    info << "mrloc batch: " << r.trials << " trials, " << r.runs << " runs done, " << r.skipped
         << " already done, " << r.failures.size() << " failed -> " << batch.out.string() << "\n";
    if (!r.failures.empty()) return 1;
  } else if (c_repro->parsed()) {
    if (repro_trials > 0) repro.trials = repro_trials;
    const ReproduceReport r = RunReproduce(repro, io);
    std::cout << r.markdown;
    info << "mrloc reproduce: " << r.config.string() << " -> " << r.out.string() << "\n";
  } else if (c_sim->parsed()) {
    if (sim_trial >= 0) sim.only_trial = sim_trial;
    const SimulateReport r = RunSimulate(sim, io);
    info << "mrloc simulate: " << r.trials << " trial(s), " << r.inter_robot_rows
              << " inter-robot rows -> " << sim.out.string() << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Main(argc, argv);
  } catch (const mrloc::UserError& e) {  // bad input or usage
    std::cerr << "mrloc: error: " << e.what() << "\n";
    return 2;
  } catch (const mrloc::InternalError& e) {
    std::cerr << "mrloc: internal error (please report): " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "mrloc: error: " << e.what() << "\n";
    return 1;
  }
}
