// Tag and target poses from corners: IPPE per tag (both solutions), the whole target from all its
// visible tags jointly, the two-solution ambiguity, and a covariance from the corner noise.
//
// Refinement and covariance (detect/pose_residuals.h): a refined tag contributes the distances of
// its sub-pixel edge samples from the projected tag edges, in image pixels; the covariance of the
// right perturbation T·Exp(ξ), ξ = [ρ; φ], is σ̂² (AᵀA)⁻¹ with σ̂² estimated from those residuals.
// Tags whose edges could not be refined contribute their corners with noise σ_c.
// tests/detect/test_target_pose.cpp checks it against the empirical covariance on rendered images.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "detect/corners.h"
#include "detect/undistort.h"
#include "estimate/lie/se3.h"
#include "estimate/sensors/target_map.h"

namespace mrloc {

struct TagPoseSolution {
  SE3 T_cam_tag;        // tag-frame points into the camera frame
  double rms_px = 0;    // reprojection RMS over the 4 corners, ideal pixels
};

// SOLVEPNP_IPPE_SQUARE on undistorted corners: both solutions, the better first.
std::array<TagPoseSolution, 2> SolveTagIppe(const TagObservation& tag, double size,
                                            const Undistorter& undistorter);

struct TargetPoseOptions {
  double corner_sigma_px = 0.1;  // σ_c: noise of unrefined (apriltag) corners, image pixels
  double min_edge_sigma_px = 1e-3;  // floor of the edge-residual σ̂ (noise-free images)
  double ambiguity_ratio = 1.5;  // ambiguous if the alternative's RMS < ratio·max(best RMS, floor)
  double ambiguity_floor_px = 0.02;  // the floor: edge-sample RMS that noise-free renders reach
  double max_rms_px = 2.0;       // reject a target pose whose refined RMS (image px) is larger
  int max_iterations = 30;       // Levenberg–Marquardt iterations of the joint refinement
  void Validate() const;         // throws UsageError
};

// One robot's target in one image.
struct TargetPose {
  int robot = 0;
  SE3 T_cam_target;              // target-frame points into the camera frame
  Mat6 covariance;               // of ξ in T_cam_target·Exp(ξ), ξ = [ρ; φ]
  double rms_px = 0;             // refined reprojection RMS, image pixels
  std::vector<int> tag_ids;      // tags used
  bool has_alternative = false;  // a second, distinct local minimum was found
  SE3 T_cam_target_alt;          // the best distinct alternative (the other IPPE branch)
  double rms_alt_px = 0;
  Mat6 covariance_alt = Mat6::Zero();
  bool ambiguous = false;        // the alternative fits about as well (ambiguity_ratio)
};

// Refines T_cam_X over all edges/corners of `tags` (tag t's corners at T_X_tag[t]·corner) by LM
// from `initial`. rms_px: RMS edge-sample distance (or corner error), image pixels.
struct PnpRefinement {
  SE3 T_cam_x;
  Mat6 covariance;
  double rms_px = 0;
  int iterations = 0;
};
PnpRefinement RefinePose(const std::vector<const TagObservation*>& tags, const std::vector<SE3>& T_x_tag,
                         const std::vector<double>& sizes, const SE3& initial, const Undistorter& undistorter,
                         const TargetPoseOptions& options);

// The pose of `robot`'s target from its visible tags (others in `tags` are ignored). Every IPPE
// solution of every tag seeds a joint refinement; the best is kept, the best distinct other one
// is the alternative. nullopt if none of the robot's tags is visible or the fit is rejected.
std::optional<TargetPose> EstimateTargetPose(int robot, const std::vector<TagObservation>& tags,
                                             const TargetMap& map, const Undistorter& undistorter,
                                             const TargetPoseOptions& options);

// T_{B_i B_j} = T_{B_i C_i} · T_{C_i Target_j} · T_{Target_j B_j}, with the covariance carried to
// the right perturbation of T_{B_i B_j}.
struct RelativePose {
  SE3 T_bi_bj;     // robot j's body-frame points into robot i's body frame
  Mat6 covariance; // of ξ in T_bi_bj·Exp(ξ)
};
RelativePose ComposeRelativePose(const SE3& T_bi_ci, const TargetPose& target, const SE3& T_bj_target);

// Temporal consistency for an ambiguous pose: `previous` is the same target's accepted pose in a
// neighbouring frame. The branch closer to it in rotation is chosen (swapping best and
// alternative if need be) when it is within max_angle_rad and the other is at least twice as
// far. Returns true, and clears `ambiguous`, when it chose.
bool ResolveByPrevious(TargetPose* pose, const SE3& previous, double max_angle_rad);

// Geodesic angle between two rotations, radians.
double RotationDistance(const SE3& a, const SE3& b);

}  // namespace mrloc
