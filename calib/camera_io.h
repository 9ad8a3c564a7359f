// Calibration files (docs/calibration.md): cameras (OpenCV FileStorage YAML as written by OpenCV's
// calibration sample and by `mrloc calibrate intrinsics`; ROS camera_info YAML is read too), the
// target map (tags and extrinsics), and the overhead camera's pose.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "estimate/lie/se3.h"
#include "estimate/sensors/camera.h"
#include "estimate/sensors/target_map.h"

namespace mrloc {

// Throws InputError naming the file (and the key) for anything missing or malformed, e.g. a
// camera_matrix that is not 3×3.
PinholeCamera ReadCamera(const std::filesystem::path& path);

// Diagnostics written beside the camera (optional).
struct CameraFileExtras {
  double rms_px = -1;                    // < 0: not written
  std::vector<std::string> view_names;   // per-view reprojection RMS
  std::vector<double> view_rms_px;
  std::vector<std::string> rejected;     // views left out, with the reason
  std::string board;                     // board spec used
};
void WriteCamera(const std::filesystem::path& path, const PinholeCamera& camera,
                 const CameraFileExtras& extras = {});

TargetMap ReadTargetMap(const std::filesystem::path& path);
void WriteTargetMap(const std::filesystem::path& path, const TargetMap& map);

// The overhead camera's pose in the world (floor) frame.
struct OverheadCalibration {
  SE3 T_world_cam;            // overhead-camera points into the world frame
  double rms_px = 0;          // of the floor tags' fit
  std::vector<int> tag_ids;   // floor tags used
  int images = 0;
};
OverheadCalibration ReadOverhead(const std::filesystem::path& path);
void WriteOverhead(const std::filesystem::path& path, const OverheadCalibration& c);

}  // namespace mrloc
