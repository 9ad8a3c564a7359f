// The `mrloc` binary: parses options into request structs (commands.h) and calls the library.
// This is the only file that includes CLI11, and the only place that turns errors into an exit
// code: 0 success, 2 bad usage or bad input (one line on stderr saying what and where), 1 other,
// 130 interrupted (interrupt.h).
// Over 400 lines: one short function per subcommand, kept in this one file because CLI11's
// header is slow to compile and is included once (docs/architecture.md).
#include <CLI/CLI.hpp>

#include <functional>
#include <iostream>
#include <memory>
#include <sstream>

#include "estimate/common/error.h"
#include "estimate/common/fields.h"
#include "pipeline/batch.h"
#include "pipeline/commands.h"
#include "pipeline/config.h"
#include "pipeline/calibrate_command.h"
#include "pipeline/cluster.h"
#include "pipeline/detect_command.h"
#include "pipeline/exchange_command.h"
#include "pipeline/interrupt.h"
#include "pipeline/noise_command.h"
#include "pipeline/run.h"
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

// The estimators that use landmark sightings (their trait).
std::string LandmarkEstimators() {
  std::string s;
  for (const auto& e : Estimators())
    if (e.traits.uses_landmarks) s += (s.empty() ? "" : ", ") + std::string(e.name);
  return s;
}

// What every command's action gets.
struct Cli {
  CommandIo io;
  std::ostream& info;  // one-line summaries and warnings; nothing with --quiet
};
// A subcommand and what it does once parsed; its options live in the action's state.
struct Command {
  CLI::App* app;
  std::function<int(const Cli&)> run;
};

Command AddEstimate(CLI::App& app) {
  struct State {
    EstimateRequest req;
    bool list = false;
  };
  auto s = std::make_shared<State>();
  auto* c = app.add_subcommand(
      "estimate", "Run one estimator on a measurement set; writes the causal estimates (k,robot,"
                  "pose), and beside them OUT.summary.yaml with the options in effect.");
  c->add_flag("--list", s->list, "print every estimator with its description, traits and options, and exit");
  c->add_option("MEAS_DIR", s->req.meas_dir, "measurement set directory (required)");
  c->add_option("--estimator", s->req.estimator, "estimator name (required):" + EstimatorList());
  c->add_option("--out", s->req.out, "estimates CSV to write (required)");
  c->add_option("--config", s->req.config, "YAML file; section NAME overrides the options");
  c->add_flag("--landmarks", s->req.landmarks,
              "use the set's landmark sightings (landmarks.csv, inter_landmark.csv) as edges to grounded nodes "
              "of known position (" + LandmarkEstimators() + ")");
  return {c, [s](const Cli& cli) {
    if (s->list) {
      std::cout << ListEstimators();
      return 0;
    }
    if (s->req.meas_dir.empty() || s->req.estimator.empty() || s->req.out.empty())
      throw UsageError("estimate: MEAS_DIR, --estimator and --out are required (or --list)");
    const EstimateReport r = RunEstimate(s->req, cli.io);
    cli.info << "mrloc estimate: " << s->req.estimator << " on " << r.robots << " robots x " << r.steps << " steps in "
             << r.seconds << " s -> " << s->req.out.string() << "\n";
    return 0;
  }};
}

Command AddProject(CLI::App& app) {
  struct State {
    ProjectRequest req;
  };
  auto s = std::make_shared<State>();
  auto* c = app.add_subcommand(
      "project", "Replace every inter-robot pose row by its orientation, position, bearing or "
                 "distance part; the other files are copied.");
  c->add_option("MEAS_DIR", s->req.meas_dir, "measurement set directory")->required();
  c->add_option("--to", s->req.to, "orientation | position | bearing | distance")->required();
  c->add_option("--out", s->req.out, "measurement set directory to write")->required();
  return {c, [s](const Cli& cli) {
    const ProjectReport r = RunProject(s->req);
    cli.info << "mrloc project: " << r.projected << " pose rows -> " << s->req.to << ", " << r.kept
             << " other rows kept -> " << s->req.out.string() << "\n";
    return 0;
  }};
}

Command AddEvaluate(CLI::App& app) {
  struct State {
    EvaluateRequest req;
    std::string align = "none", scope = "team";
  };
  auto s = std::make_shared<State>();
  auto* c = app.add_subcommand(
      "evaluate",
      "Score estimates against truth: per-step errors (errors.csv), per-step bias, std and RMS "
      "across trials for every robot (summary.csv, summary.md). Each estimates file is a trial.");
  c->add_option("--truth", s->req.truth,
                     "truth CSV: one for all trials, or one per estimates file")->required();
  c->add_option("--estimates", s->req.estimates, "estimates CSV, one per trial")->required();
  c->add_option("--out", s->req.out, "output directory")->required();
  c->add_option("--steps", s->req.steps, "steps for summary.md (default 0, K/4, K/2, 3K/4, K)")
      ->delimiter(',');
  c->add_option("--label", s->req.label, "estimator name shown in the tables");
  c->add_option("--align", s->align, "none (default, the papers), first, se3 or sim3 (Umeyama), before scoring")
      ->check(CLI::IsMember({"none", "first", "se3", "sim3"}));
  c->add_option("--align-scope", s->scope, "team (one transform for all robots, default) or robot (one each, as evo)")
      ->check(CLI::IsMember({"team", "robot"}));
  c->add_option("--align-steps", s->req.align.steps, "fit the alignment on the steps k < N only (default: all)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--rpe-deltas", s->req.rpe_deltas, "m of true path per RPE pair (default 1,5,10)")
      ->delimiter(',')->check(CLI::PositiveNumber);
  return {c, [s](const Cli& cli) {
    s->req.align.method = ParseEnum<Alignment>(s->align).value();  // CLI::IsMember checked it
    s->req.align.scope = ParseEnum<AlignScope>(s->scope).value();
    std::cout << RunEvaluate(s->req, cli.io).markdown;
    return 0;
  }};
}

Command AddCrlb(CLI::App& app) {
  auto s = std::make_shared<CrlbRequest>();
  auto* c = app.add_subcommand(
      "crlb", "The Cramér–Rao lower bound of a measurement set with covariances, at its true poses: each "
              "robot's position and orientation bound per step (filtering: the measurements up to k).");
  c->add_option("MEAS_DIR", s->meas_dir, "measurement set with truth.csv and covariances")->required();
  c->add_option("--out", s->out, "CSV to write (k,robot,position,orientation,cov_*)")->required();
  c->add_flag("--smoothed", s->smoothed, "the smoothing bound: every measurement, every node");
  c->add_option("--known-prior-sigma", s->known_prior_sigma,
                "m and rad: the prior of an initial pose without a covariance (default 1e-6)");
  return {c, [s](const Cli& cli) {
    const CrlbReport r = RunCrlb(*s, cli.io);
    cli.info << "mrloc crlb: " << r.rows << " rows, first robot's last bound " << r.final_position << " m -> "
             << s->out.string() << "\n";
    return 0;
  }};
}

Command AddSimulate(CLI::App& app) {
  struct State {
    SimulateRequest req;
    int trial = -1;
  };
  auto s = std::make_shared<State>();
  auto* c = app.add_subcommand(
      "simulate", "Write synthetic measurement sets (with truth.csv and meta.yaml), one per trial, "
                  "as OUT/trial_NNNN.");
  c->add_option("--config", s->req.config, "YAML file with a 'simulate' section")->required();
  c->add_option("--trials", s->req.trials, "number of trials")->check(CLI::PositiveNumber);
  c->add_option("--out", s->req.out, "output directory")->required();
  c->add_option("--seed", s->req.seed, "master seed; trial t uses a seed derived from it");
  c->add_option("--trial", s->trial, "write only trial T, exactly as a full run writes it")
      ->check(CLI::NonNegativeNumber);
  return {c, [s](const Cli& cli) {
    if (s->trial >= 0) s->req.only_trial = s->trial;
    const SimulateReport r = RunSimulate(s->req, cli.io);
    if (r.recorded_runs)
      cli.info << "mrloc simulate: " << r.trials << " recorded run(s) -> " << s->req.out.string() << "\n";
    else
      cli.info << "mrloc simulate: " << r.trials << " trial(s), " << r.inter_robot_rows << " inter-robot rows -> "
               << s->req.out.string() << "\n";
    return 0;
  }};
}

Command AddBatch(CLI::App& app) {
  struct State {
    BatchRequest req;
  };
  auto s = std::make_shared<State>();
  auto* c = app.add_subcommand(
      "batch", "Run estimators on many trials (in parallel, resumable), then aggregate per-step "
               "bias, std and RMS across trials with 95% bootstrap intervals (summary.csv, summary.md).");
  c->add_option("TRIAL_DIR", s->req.trials, "measurement sets with truth.csv, or recorded run directories (run.yaml)")->required();
  c->add_option("--out", s->req.out, "output directory")->required();
  c->add_option("--estimators", s->req.estimators, "estimators to run (default " + DefaultList() + ")")->delimiter(',');
  c->add_option("--variants", s->req.variants,
                      "as-is (default for measurement sets), or pose/orientation/position/bearing/distance "
                      "(default for recorded runs: all five); +landmarks adds the landmark sightings "
                      "(e.g. position+landmarks), and landmarks alone uses no inter-robot rows")
      ->delimiter(',');
  c->add_option("--config", s->req.config, "YAML file with estimator sections");
  c->add_option("--jobs", s->req.jobs, "worker threads (default: every core)")->check(CLI::NonNegativeNumber);
  c->add_option("--bootstrap", s->req.bootstrap, "bootstrap replicates (default 200; 0: no intervals)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--seed", s->req.seed, "seed of the bootstrap weights");
  c->add_option("--steps", s->req.table_steps, "steps of summary.md")->delimiter(',');
  c->add_option("--robot", s->req.table_robot, "robot of summary.md (default 1)");
  return {c, [s](const Cli& cli) {
    const BatchReport r = RunBatch(s->req, cli.io);
    std::cout << r.markdown;
    cli.info << "mrloc batch: " << r.trials << " trials, " << r.runs << " runs done, " << r.skipped << " already done, "
             << r.failures.size() << " failed -> " << s->req.out.string() << "\n";
    return r.failures.empty() ? 0 : 1;
  }};
}

Command AddReproduce(CLI::App& app) {
  struct State {
    ReproduceRequest req;
    int trials = 0;
  };
  auto s = std::make_shared<State>();
  auto* c = app.add_subcommand(
      "reproduce", "Run a Monte Carlo study end to end (simulate, batch, tables, plots), e.g. "
                   "knuth2013-fig4, -fig5, -fig6, -fig11, or a study config file.");
  c->add_option("NAME", s->req.name, "study name or config file")->required();
  c->add_option("--out", s->req.out, "output directory (default out/NAME)");
  c->add_option("--trials", s->trials, "override the study's number of trials")->check(CLI::PositiveNumber);
  c->add_option("--jobs", s->req.jobs, "worker threads (default: every core)")->check(CLI::NonNegativeNumber);
  return {c, [s](const Cli& cli) {
    if (s->trials > 0) s->req.trials = s->trials;
    const ReproduceReport r = RunReproduce(s->req, cli.io);
    std::cout << r.markdown;
    cli.info << "mrloc reproduce: " << r.config.string() << " -> " << r.out.string() << "\n";
    return 0;
  }};
}

Command AddDetect(CLI::App& app) {
  struct State {
    DetectRequest req;
    std::string overhead;
    double dt = 0;
  };
  auto s = std::make_shared<State>();
  auto* c = app.add_subcommand(
      "detect", "Detect AprilTags in an image list and write target poses: onboard (--observer I: "
                "relative poses T_BiBj, inter_robot.csv) or overhead (--overhead: truth.csv). "
                "Bad frames are warned about and counted, never fatal (docs/detection.md).");
  c->add_option("IMAGES_CSV", s->req.images_csv, "image list with header t,file")->required();
  c->add_option("--camera", s->req.camera, "camera YAML (OpenCV or ROS camera_info)")->required();
  c->add_option("--targets", s->req.targets, "target map YAML (tags, T_body_cam, T_body_target)")->required();
  c->add_option("--observer", s->req.observer, "robot carrying the camera (onboard mode)")->check(CLI::PositiveNumber);
  c->add_option("--overhead", s->overhead, "overhead camera pose YAML (overhead mode)");
  c->add_option("--out", s->req.out, "output directory")->required();
  c->add_option("--jobs", s->req.jobs, "worker threads (default: every core)")->check(CLI::NonNegativeNumber);
  c->add_option("--dt", s->dt, "polling period: k = round((t - t0)/dt) (default: k = frame index)")
      ->check(CLI::PositiveNumber);
  c->add_option("--t0", s->req.t0, "time of step 0 (default 0)");
  c->add_option("--tolerance", s->req.tolerance, "max |t - t0 - k dt| in s (default dt/4)");
  c->add_option("--family", s->req.detector.family, "tag family (default tag36h11)");
  c->add_option("--decimate", s->req.detector.decimate, "apriltag quad_decimate (default 1)");
  c->add_option("--detector-threads", s->req.detector.threads, "apriltag threads per image (default 1)");
  c->add_option("--refine-edges", s->req.detector.refine_edges, "apriltag refine_edges (default true)");
  c->add_option("--corner-refine", s->req.refine.enabled, "mrloc's sub-pixel edge refinement (default true)");
  c->add_option("--body-z", s->req.overhead_options.body_z, "overhead: height of the body frames (default 0)");
  c->add_option("--max-rms", s->req.pose.max_rms_px, "reject fits with a larger RMS, px (default 2)");
  return {c, [s](const Cli& cli) {
    if (!s->overhead.empty()) s->req.overhead = s->overhead;
    if (s->dt > 0) s->req.dt = s->dt;
    const DetectReport r = RunDetect(s->req, cli.io);
    for (const auto& w : r.warnings) cli.info << "mrloc detect: warning: " << w << "\n";
    cli.info << "mrloc detect: " << r.frames << " frames (" << r.missing << " missing, " << r.unreadable
             << " unreadable, " << r.no_tags << " without tags), " << r.detections << " tags (" << r.unknown_tags
             << " unknown), " << r.poses << " poses (" << r.rejected << " rejected, " << r.ambiguous << " ambiguous, "
             << r.resolved_temporal << " resolved by time, " << r.unassociated << " off-step) -> "
             << s->req.out.string() << "\n";
    return 0;
  }};
}

Command AddCalibrateIntrinsics(CLI::App& app) {
  struct State {
    CalibrateIntrinsicsRequest req;
    std::string board = "chessboard:9x6:0.025";
    std::string size;
  };
  auto s = std::make_shared<State>();
  auto* c = app.add_subcommand("intrinsics", "Intrinsics and distortion from chessboard views (OpenCV).");
  c->add_option("IMAGES", s->req.images, "chessboard views (PNG, JPEG, ...)")->required();
  c->add_option("--board", s->board, "chessboard:COLSxROWS:SQUARE, inner corners and metres (default chessboard:9x6:0.025)");
  c->add_option("--out", s->req.out, "camera YAML to write")->required();
  c->add_option("--max-view-rms", s->req.options.max_view_rms_px, "reject views above this RMS, px (default 1)");
  c->add_option("--distortion-terms", s->req.options.distortion_terms, "4, 5 (default) or 8");
  c->add_option("--image-size", s->size, "WxH of the camera's images (default: the size most views share)");
  return {c, [s](const Cli& cli) {
    s->req.options.board = BoardSpec::Parse(s->board);
    if (!s->size.empty()) {
      char x = 0;
      std::istringstream in(s->size);
      if (!(in >> s->req.options.image_width >> x >> s->req.options.image_height) || x != 'x' || !in.eof())
        throw UsageError("--image-size must be WxH, e.g. 640x480, not '" + s->size + "'");
    }
    const IntrinsicsResult r = RunCalibrateIntrinsics(s->req, cli.io);
    const PinholeCamera& cam = r.camera;
    std::cout << ViewTable(r.views);
    cli.info << "mrloc calibrate intrinsics: " << r.used_views() << " of " << r.views.size() << " views, RMS "
             << r.rms_px << " px; fx " << cam.fx << " fy " << cam.fy << " cx " << cam.cx << " cy " << cam.cy << " -> "
             << s->req.out.string() << "\n";
    return 0;
  }};
}

Command AddCalibrateOverhead(CLI::App& app) {
  struct State {
    CalibrateOverheadRequest req;
  };
  auto s = std::make_shared<State>();
  auto* c = app.add_subcommand("overhead", "The overhead camera's pose from floor tags at known positions "
                                                     "(robot 0 in the target map).");
  c->add_option("IMAGES", s->req.images, "overhead views (the camera fixed)")->required();
  c->add_option("--camera", s->req.camera, "overhead camera intrinsics YAML")->required();
  c->add_option("--targets", s->req.targets, "target map with floor tags under robot 0")->required();
  c->add_option("--out", s->req.out, "overhead pose YAML to write")->required();
  c->add_option("--family", s->req.detector.family, "tag family (default tag36h11)");
  return {c, [s](const Cli& cli) {
    const CalibrateOverheadReport r = RunCalibrateOverhead(s->req, cli.io);
    cli.info << "mrloc calibrate overhead: " << r.tag_ids.size() << " floor tags in " << r.images_used
             << " image(s), RMS " << r.rms_px << " px; camera at (" << r.T_world_cam.translation().transpose()
             << ") -> " << s->req.out.string() << "\n";
    return 0;
  }};
}

Command AddCalibrateNoise(CLI::App& app) {
  auto s = std::make_shared<CalibrateNoiseRequest>();
  auto* c = app.add_subcommand("noise", "Each stream's noise (odometry, robot and landmark ranges and bearings) "
                                        "from a run with ground truth, by robust statistics (docs/mrclam.md).");
  c->add_option("RUN_DIR", s->run_dir, "run directory with run.yaml and a ground-truth file")->required();
  c->add_option("--out", s->out, "noise YAML to write (for mrloc import mrclam --noise)")->required();
  c->add_option("--horizon", s->horizon,
                "s: fit the odometry noise to errors over spans this long (default 0: one step)")
      ->check(CLI::NonNegativeNumber);
  return {c, [s](const Cli& cli) {
    const CalibrateNoiseReport r = RunCalibrateNoise(*s, cli.io);
    std::cout << r.table;
    cli.info << "mrloc calibrate noise: " << r.odometry_steps << " odometry steps, " << r.robot_ranges + r.robot_bearings
             << " robot and " << r.landmark_ranges + r.landmark_bearings << " landmark sightings -> " << s->out.string()
             << "\n";
    return 0;
  }};
}

Command AddProcess(CLI::App& app) {
  struct State {
    ProcessRequest req;
  };
  auto s = std::make_shared<State>();
  auto* c = app.add_subcommand(
      "process", "A recorded run directory through every stage: odometry fusion, detection and relative "
                 "poses, ground truth, the measurement set and its projections, the estimators, evaluation, "
                 "report.md and paths.png. Cached: a stage reruns only when its inputs changed (docs/run-format.md).");
  c->add_option("RUN_DIR", s->req.run_dir, "run directory with run.yaml")->required();
  c->add_option("--out", s->req.out, "output directory")->required();
  c->add_option("--estimators", s->req.estimators, "estimators (default " + DefaultList() + ")")->delimiter(',');
  c->add_option("--variants", s->req.variants,
                        "measurement types (default pose,orientation,position,bearing,distance); "
                        "TYPE+landmarks or landmarks to use the landmark sightings")->delimiter(',');
  c->add_option("--config", s->req.config, "YAML file with estimator sections");
  c->add_option("--jobs", s->req.jobs, "worker threads (default: every core)")->check(CLI::NonNegativeNumber);
  c->add_flag("--force", s->req.force, "rerun every stage, ignoring the cache");
  c->add_option("--robot", s->req.plot_robot, "robot drawn in paths.png (default 1)")->check(CLI::PositiveNumber);
  return {c, [s](const Cli& cli) {
    const ProcessReport r = RunProcess(s->req, cli.io);
    for (const auto& w : r.warnings) cli.info << "mrloc process: warning: " << w << "\n";
    std::cout << r.markdown;
    cli.info << "mrloc process: " << r.robots << " robots, " << r.steps << " steps, " << r.inter_robot_rows
             << " inter-robot measurements, " << r.warnings.size() << " warning(s) -> " << s->req.out.string()
             << "/report.md\n";
    return 0;
  }};
}

Command AddTables(CLI::App& app) {
  struct State {
    TablesRequest req;
  };
  auto s = std::make_shared<State>();
  auto* c = app.add_subcommand(
      "tables", "Regenerate a batch directory's tables (summary.csv, .md, .tex) and bias/std plots from its "
                "per-trial results, e.g. for another robot or other steps.");
  c->add_option("DIR", s->req.dir, "a mrloc batch output directory")->required();
  c->add_option("--robot", s->req.table_robot, "robot of the tables and plots (default 1)")->check(CLI::PositiveNumber);
  c->add_option("--steps", s->req.table_steps, "steps of the Markdown/LaTeX tables (default 0, K/4, ..., K)")
      ->delimiter(',');
  c->add_option("--bootstrap", s->req.bootstrap, "bootstrap replicates of the 95% intervals (default 200)")
      ->check(CLI::NonNegativeNumber);
  return {c, [s](const Cli& cli) {
    std::cout << RunTables(s->req);
    cli.info << "mrloc tables: " << s->req.dir.string() << "/summary.{csv,md,tex}, bias.png, std.png\n";
    return 0;
  }};
}

Command AddImportMrclam(CLI::App& app) {
  struct State {
    std::filesystem::path dir, out, noise_file;
    MrclamImportOptions options;
  };
  auto s = std::make_shared<State>();
  auto* c = app.add_subcommand(
      "mrclam", "UTIAS MR.CLAM: odometry, Vicon truth, robot range/bearing sightings (→ distance, bearing, "
                "position rows) and landmark sightings; optionally split into windows (trials).");
  c->add_option("DATASET_DIR", s->dir, "e.g. MRCLAM_Dataset7")->required();
  c->add_option("--out", s->out, "run directory to write")->required();
  c->add_option("--dt", s->options.dt, "polling period, s (default 0.2)")->check(CLI::PositiveNumber);
  c->add_option("--window", s->options.window, "also write windows/w_NNNN of this length, s (trials)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--tolerance", s->options.tolerance, "step association, s (default dt/2)");
  c->add_option("--noise", s->noise_file, "noise YAML (mrloc calibrate noise): covariances for the sightings "
                                          "and the odometry noise model");
  return {c, [s](const Cli& cli) {
    if (!s->noise_file.empty()) s->options.noise = LoadMrclamNoise(s->noise_file);
    const MrclamImportReport r = ImportMrclam(s->dir, s->out, s->options);
    for (const auto& w : r.warnings) cli.info << "mrloc import mrclam: warning: " << w << "\n";
    cli.info << "mrloc import mrclam: " << r.robots << " robots, " << r.steps << " steps of " << s->options.dt << " s, "
             << r.robot_sightings << " robot sightings, " << r.landmark_sightings << " landmark sightings, "
             << r.windows << " windows -> " << s->out.string() << "\n";
    return 0;
  }};
}

Command AddExport(CLI::App& app) {
  auto s = std::make_shared<ExportRequest>();
  auto* c = app.add_subcommand("export", "Write estimates and truth as TUM or KITTI trajectories (one file per robot, "
                                         "for evo), or a measurement set's graph as a g2o file (docs/formats.md §10).");
  c->add_option("INPUT", s->inputs, "pose files, process outputs or measurement sets (g2o: one set)")->required();
  c->add_option("--format", s->format, "tum, kitti or g2o")->required()->check(CLI::IsMember({"tum", "kitti", "g2o"}));
  c->add_option("--out", s->out, "output directory")->required();
  c->add_option("--dt", s->dt, "tum: s per step (default: the set's meta.yaml dt)")->check(CLI::PositiveNumber);
  return {c, [s](const Cli& cli) {
    const ExportReport r = RunExport(*s, cli.io);
    cli.info << "mrloc export: " << r.written.size() << " files -> " << s->out.string() << "\n";
    return 0;
  }};
}

Command AddImportG2o(CLI::App& app) {
  auto s = std::make_shared<ImportG2oRequest>();
  auto* c = app.add_subcommand("g2o", "A 2-D or 3-D g2o pose graph as a measurement set: each vertex a robot at k = 0, "
                                      "each edge a pose row; solve it with a weighted centralized estimator "
                                      "(docs/formats.md §10).");
  c->add_option("FILE", s->file, "a .g2o file")->required();
  c->add_option("--out", s->out, "measurement set directory to write")->required();
  c->add_option("--anchor-sigma", s->import.anchor_sigma, "m, rad: prior of the FIX vertices, else the first (1e-6)")
      ->check(CLI::PositiveNumber);
  c->add_option("--free-sigma", s->import.free_sigma, "m, rad: prior of every other vertex (1e6)")
      ->check(CLI::PositiveNumber);
  c->add_option("--planar-sigma", s->read.planar_sigma, "2-D files: m, rad of z, roll and pitch (1e-3)")
      ->check(CLI::PositiveNumber);
  return {c, [s](const Cli& cli) {
    const ImportG2oReport r = RunImportG2o(*s);
    for (const auto& [tag, n] : r.other)
      cli.info << "mrloc import g2o: warning: " << n << " " << tag << " lines not converted\n";
    cli.info << "mrloc import g2o: " << r.dim << "-D, " << r.vertices << " vertices (robots), " << r.edges
             << " edges (pose rows), " << r.anchors.size() << " anchored -> " << s->out.string() << "\n";
    return 0;
  }};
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
  std::vector<Command> commands;
  for (auto add : {AddEstimate, AddProject, AddEvaluate, AddCrlb, AddSimulate, AddBatch, AddReproduce, AddDetect,
                   AddExport})
    commands.push_back(add(app));
  CLI::App* c_cal = app.add_subcommand("calibrate", "Camera calibration: intrinsics from chessboard views, "
                                                    "or the overhead camera's pose from floor tags.");
  c_cal->require_subcommand(1);
  commands.push_back(AddCalibrateIntrinsics(*c_cal));
  commands.push_back(AddCalibrateOverhead(*c_cal));
  commands.push_back(AddCalibrateNoise(*c_cal));
  commands.push_back(AddProcess(app));
  commands.push_back(AddTables(app));
  CLI::App* c_import = app.add_subcommand("import", "Convert a public dataset into a run directory (docs/mrclam.md), or a g2o "
                                                   "pose graph into a measurement set.");
  c_import->require_subcommand(1);
  commands.push_back(AddImportMrclam(*c_import));
  commands.push_back(AddImportG2o(*c_import));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  static std::ostream null_stream(nullptr);
  quiet = quiet || !ThisCluster().root();  // under mpirun, rank 0 reports (cluster.h)
  const Cli cli{CommandIo{quiet ? nullptr : &std::cerr, StderrIsTerminal()}, quiet ? null_stream : std::cerr};
  for (const Command& c : commands)
    if (c.app->parsed()) return c.run(cli);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  mrloc::JoinCluster(&argc, &argv);  // under mpirun only (cluster.h)
  const mrloc::Cluster& cluster = mrloc::ThisCluster();
  const std::string who = cluster.size() > 1 ? "mrloc[rank " + std::to_string(cluster.rank()) + "]" : "mrloc";
  mrloc::InstallInterruptHandler();
  int code = 0;
  try {
    code = Main(argc, argv);  // a command that ends normally ends so on every rank
    mrloc::LeaveCluster();
    return code;
  } catch (const mrloc::UserError& e) {  // bad input or usage
    std::cerr << who << ": error: " << e.what() << "\n";
    code = 2;
  } catch (const mrloc::InternalError& e) {
    std::cerr << who << ": internal error (please report): " << e.what() << "\n";
    code = 1;
  } catch (const std::exception& e) {
    std::cerr << who << ": error: " << e.what() << "\n";
    code = 1;
  }
  cluster.AbortLaunch(code);  // an error may be this rank's alone: no rank may wait for it
  mrloc::LeaveCluster();
  return code;
}
