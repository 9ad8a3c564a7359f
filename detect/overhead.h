// Overhead ground truth: each robot's planar pose (x, y, heading; z fixed) in the world (floor)
// frame from an overhead camera of known pose T_world_cam.
//
// The body frame is assumed level at height body_z, so T_world_body = (Rz(θ), (x, y, body_z)).
// Each visible tag corner of the robot has a known body-frame position; intersecting its ray with
// the corner's known height gives a first (x, y, θ) by 2-D Procrustes, refined by LM on the
// edge residuals of detect/pose_residuals.h (3 parameters, so no depth or tilt ambiguity).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "detect/corners.h"
#include "detect/undistort.h"
#include "estimate/lie/se3.h"
#include "estimate/sensors/target_map.h"

namespace mrloc {

struct OverheadOptions {
  double body_z = 0.0;           // height of every body frame's origin above the floor (z = 0), m
  double corner_sigma_px = 0.1;  // σ_c of unrefined (apriltag) corners, image pixels
  double min_edge_sigma_px = 1e-3;  // floor of the edge-residual σ̂
  double max_rms_px = 2.0;       // reject a pose whose refined RMS is larger
  int max_iterations = 30;
  void Validate() const;         // throws UsageError
};

struct PlanarPose {
  int robot = 0;
  double x = 0, y = 0;     // body origin in the world frame, m
  double heading = 0;      // yaw of the body x axis from world x, (-π, π]
  double z = 0;            // = body_z
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // of (x, y, heading)
  double rms_px = 0;       // image pixels
  std::vector<int> tag_ids;
  SE3 T_world_body() const;
};

// nullopt if none of the robot's tags is visible.
std::optional<PlanarPose> EstimatePlanarPose(int robot, const std::vector<TagObservation>& tags,
                                             const TargetMap& map, const Undistorter& undistorter,
                                             const SE3& T_world_cam, const OverheadOptions& options);

}  // namespace mrloc
