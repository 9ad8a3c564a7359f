// Stage 0: the calibration files read, and each camera matches its images' size.
#include <optional>

#include "calib/camera_io.h"
#include "datasets/io/image_list.h"
#include "estimate/common/error.h"
#include "pipeline/stages/stages.h"

namespace mrloc {
namespace {

// The camera file is for the size of the first readable image of the list (the detect stage
// counts unreadable frames).
void CheckImages(const RunConfig& run, const std::string& camera_file, const std::string& images_csv) {
  const PinholeCamera cam = ReadCamera(run.Path(camera_file));
  for (const ImageListRow& row : ReadImageList(run.Path(images_csv))) {
    std::string why;
    const cv::Mat im = LoadGrey(row.path, &why);
    if (im.empty()) continue;
    if (im.cols != cam.width || im.rows != cam.height)
      throw InputError(run.Path(camera_file), 0, "is for " + std::to_string(cam.width) + "x" +
                                                     std::to_string(cam.height) + " images, but " + row.path.string() +
                                                     " is " + std::to_string(im.cols) + "x" + std::to_string(im.rows));
    return;
  }
}

}  // namespace

void CheckCalibration(ProcessContext& c) {
  c.runner.Always("calibration check", [&](std::vector<std::string>& warnings) {
    const RunConfig& run = c.run;
    std::optional<TargetMap> map;
    if (!run.targets.empty()) map = ReadTargetMap(run.Path(run.targets));
    for (const auto& r : run.robots) {
      if (map && map->TagsOf(r.id).empty())
        warnings.push_back("robot " + std::to_string(r.id) + " has no tags in " + run.targets + ": no one can see it");
      if (r.images.empty()) continue;
      const RobotRig* rig = map ? map->FindRobot(r.id) : nullptr;
      if (!rig || !rig->has_camera)
        throw InputError(run.Path(run.targets), 0, "robot " + std::to_string(r.id) + " has images but no T_body_cam");
      CheckImages(run, r.camera, r.images);
    }
    if (run.truth_source == TruthSource::kOverhead) {
      ReadOverhead(run.Path(run.truth_pose));
      CheckImages(run, run.truth_camera, run.truth_images);
    }
  });
}

}  // namespace mrloc
