// The `mrloc` binary: parses options into request structs (commands.h) and calls the library.
// This is the only file that includes CLI11, and the only place that turns errors into an exit
// code: 0 success, 2 bad usage or bad input (one line on stderr saying what and where), 1 other.
#include <CLI/CLI.hpp>

#include <iostream>
#include <sstream>

#include "estimate/common/error.h"
#include "pipeline/batch.h"
#include "pipeline/commands.h"
#include "pipeline/config.h"
#include "pipeline/image_stages.h"
#include "pipeline/process.h"
#include "datasets/adapters/mrclam.h"
#include "pipeline/progress.h"
#include "pipeline/reproduce.h"
#include "estimate/registry.h"

namespace {

using namespace mrloc;

std::string EstimatorList() {
  std::string s;
  for (const auto& e : Estimators()) s += "\n  " + std::string(e.name) + ": " + std::string(e.description);
  return s;
}

std::string DefaultList() {
  std::string s;
  for (const auto& n : DefaultEstimators()) s += (s.empty() ? "" : ",") + n;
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
  bool est_list = false;
  c_est->add_flag("--list", est_list, "print every estimator with its description, traits and options, and exit");
  c_est->add_option("MEAS_DIR", est.meas_dir, "measurement set directory (required)");
  c_est->add_option("--estimator", est.estimator, "estimator name (required):" + EstimatorList());
  c_est->add_option("--out", est.out, "estimates CSV to write (required)");
  c_est->add_option("--config", est_config, "YAML file; section NAME overrides the options");
  c_est->add_flag("--landmarks", est.landmarks,
                  "use the set's landmark sightings (landmarks.csv, inter_landmark.csv) as edges to "
                  "grounded nodes of known position (dr, drpgo, rpgo)");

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
  c_batch->add_option("TRIAL_DIR", batch.trials, "measurement sets with truth.csv, or recorded run directories (run.yaml)")->required();
  c_batch->add_option("--out", batch.out, "output directory")->required();
  c_batch->add_option("--estimators", batch.estimators, "estimators to run (default " + DefaultList() + ")")->delimiter(',');
  c_batch->add_option("--variants", batch.variants,
                      "as-is (default for measurement sets), or pose/orientation/position/bearing/distance "
                      "(default for recorded runs: all five); +landmarks adds the landmark sightings "
                      "(e.g. position+landmarks), and landmarks alone uses no inter-robot rows")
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

  DetectRequest det;
  std::string det_overhead;
  double det_dt = 0;
  auto* c_det = app.add_subcommand(
      "detect", "Detect AprilTags in an image list and write target poses: onboard (--observer I: "
                "relative poses T_BiBj, inter_robot.csv) or overhead (--overhead: truth.csv). "
                "Bad frames are warned about and counted, never fatal (docs/detection.md).");
  c_det->add_option("IMAGES_CSV", det.images_csv, "image list with header t,file")->required();
  c_det->add_option("--camera", det.camera, "camera YAML (OpenCV or ROS camera_info)")->required();
  c_det->add_option("--targets", det.targets, "target map YAML (tags, T_body_cam, T_body_target)")->required();
  c_det->add_option("--observer", det.observer, "robot carrying the camera (onboard mode)")->check(CLI::PositiveNumber);
  c_det->add_option("--overhead", det_overhead, "overhead camera pose YAML (overhead mode)");
  c_det->add_option("--out", det.out, "output directory")->required();
  c_det->add_option("--jobs", det.jobs, "worker threads (default: every core)")->check(CLI::NonNegativeNumber);
  c_det->add_option("--dt", det_dt, "polling period: k = round((t - t0)/dt) (default: k = frame index)")
      ->check(CLI::PositiveNumber);
  c_det->add_option("--t0", det.t0, "time of step 0 (default 0)");
  c_det->add_option("--tolerance", det.tolerance, "max |t - t0 - k dt| in s (default dt/4)");
  c_det->add_option("--family", det.detector.family, "tag family (default tag36h11)");
  c_det->add_option("--decimate", det.detector.decimate, "apriltag quad_decimate (default 1)");
  c_det->add_option("--detector-threads", det.detector.threads, "apriltag threads per image (default 1)");
  c_det->add_option("--refine-edges", det.detector.refine_edges, "apriltag refine_edges (default true)");
  c_det->add_option("--corner-refine", det.refine.enabled, "mrloc's sub-pixel edge refinement (default true)");
  c_det->add_option("--body-z", det.overhead_options.body_z, "overhead: height of the body frames (default 0)");
  c_det->add_option("--max-rms", det.pose.max_rms_px, "reject fits with a larger RMS, px (default 2)");

  auto* c_cal = app.add_subcommand("calibrate", "Camera calibration: intrinsics from chessboard views, "
                                                "or the overhead camera's pose from floor tags.");
  c_cal->require_subcommand(1);
  CalibrateIntrinsicsRequest cal_in;
  std::string board = "chessboard:9x6:0.025";
  auto* c_cal_in = c_cal->add_subcommand("intrinsics", "Intrinsics and distortion from chessboard views (OpenCV).");
  c_cal_in->add_option("IMAGES", cal_in.images, "chessboard views (PNG, JPEG, ...)")->required();
  c_cal_in->add_option("--board", board, "chessboard:COLSxROWS:SQUARE, inner corners and metres (default chessboard:9x6:0.025)");
  c_cal_in->add_option("--out", cal_in.out, "camera YAML to write")->required();
  c_cal_in->add_option("--max-view-rms", cal_in.options.max_view_rms_px, "reject views above this RMS, px (default 1)");
  c_cal_in->add_option("--distortion-terms", cal_in.options.distortion_terms, "4, 5 (default) or 8");
  std::string cal_size;
  c_cal_in->add_option("--image-size", cal_size, "WxH of the camera's images (default: the size most views share)");
  CalibrateOverheadRequest cal_ov;
  auto* c_cal_ov = c_cal->add_subcommand("overhead", "The overhead camera's pose from floor tags at known positions "
                                                     "(robot 0 in the target map).");
  c_cal_ov->add_option("IMAGES", cal_ov.images, "overhead views (the camera fixed)")->required();
  c_cal_ov->add_option("--camera", cal_ov.camera, "overhead camera intrinsics YAML")->required();
  c_cal_ov->add_option("--targets", cal_ov.targets, "target map with floor tags under robot 0")->required();
  c_cal_ov->add_option("--out", cal_ov.out, "overhead pose YAML to write")->required();
  c_cal_ov->add_option("--family", cal_ov.detector.family, "tag family (default tag36h11)");

  ProcessRequest proc;
  std::string proc_config;
  auto* c_process = app.add_subcommand(
      "process", "A recorded run directory through every stage: odometry fusion, detection and relative "
                 "poses, ground truth, the measurement set and its projections, dr/drpgo/rpgo, evaluation, "
                 "report.md and paths.png. Cached: a stage reruns only when its inputs changed (docs/run-format.md).");
  c_process->add_option("RUN_DIR", proc.run_dir, "run directory with run.yaml")->required();
  c_process->add_option("--out", proc.out, "output directory")->required();
  c_process->add_option("--estimators", proc.estimators, "estimators (default " + DefaultList() + ")")->delimiter(',');
  c_process->add_option("--variants", proc.variants,
                        "measurement types (default pose,orientation,position,bearing,distance); "
                        "TYPE+landmarks or landmarks to use the landmark sightings")->delimiter(',');
  c_process->add_option("--config", proc_config, "YAML file with estimator sections");
  c_process->add_option("--jobs", proc.jobs, "worker threads (default: every core)")->check(CLI::NonNegativeNumber);
  c_process->add_flag("--force", proc.force, "rerun every stage, ignoring the cache");
  c_process->add_option("--robot", proc.plot_robot, "robot drawn in paths.png (default 1)")->check(CLI::PositiveNumber);

  TablesRequest tables;
  auto* c_tables = app.add_subcommand(
      "tables", "Regenerate a batch directory's tables (summary.csv, .md, .tex) and bias/std plots from its "
                "per-trial results, e.g. for another robot or other steps.");
  c_tables->add_option("DIR", tables.dir, "a mrloc batch output directory")->required();
  c_tables->add_option("--robot", tables.table_robot, "robot of the tables and plots (default 1)")->check(CLI::PositiveNumber);
  c_tables->add_option("--steps", tables.table_steps, "steps of the Markdown/LaTeX tables (default 0, K/4, ..., K)")
      ->delimiter(',');
  c_tables->add_option("--bootstrap", tables.bootstrap, "bootstrap replicates of the 95% intervals (default 200)")
      ->check(CLI::NonNegativeNumber);

  auto* c_import = app.add_subcommand("import", "Convert a public dataset into a run directory (docs/mrclam.md).");
  c_import->require_subcommand(1);
  std::filesystem::path mrclam_dir, mrclam_out;
  MrclamImportOptions mrclam;
  auto* c_mrclam = c_import->add_subcommand(
      "mrclam", "UTIAS MR.CLAM: odometry, Vicon truth, robot range/bearing sightings (→ distance, bearing, "
                "position rows) and landmark sightings; optionally split into windows (trials).");
  c_mrclam->add_option("DATASET_DIR", mrclam_dir, "e.g. MRCLAM_Dataset7")->required();
  c_mrclam->add_option("--out", mrclam_out, "run directory to write")->required();
  c_mrclam->add_option("--dt", mrclam.dt, "polling period, s (default 0.2)")->check(CLI::PositiveNumber);
  c_mrclam->add_option("--window", mrclam.window, "also write windows/w_NNNN of this length, s (trials)")
      ->check(CLI::NonNegativeNumber);
  c_mrclam->add_option("--tolerance", mrclam.tolerance, "step association, s (default dt/2)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  if (quiet) io.log = nullptr;
  static std::ostream null_stream(nullptr);
  std::ostream& info = quiet ? null_stream : std::cerr;

  if (c_est->parsed() && est_list) {
    std::cout << ListEstimators();
  } else if (c_est->parsed()) {
    if (est.meas_dir.empty() || est.estimator.empty() || est.out.empty())
      throw UsageError("estimate: MEAS_DIR, --estimator and --out are required (or --list)");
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
  } else if (c_mrclam->parsed()) {
    const MrclamImportReport r = ImportMrclam(mrclam_dir, mrclam_out, mrclam);
    for (const auto& w : r.warnings) info << "mrloc import mrclam: warning: " << w << "\n";
    info << "mrloc import mrclam: " << r.robots << " robots, " << r.steps << " steps of " << mrclam.dt << " s, "
         << r.robot_sightings << " robot sightings, " << r.landmark_sightings << " landmark sightings, "
         << r.windows << " windows -> " << mrclam_out.string() << "\n";
  } else if (c_tables->parsed()) {
    std::cout << RunTables(tables);
    info << "mrloc tables: " << tables.dir.string() << "/summary.{csv,md,tex}, bias.png, std.png\n";
  } else if (c_process->parsed()) {
    if (!proc_config.empty()) proc.config = proc_config;
    const ProcessReport r = RunProcess(proc, io);
    for (const auto& w : r.warnings) info << "mrloc process: warning: " << w << "\n";
    std::cout << r.markdown;
    info << "mrloc process: " << r.robots << " robots, " << r.steps << " steps, " << r.inter_robot_rows
         << " inter-robot measurements, " << r.warnings.size() << " warning(s) -> " << proc.out.string()
         << "/report.md\n";
  } else if (c_det->parsed()) {
    if (!det_overhead.empty()) det.overhead = det_overhead;
    if (det_dt > 0) det.dt = det_dt;
    const DetectReport r = RunDetect(det, io);
    for (const auto& w : r.warnings) info << "mrloc detect: warning: " << w << "\n";
    info << "mrloc detect: " << r.frames << " frames (" << r.missing << " missing, " << r.unreadable
         << " unreadable, " << r.no_tags << " without tags), " << r.detections << " tags (" << r.unknown_tags
         << " unknown), " << r.poses << " poses (" << r.rejected << " rejected, " << r.ambiguous << " ambiguous, "
         << r.resolved_temporal << " resolved by time, " << r.unassociated << " off-step) -> " << det.out.string() << "\n";
  } else if (c_cal_in->parsed()) {
    cal_in.options.board = BoardSpec::Parse(board);
    if (!cal_size.empty()) {
      char x = 0;
      std::istringstream in(cal_size);
      if (!(in >> cal_in.options.image_width >> x >> cal_in.options.image_height) || x != 'x' || !in.eof())
        throw UsageError("--image-size must be WxH, e.g. 640x480, not '" + cal_size + "'");
    }
    const IntrinsicsResult r = RunCalibrateIntrinsics(cal_in, io);
    const PinholeCamera& c = r.camera;
    std::cout << ViewTable(r.views);
    info << "mrloc calibrate intrinsics: " << r.used_views() << " of " << r.views.size() << " views, RMS "
         << r.rms_px << " px; fx " << c.fx << " fy " << c.fy << " cx " << c.cx << " cy " << c.cy << " -> "
         << cal_in.out.string() << "\n";
  } else if (c_cal_ov->parsed()) {
    const CalibrateOverheadReport r = RunCalibrateOverhead(cal_ov, io);
    info << "mrloc calibrate overhead: " << r.tag_ids.size() << " floor tags in " << r.images_used
         << " image(s), RMS " << r.rms_px << " px; camera at (" << r.T_world_cam.translation().transpose()
         << ") -> " << cal_ov.out.string() << "\n";
  } else if (c_sim->parsed()) {
    if (sim_trial >= 0) sim.only_trial = sim_trial;
    const SimulateReport r = RunSimulate(sim, io);
    if (r.recorded_runs)
      info << "mrloc simulate: " << r.trials << " recorded run(s) -> " << sim.out.string() << "\n";
    else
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
