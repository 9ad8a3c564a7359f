#include "pipeline/calibrate_command.h"

#include <algorithm>
#include <iostream>

#include "calib/camera_io.h"
#include "datasets/io/csv.h"
#include "datasets/io/image_list.h"
#include "detect/corners.h"
#include "estimate/common/error.h"
#include "pipeline/progress.h"

namespace mrloc {
namespace fs = std::filesystem;

IntrinsicsResult RunCalibrateIntrinsics(const CalibrateIntrinsicsRequest& req, const CommandIo& io) {
  req.options.Validate();
  if (req.images.empty()) throw UsageError("calibrate intrinsics: no images");
  std::vector<CalibrationView> views(req.images.size());
  std::ostream& log = io.log ? *io.log : std::cerr;
  {
    Progress progress("load", static_cast<long>(req.images.size()), log, io.terminal, io.log == nullptr);
    for (size_t i = 0; i < req.images.size(); ++i) {
      std::string why;
      views[i].name = req.images[i].string();
      views[i].image = LoadGrey(req.images[i], &why);
      progress.Update(static_cast<long>(i + 1));
    }
    progress.Finish();
  }
  IntrinsicsResult r;
  try {
    r = CalibrateIntrinsics(views, req.options);
  } catch (const CalibrationFailed& e) {
    log << ViewTable(e.views());  // each view's reason, before the one-line error
    throw;
  }
  CameraFileExtras x;
  x.rms_px = r.rms_px;
  x.board = req.options.board.ToString();
  for (const auto& v : r.views) {
    if (v.used) { x.view_names.push_back(v.name); x.view_rms_px.push_back(v.rms_px); }
    else x.rejected.push_back(v.name + ": " + v.rejection);
  }
  WriteCamera(req.out, r.camera, x);
  return r;
}

CalibrateOverheadReport RunCalibrateOverhead(const CalibrateOverheadRequest& req, const CommandIo&) {
  req.detector.Validate();
  req.pose.Validate();
  if (req.images.empty()) throw UsageError("calibrate overhead: no images");
  const PinholeCamera camera = ReadCamera(req.camera);
  const TargetMap map = ReadTargetMap(req.targets);
  if (map.TagsOf(0).empty())
    throw InputError(req.targets, 0, "no floor tags: list them under robot 0 with T_target_tag = T_world_tag");
  const Undistorter und(camera);
  AprilTagDetector det(req.detector);
  std::vector<TagObservation> all;
  CalibrateOverheadReport rep;
  for (const auto& p : req.images) {
    std::string why;
    const cv::Mat img = LoadGrey(p, &why);
    if (img.empty()) throw InputError(p, 0, "overhead image is " + why);
    if (img.cols != camera.width || img.rows != camera.height)
      throw InputError(p, 0, "image is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) + ", the camera " +
                       std::to_string(camera.width) + "x" + std::to_string(camera.height));
    int floor_tags = 0;
    for (const auto& d : det.Detect(img)) {
      const TagSpec* s = map.FindTag(d.id);
      if (!s || s->robot != 0) continue;
      all.push_back(ObserveTag(img, d, und, CornerRefineOptions{}));
      ++floor_tags;
    }
    if (floor_tags > 0) ++rep.images_used;
  }
  const auto pose = EstimateTargetPose(0, all, map, und, req.pose);
  if (!pose) throw InputError("calibrate overhead: no floor tag (robot 0 in " + req.targets.string() + ") was detected");
  if (pose->rms_px > req.pose.max_rms_px)
    throw InputError("calibrate overhead: floor-tag fit RMS " + FormatFixed(pose->rms_px, 3) + " px exceeds " +
                     FormatFixed(req.pose.max_rms_px, 3) + " px (wrong floor positions or camera?)");
  rep.T_world_cam = pose->T_cam_target.Inverse();
  rep.rms_px = pose->rms_px;
  rep.tag_ids = pose->tag_ids;
  std::sort(rep.tag_ids.begin(), rep.tag_ids.end());
  rep.tag_ids.erase(std::unique(rep.tag_ids.begin(), rep.tag_ids.end()), rep.tag_ids.end());
  OverheadCalibration c{rep.T_world_cam, rep.rms_px, rep.tag_ids, rep.images_used};
  WriteOverhead(req.out, c);
  return rep;
}

}  // namespace mrloc
