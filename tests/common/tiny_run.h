// The tiny rendered run of the process tests and the golden process output: 11 steps, two
// robots, small cameras (tests/pipeline/test_process.cpp, test_golden.cpp).
#pragma once

#include "datasets/sim/recorded_run.h"

namespace mrloc::test {

inline RecordedRunOptions TinyRun() {
  RecordedRunOptions o;
  o.duration = 2;  // 11 steps
  o.camera_width = 320;
  o.camera_height = 240;
  o.camera_f = 300;
  o.overhead_width = 640;
  o.overhead_height = 480;
  o.overhead_f = 400;
  o.overhead_height_m = 3.0;
  o.drop_fraction = 0.2;
  // Full-resolution detection: on 320×240 frames the tags are too few pixels across to find on a
  // half-size image; the golden process outputs were pinned with it.
  o.detect_decimate = 1;
  return o;
}

}  // namespace mrloc::test
