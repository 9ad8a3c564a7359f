// ReadCamera on an OpenCV FileStorage or ROS camera_info YAML (docs/calibration.md): a camera that
// comes back has a positive size, positive finite focal lengths and finite distortion.
#include <cmath>

#include "calib/camera_io.h"
#include "tests/fuzz/fuzz_util.h"

using namespace mrloc;

MRLOC_FUZZ_TARGET {
  const PinholeCamera c = ReadCamera(fuzz::WriteOne(data, size, "camera.yaml"));
  fuzz::Require(c.width > 0 && c.height > 0, "camera size not positive");
  fuzz::Require(std::isfinite(c.fx) && std::isfinite(c.fy) && c.fx > 0 && c.fy > 0, "focal length not positive finite");
  fuzz::Require(std::isfinite(c.cx) && std::isfinite(c.cy), "principal point not finite");
  for (double d : c.distortion) fuzz::Require(std::isfinite(d), "distortion not finite");
}
