// Plain-data sensor models shared by calib/, detect/ and datasets/ (architecture.md: they may use
// estimate's types). No I/O here: calib/camera_io.h reads and writes these.
#pragma once

#include <string>
#include <vector>

namespace mrloc {

// A pinhole camera with OpenCV's distortion model. Pixel convention (OpenCV's, used everywhere in
// mrloc): pixel (c, r) has its centre at image coordinates (c, r) and covers [c-½, c+½]×[r-½, r+½];
// x to the right, y down. A camera-frame point (X, Y, Z), Z > 0 forward, projects to
// u = fx·x'' + cx, v = fy·y'' + cy, with (x'', y'') the distorted (X/Z, Y/Z).
struct PinholeCamera {
  std::string name;          // free text (the file's camera_name), may be empty
  int width = 0;             // image size in pixels
  int height = 0;
  double fx = 0, fy = 0;     // focal lengths in pixels
  double cx = 0, cy = 0;     // principal point in pixels
  // OpenCV order: k1, k2, p1, p2[, k3[, k4, k5, k6[, s1, s2, s3, s4[, τx, τy]]]]; empty = none.
  std::vector<double> distortion;

  bool HasDistortion() const {
    for (double d : distortion) if (d != 0.0) return true;
    return false;
  }
  // Empty when valid, else what is wrong (positive size and focal lengths, 0/4/5/8/12/14 terms).
  std::string Problem() const;
};

inline std::string PinholeCamera::Problem() const {
  if (width <= 0 || height <= 0) return "image size must be positive";
  if (!(fx > 0) || !(fy > 0)) return "focal lengths fx, fy must be positive";
  if (!(cx == cx) || !(cy == cy)) return "principal point is NaN";
  const size_t n = distortion.size();
  if (n != 0 && n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
    return "distortion must have 0, 4, 5, 8, 12 or 14 coefficients, not " + std::to_string(n);
  return {};
}

}  // namespace mrloc
