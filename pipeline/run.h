// A recorded run directory's run.yaml (docs/run-format.md), loaded and validated in config.cpp.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "datasets/adapters/mrclam.h"
#include "datasets/odometry/diff_drive.h"
#include "estimate/common/fields.h"
#include "datasets/sim/recorded_run.h"

namespace mrloc {

struct RunRobotConfig {
  int id = 0;                         // robot number, 1..r
  std::string camera;                 // intrinsics YAML of its onboard camera (optional)
  std::string images;                 // its images.csv (t,file), optional
  std::string odometry;               // its wheel odometry CSV (required)
  OdometryKind odometry_type = OdometryKind::kTicks;  // ticks (t,left_ticks,right_ticks) | velocity (t,v,omega)
  WheelOdometryParams wheel;          // geometry and noise model
  std::string gyro;                   // optional yaw-rate stream t,omega_z
  double gyro_sigma = 0.005;          // rad/s/√Hz: var(∫ω dt over Δt) = gyro_sigma²·Δt
  std::string visual_odometry;        // optional t0,t1,x,y,theta,var_x,var_y,var_theta

  // One entry of run.yaml's robots list (docs/run-format.md).
  void VisitFields(FieldVisitor& v) {
    v("id", id);
    v("camera", camera);
    v("images", images);
    v("odometry", odometry);
    v("odometry_type", odometry_type);
    v("wheel_radius", wheel.wheel_radius);
    v("track_width", wheel.track_width);
    v("ticks_per_rev", wheel.ticks_per_rev);
    v("k_wheel", wheel.k_wheel);
    v("k_yaw", wheel.k_yaw);
    v("k_yaw_per_m", wheel.k_yaw_per_m);
    v("k_turn", wheel.k_turn);
    v("max_gap", wheel.max_gap);
    v("gyro", gyro);
    v("gyro_sigma", gyro_sigma);
    v("visual_odometry", visual_odometry);
  }
};

// Where ground truth comes from.
enum class TruthSource { kOverhead, kFile };
inline constexpr std::string_view kTruthSourceNames[] = {"overhead", "file"};
inline std::span<const std::string_view> EnumNames(TruthSource) { return kTruthSourceNames; }

struct RunConfig {
  std::filesystem::path dir;          // the run directory; relative paths are resolved against it
  std::string name;                   // for reports (default: the directory's name)
  double dt = 0.2;                    // polling period, s
  double t0 = 0;                      // time of step 0, s
  int steps = 0;                      // K + 1; 0 = as far as every robot's odometry reaches
  double tolerance = -1;              // step association, s; < 0 = dt/4
  std::string targets;                // the target map (required if any images are used)
  std::string relative;               // precomputed inter-robot measurements (optional)
  std::string landmarks;              // landmark map landmark,x,y,z in the world frame (optional)
  std::string landmark_relative;      // landmark sightings, as relative.csv with `landmark` (optional)
  // apriltag quad_decimate of every camera's detection: quads are found on an image this many
  // times smaller, then their edges are refined at full resolution (apriltag, then mrloc's
  // sub-pixel refinement). 2: 3.1× faster than 1 on the rendered runs, as accurate
  // (docs/detection.md); 1: apriltag on the full image, for tags only a few pixels across
  double detect_decimate = 2;
  TruthSource truth_source = TruthSource::kFile;  // overhead | file
  std::string truth_camera, truth_pose, truth_images;  // overhead: camera, pose file, images.csv
  std::string truth_file;             // file: t,robot,x,y,z,qw,qx,qy,qz or t,robot,x,y,heading
  double body_z = 0;                  // overhead: height of the body frames
  std::vector<RunRobotConfig> robots;

  // Section `run` of run.yaml.
  void VisitRunFields(FieldVisitor& v) {
    v("name", name);
    v("dt", dt);
    v("t0", t0);
    v("steps", steps);
    v("tolerance", tolerance);
    v("targets", targets);
    v("relative", relative);
    v("landmarks", landmarks);
    v("landmark_relative", landmark_relative);
    v("detect_decimate", detect_decimate);
  }
  // Section `ground_truth` of run.yaml.
  void VisitTruthFields(FieldVisitor& v) {
    v("source", truth_source);
    v("camera", truth_camera);
    v("pose", truth_pose);
    v("images", truth_images);
    v("file", truth_file);
    v("body_z", body_z);
  }

  std::filesystem::path Path(const std::string& rel) const {
    if (rel.empty()) return {};
    const std::filesystem::path p(rel);
    return p.is_absolute() ? p : dir / p;
  }
  double Tolerance() const { return tolerance >= 0 ? tolerance : dt / 4; }
};

// Reads RUN_DIR/run.yaml: unknown keys, wrong types and missing files are InputError naming
// run.yaml and the line (or the file that is missing).
RunConfig LoadRunConfig(const std::filesystem::path& run_dir);
// The values in effect, as YAML.
std::string RunConfigYaml(const RunConfig& run);

// Section "recorded_run" of a simulate config (configs/knuth2013/experiment.yaml).
RecordedRunOptions LoadRecordedRunOptions(const std::filesystem::path& config);
std::string RecordedRunOptionsYaml(const RecordedRunOptions& options);
// Whether `config` has a top-level section `name`.
bool ConfigHasSection(const std::filesystem::path& config, const std::string& name);

// Section "noise" of a noise file (mrloc calibrate noise, import mrclam --noise).
MrclamNoise LoadMrclamNoise(const std::filesystem::path& file);
std::string MrclamNoiseYaml(const MrclamNoise& noise);

}  // namespace mrloc
