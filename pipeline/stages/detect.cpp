// Stage 2: each robot's camera through `mrloc detect` (pipeline/detect_command.h) →
// stages/detect_I/inter_robot.csv; and the overhead camera's request, used by the truth stage.
#include "calib/camera_io.h"
#include "pipeline/detect_command.h"
#include "pipeline/stages/stages.h"

namespace mrloc {

DetectRequest RunDetectRequest(const ProcessContext& c, const std::string& images, const std::string& camera,
                               const std::filesystem::path& out) {
  DetectRequest d;
  d.dt = c.clock.dt;
  d.t0 = c.clock.t0;
  d.tolerance = c.clock.tolerance;
  d.jobs = c.req.jobs;
  d.images_csv = c.run.Path(images);
  d.camera = c.run.Path(camera);
  d.targets = c.run.Path(c.run.targets);
  d.out = out;
  d.detector.family = ReadTargetMap(d.targets).family;
  d.detector.decimate = c.run.detect_decimate;
  return d;
}

void DetectStages(ProcessContext& c) {
  const RunConfig& run = c.run;
  for (const auto& r : run.robots) {
    if (r.images.empty()) continue;
    const std::string id = std::to_string(r.id);
    const std::filesystem::path dir = c.stages / ("detect_" + id);
    Fingerprint fp;
    fp.Add("detect v1").Add(c.options).Add(id).File(run.Path(r.camera)).File(run.Path(run.targets));
    fp.ImageList(run.Path(r.images));
    c.runner.Cached("detect robot " + id, dir, fp.Hex(), [&](std::vector<std::string>& warnings) {
      DetectRequest d = RunDetectRequest(c, r.images, r.camera, dir);
      d.observer = r.id;
      for (const auto& x : RunDetect(d, c.io).warnings) warnings.push_back("robot " + id + " camera: " + x);
    });
    c.upstream.Add(fp.Hex());
  }
}

}  // namespace mrloc
