// The estimators' input (docs/formats.md §2) and absolute-pose tables (§3) as plain data.
// Readers and writers live in datasets/io; estimators never read files.
#pragma once

#include <compare>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "estimate/graph/measurement.h"
#include "estimate/graph/noise.h"

namespace mrloc {

// Node (robot, k) of the measurement graph; robot 0 is the grounded node (frame 0).
struct PoseId {
  int robot = 0;
  int k = 0;
  // Ordered by step, then robot: the row order of every pose file.
  friend auto operator<=>(const PoseId& a, const PoseId& b) {
    if (auto c = a.k <=> b.k; c != 0) return c;
    return a.robot <=> b.robot;
  }
  friend bool operator==(const PoseId&, const PoseId&) = default;
};
inline constexpr PoseId kGroundedNode{0, 0};

// Robot `robot`'s measured motion T_{i(k-1) i(k)}: maps points in frame i(k) into i(k-1).
struct InterTimeRow {
  int k = 0;
  int robot = 0;
  SE3 T_prev_curr;
  long source_line = 0;  // line in inter_time.csv, 0 if not read from a file
  Covariance cov{};      // 6×6 of ξ in T_prev_curr·Exp(ξ); empty: none given (noise.h)
};

// Robot `observer` (i) measured robot `target` (j) at step k.
struct InterRobotRow {
  int k = 0;
  int observer = 0;
  int target = 0;
  Measurement z;
  long source_line = 0;  // line in inter_robot.csv, 0 if not read from a file
  Covariance cov{};      // z's covariance, TangentDim(TypeOf(z)) square; empty: none given
};

// Robot `observer` (i) measured landmark `landmark` (ℓ) at step k. A landmark is a point with a
// known position p_0l in frame 0 (landmarks.csv), so z is a position, bearing or distance, in
// frame i as for a robot target: it is an edge to a grounded node (Knuth & Barooah Sec. 8).
struct LandmarkRow {
  int k = 0;
  int observer = 0;
  int landmark = 0;
  Vec3 p_0l = Vec3::Zero();  // the landmark's known position in frame 0, from landmarks.csv
  Measurement z;
  long source_line = 0;      // line in inter_landmark.csv, 0 if not read from a file
  Covariance cov{};          // z's covariance, as for InterRobotRow; empty: none given
};

// Whether a measurement type can be made of a landmark (a point): position, bearing, distance.
bool IsPointType(MeasurementType type);

// A gross error the simulator planted (outliers.csv, docs/formats.md §2): the ground truth of
// outlier rejection, for scoring it. Estimators never read it.
enum class OutlierKind {
  kWrongRobot,  // the measurement of another robot, attributed to `target`
  kFlip,        // pose, orientation: the other IPPE branch; position, bearing: the direction reversed
  kUniform,     // a uniform random value of the row's type
  kMixed,       // (simulate option only) each outlier one of the kinds above, at random
};
inline constexpr std::string_view kOutlierKindNames[] = {"wrong_robot", "flip", "uniform", "mixed"};
inline std::span<const std::string_view> EnumNames(OutlierKind) { return kOutlierKindNames; }

// Row `line` of inter_robot.csv (1-based, the header is line 1; InterRobotRow::source_line) is an
// outlier of this kind. k, observer, target and type repeat that row's, as a check.
struct OutlierRow {
  long line = 0;
  int k = 0;
  int observer = 0;
  int target = 0;
  MeasurementType type = MeasurementType::kPose;
  OutlierKind kind = OutlierKind::kUniform;
};

// Absolute poses T_0i(k) (map points in frame i(k) into frame 0), keyed by (k, robot).
using PoseTable = std::map<PoseId, SE3>;
// Covariances of absolute poses: (k, robot) → 6×6 of ξ in T_0i(k)·Exp(ξ).
using CovarianceTable = std::map<PoseId, Mat6>;

// Half-open index ranges of the rows of one step.
struct StepRows {
  std::span<const InterTimeRow> inter_time;
  std::span<const InterRobotRow> inter_robot;
  std::span<const LandmarkRow> landmark;
};

struct MeasurementSet {
  std::filesystem::path source;              // directory read from (for messages), may be empty
  std::map<int, SE3> initial;                // robot → T_0i(0), Assumption 1
  std::map<int, Mat6> initial_cov;           // robot → covariance of T_0i(0)·Exp(ξ); none: known exactly
  std::vector<InterTimeRow> inter_time;      // non-decreasing k >= 1
  std::vector<InterRobotRow> inter_robot;    // non-decreasing k >= 0
  std::map<int, Vec3> landmarks;             // landmark → p_0l (landmarks.csv, optional)
  std::vector<LandmarkRow> landmark_rows;    // non-decreasing k >= 0 (inter_landmark.csv, optional)
  std::optional<PoseTable> truth;            // truth.csv, if present
  std::optional<std::string> meta_yaml;      // meta.yaml verbatim, if present
  // outliers.csv, if present: which inter-robot rows are planted gross errors (scoring only)
  std::optional<std::vector<OutlierRow>> outliers;

  // The last step K: the largest k in any file (0 with no inter-time rows).
  int LastStep() const;
  std::vector<int> Robots() const;
  // Rows of step k, for k in [0, LastStep()]; requires the sorted order above.
  std::vector<StepRows> RowsByStep() const;
};

}  // namespace mrloc
