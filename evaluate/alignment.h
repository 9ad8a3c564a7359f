// Trajectory alignment and the field's trajectory errors (docs/formats.md §4):
// - Umeyama, "Least-squares estimation of transformation parameters between two point patterns",
//   IEEE TPAMI 13(4), 1991: the similarity (s, R, t) minimizing Σ‖y − (s R x + t)‖² in closed form;
// - ATE, the absolute trajectory error: the RMS of the aligned position errors;
// - RPE per distance (Geiger et al., KITTI, CVPR 2012; as evo's --delta with --delta_unit m):
//   for each step k1 and the first k2 whose true path length from k1 reaches Δ, the error
//   E = (T_k1⁻¹ T_k2)⁻¹ (T̂_k1⁻¹ T̂_k2), its translation norm and rotation angle.
// The papers score without alignment (none, the default): the estimates are in frame 0 already.
#pragma once

#include <span>
#include <string_view>
#include <vector>

#include "estimate/graph/measurement_set.h"
#include "evaluate/errors.h"

namespace mrloc {

enum class Alignment {
  kNone,   // the papers: no transform
  kFirst,  // the SE(3) transform taking the first estimated pose onto the first true one
  kSe3,    // Umeyama without scale
  kSim3,   // Umeyama with scale
};
inline constexpr std::string_view kAlignmentNames[] = {"none", "first", "se3", "sim3"};
inline std::span<const std::string_view> EnumNames(Alignment) { return kAlignmentNames; }

// Whose poses one transform is fitted to: every robot's together (the team shares frame 0, so
// the robots' relative placement stays scored), or each robot's alone (as evo does per file).
enum class AlignScope { kTeam, kRobot };
inline constexpr std::string_view kAlignScopeNames[] = {"team", "robot"};
inline std::span<const std::string_view> EnumNames(AlignScope) { return kAlignScopeNames; }

// x ↦ s·R·x + t; a pose T ↦ (R·R_T, s·R·t_T + t).
struct Similarity {
  Mat3 R = Mat3::Identity();
  Vec3 t = Vec3::Zero();
  double s = 1;
  SE3 Apply(const SE3& T) const;
};

// The least-squares similarity taking x onto y (Umeyama 1991, with the reflection fix), without
// scale when !with_scale. An InputError when fewer than 3 pairs or the points x are collinear
// (the rotation is then not determined).
Similarity Umeyama(const std::vector<Vec3>& x, const std::vector<Vec3>& y, bool with_scale);

struct AlignOptions {
  Alignment method = Alignment::kNone;  // none: the papers' choice
  AlignScope scope = AlignScope::kTeam;
  int steps = 0;                        // fit on the poses with k < steps only; 0: every pose
};
// One fitted transform: for robot `robot` (scope robot), or for all (robot 0).
struct FittedAlignment {
  int robot = 0;
  Similarity S;
  long poses = 0;  // pairs it was fitted to
};
// The transforms for `estimates` against `truth` (matched at equal (k, robot)), and the aligned
// estimates. With kNone, one identity transform and the estimates unchanged.
std::vector<FittedAlignment> Align(const PoseTable& truth, const PoseTable& estimates, const AlignOptions& options,
                                   PoseTable* aligned);

// ATE of one robot (or, robot 0, of every matched pose) from a trial's errors (ComputeErrors of
// the aligned estimates): n, RMS, mean and max of ‖t̂ − t‖ (m), and the RMS rotation angle (rad).
struct AteRow {
  int robot = 0;
  long n = 0;
  double rmse = 0, mean = 0, max = 0, rot_rmse = 0;
};
std::vector<AteRow> Ate(const std::vector<PoseError>& errors);

// RPE of one robot over distance Δ (m): the pairs' count, RMS and mean translation error (m),
// RMS and mean rotation angle (rad). Robots with no pair Δ apart have no row.
struct RpeRow {
  int robot = 0;
  double delta = 0;
  long n = 0;
  double trans_rmse = 0, trans_mean = 0, rot_rmse = 0, rot_mean = 0;
};
std::vector<RpeRow> Rpe(const PoseTable& truth, const PoseTable& estimates, const std::vector<double>& deltas);

}  // namespace mrloc
