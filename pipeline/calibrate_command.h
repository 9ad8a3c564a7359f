// `mrloc calibrate intrinsics` and `mrloc calibrate overhead` (docs/calibration.md).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "calib/intrinsics.h"
#include "detect/apriltag.h"
#include "detect/target_pose.h"
#include "pipeline/commands.h"

namespace mrloc {

// mrloc calibrate intrinsics IMAGES... --board SPEC --out CAM.yaml
struct CalibrateIntrinsicsRequest {
  std::vector<std::filesystem::path> images;
  IntrinsicsOptions options;
  std::filesystem::path out;
};
IntrinsicsResult RunCalibrateIntrinsics(const CalibrateIntrinsicsRequest& request, const CommandIo& io);

// mrloc calibrate overhead IMAGES... --camera CAM.yaml --targets TARGETS.yaml --out OVERHEAD.yaml
// Floor tags are robot 0's tags in the target map (T_target_tag = T_world_tag).
struct CalibrateOverheadRequest {
  std::vector<std::filesystem::path> images;  // the fixed overhead camera; all are fitted jointly
  std::filesystem::path camera;
  std::filesystem::path targets;
  std::filesystem::path out;
  DetectorOptions detector;
  TargetPoseOptions pose;
};
struct CalibrateOverheadReport {
  SE3 T_world_cam;
  double rms_px = 0;
  std::vector<int> tag_ids;
  int images_used = 0;
};
CalibrateOverheadReport RunCalibrateOverhead(const CalibrateOverheadRequest& request, const CommandIo& io);

}  // namespace mrloc
