// `mrloc detect` (docs/detection.md): tags in a camera's images → relative poses (onboard) or
// planar ground truth (overhead), each frame associated with a step (datasets/io/steps.h).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "detect/apriltag.h"
#include "detect/corners.h"
#include "detect/overhead.h"
#include "detect/target_pose.h"
#include "pipeline/commands.h"

namespace mrloc {

// mrloc detect IMAGES.csv --camera CAM.yaml --targets TARGETS.yaml (--observer I | --overhead O.yaml) --out DIR
struct DetectRequest {
  std::filesystem::path images_csv;           // header t,file; files relative to the CSV's folder
  std::filesystem::path camera;               // the camera that took the images
  std::filesystem::path targets;              // the target map
  int observer = 0;                           // onboard mode: the robot carrying the camera
  std::optional<std::filesystem::path> overhead;  // overhead mode: the camera's pose file
  std::filesystem::path out;
  int jobs = 0;                               // worker threads; 0 = all cores
  std::optional<double> dt;                   // polling period: k = round((t - t0)/dt); none: k = frame index
  double t0 = 0;                              // time of step 0
  double tolerance = -1;                      // max |t - t0 - k·dt|; < 0: dt/4
  DetectorOptions detector;
  CornerRefineOptions refine;
  TargetPoseOptions pose;
  OverheadOptions overhead_options;
  double temporal_max_deg = 15;               // ambiguity: previous pose within this angle resolves
  double temporal_window_s = 1.0;             // ... if it is at most this old
};

struct DetectReport {
  long frames = 0;              // rows of images.csv
  long frames_ok = 0;           // read and searched (with or without tags)
  long missing = 0;             // file does not exist
  long unreadable = 0;          // exists but is not a readable image
  long no_tags = 0;             // read, no tag found
  long detections = 0;          // tags detected
  long unknown_tags = 0;        // detections of ids not in the target map
  long poses = 0;               // target poses (onboard) or planar poses (overhead) accepted
  long rejected = 0;            // fits over max_rms_px
  long ambiguous = 0;           // still ambiguous after temporal resolution
  long resolved_temporal = 0;   // resolved by the previous frame
  long unassociated = 0;        // poses whose time is not within tolerance of a step
  long duplicates = 0;          // later poses of a (k, robot) already written (truth.csv / inter_robot.csv)
  std::vector<std::string> warnings;  // one line per bad frame (also counted above)
};
DetectReport RunDetect(const DetectRequest& request, const CommandIo& io);

}  // namespace mrloc
