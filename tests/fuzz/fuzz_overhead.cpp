// ReadOverhead on overhead.yaml (docs/calibration.md): the camera's pose is finite and unit.
#include <cmath>

#include "calib/camera_io.h"
#include "datasets/io/measurement_io.h"
#include "tests/fuzz/fuzz_util.h"

using namespace mrloc;

MRLOC_FUZZ_TARGET {
  const OverheadCalibration c = ReadOverhead(fuzz::WriteOne(data, size, "overhead.yaml"));
  fuzz::RequireFinite(FormatPoseCells(c.T_world_cam), "T_world_cam");
  fuzz::RequirePose(c.T_world_cam, "T_world_cam");
  fuzz::Require(std::isfinite(c.rms_px), "rms_px not finite");
}
