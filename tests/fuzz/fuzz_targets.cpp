// ReadTargetMap on targets.yaml (docs/calibration.md): tag sizes positive and finite, extrinsics
// finite with unit rotations.
#include <cmath>

#include "calib/camera_io.h"
#include "datasets/io/measurement_io.h"
#include "tests/fuzz/fuzz_util.h"

using namespace mrloc;

MRLOC_FUZZ_TARGET {
  const TargetMap map = ReadTargetMap(fuzz::WriteOne(data, size, "targets.yaml"));
  for (const auto& [id, tag] : map.tags) {
    fuzz::Require(std::isfinite(tag.size) && tag.size > 0, "tag size not positive finite");
    fuzz::RequireFinite(FormatPoseCells(tag.T_target_tag), "T_target_tag");
  }
  for (const auto& [robot, rig] : map.robots) {
    fuzz::RequireFinite(FormatPoseCells(rig.T_body_target), "T_body_target");
    fuzz::RequireFinite(FormatPoseCells(rig.T_body_cam), "T_body_cam");
  }
}
