// The UTIAS MR.CLAM dataset (Leung, Halpern, Barfoot & Liu, IJRR 2011) → an mrloc run directory
// (docs/mrclam.md, docs/run-format.md). Odometry (t v ω) becomes velocity streams, Vicon poses a
// planar ground-truth file, robot-to-robot range/bearing sightings relative measurements, and
// landmark sightings are kept for later use. Every dropped or doubtful record is counted.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "estimate/common/fields.h"

namespace mrloc {

// The noise of each stream (section `noise` of a noise file, written by `mrloc calibrate noise`):
// the odometry noise model of run.yaml (docs/run-format.md) and the standard deviations of the
// range/bearing sightings. A zero leaves that stream without covariances.
struct MrclamNoise {
  double k_wheel = 0;                 // m²/m: var(ds) = k_wheel·|ds| (velocity streams)
  double k_yaw = 0;                   // rad²/rad: var(dθ) = k_yaw·|dθ| + k_yaw_per_m·|ds|
  double k_yaw_per_m = 0;             // rad²/m
  double k_turn = 0;                  // m²/rad: var(x), var(y) per radian turned (run-format.md)
  double robot_range_sigma = 0;       // m, robot → robot ranges
  double robot_bearing_sigma = 0;     // rad, robot → robot bearings
  double landmark_range_sigma = 0;    // m, robot → landmark ranges
  double landmark_bearing_sigma = 0;  // rad, robot → landmark bearings
  void Validate() const;              // every value >= 0 (UsageError)
  bool OdometryGiven() const { return k_wheel > 0 && k_yaw > 0; }
  void VisitFields(FieldVisitor& v) {
    v("k_wheel", k_wheel);
    v("k_yaw", k_yaw);
    v("k_yaw_per_m", k_yaw_per_m);
    v("k_turn", k_turn);
    v("robot_range_sigma", robot_range_sigma);
    v("robot_bearing_sigma", robot_bearing_sigma);
    v("landmark_range_sigma", landmark_range_sigma);
    v("landmark_bearing_sigma", landmark_bearing_sigma);
  }
};

struct MrclamImportOptions {
  double dt = 0.2;         // polling period of the run, s
  double tolerance = -1;   // step association, s; < 0: dt/2 (every sighting goes to its nearest step)
  double window = 0;       // > 0: also write windows/w_NNNN/run.yaml, trials of this length (s)
  double max_truth_gap = 0.5;  // s: a longer gap in a robot's Vicon track counts as no truth
  // Rows whose time steps back are dropped and counted (a recording fault); more than this
  // fraction of a file's rows, and more than 2, is an error: the file is then more likely
  // misread than faulty.
  double max_out_of_order = 0.01;
  // --noise FILE: covariances for the sightings (the 21 columns of relative.csv and
  // landmark_relative.csv) and the odometry noise model in run.yaml
  MrclamNoise noise;
  void Validate() const;   // throws UsageError
};

struct MrclamImportReport {
  int robots = 0;
  double t_start = 0, t_end = 0;      // the run's step 0 and last step times (Unix s)
  int steps = 0;
  long odometry_rows = 0, odometry_duplicates = 0;
  long truth_rows = 0, truth_duplicates = 0, truth_gaps = 0;
  long robot_sightings = 0;           // robot → robot range/bearing pairs (→ 3 rows each)
  long landmark_sightings = 0;        // robot → landmark (→ 3 rows each in data/landmark_relative.csv)
  long landmarks_without_position = 0;  // sightings of a landmark missing from Landmark_Groundtruth.dat (dropped)
  long unknown_barcodes = 0;
  long self_sightings = 0;
  long truncated_lines = 0;           // files cut short: a malformed last line without a newline (dropped)
  long out_of_order_rows = 0;         // odometry and truth rows whose time steps back (dropped)
  std::vector<std::string> out_of_order;  // "FILE:LINE: time T s is out of order (row dropped)"
  std::vector<int> robots_without_truth;  // imported, but not robots of the run
  long sightings_without_truth = 0;   // of a robot without Vicon truth at that time (kept, counted)
  int windows = 0;
  long windows_dropped_robots = 0;    // (window, robot) pairs left out: no truth at the window start
  std::vector<std::string> warnings;  // one line per kind of problem, with its count
};

// Reads DATASET_DIR (Barcodes.dat, Landmark_Groundtruth.dat, RobotN_{Odometry,Measurement,
// Groundtruth}.dat for N = 1, 2, ...) and writes OUT_DIR. Malformed lines are InputError FILE:LINE.
MrclamImportReport ImportMrclam(const std::filesystem::path& dataset, const std::filesystem::path& out,
                                const MrclamImportOptions& options);

}  // namespace mrloc
