// A recorded run directory's run.yaml (docs/run-format.md), loaded and validated in config.cpp.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "datasets/odometry/diff_drive.h"
#include "datasets/sim/recorded_run.h"

namespace mrloc {

struct RunRobotConfig {
  int id = 0;                         // robot number, 1..r
  std::string camera;                 // intrinsics YAML of its onboard camera (optional)
  std::string images;                 // its images.csv (t,file), optional
  std::string odometry;               // its wheel odometry CSV (required)
  std::string odometry_type = "ticks";  // ticks (t,left_ticks,right_ticks) | velocity (t,v,omega)
  WheelOdometryParams wheel;          // geometry and noise model
  std::string gyro;                   // optional yaw-rate stream t,omega_z
  double gyro_sigma = 0.005;          // rad/s/√Hz: var(∫ω dt over Δt) = gyro_sigma²·Δt
  std::string visual_odometry;        // optional t0,t1,x,y,theta,var_x,var_y,var_theta
};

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
  std::string truth_source = "file";  // overhead | file
  std::string truth_camera, truth_pose, truth_images;  // overhead: camera, pose file, images.csv
  std::string truth_file;             // file: t,robot,x,y,z,qw,qx,qy,qz or t,robot,x,y,heading
  double body_z = 0;                  // overhead: height of the body frames
  std::vector<RunRobotConfig> robots;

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

}  // namespace mrloc
