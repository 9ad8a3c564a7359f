// Intrinsic calibration from chessboard views (OpenCV findChessboardCorners + cornerSubPix +
// calibrateCamera), with per-view reprojection errors and outlier-view rejection.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "estimate/sensors/camera.h"

namespace mrloc {

// "chessboard:COLSxROWS:SQUARE": inner corners across and down, square edge in metres.
struct BoardSpec {
  int cols = 9;
  int rows = 6;
  double square = 0.025;
  static BoardSpec Parse(const std::string& text);  // throws UsageError
  std::string ToString() const;
};

struct IntrinsicsOptions {
  BoardSpec board;
  int distortion_terms = 5;      // 4 (k1 k2 p1 p2), 5 (+k3) or 8 (rational)
  double max_view_rms_px = 1.0;  // views with a larger RMS are rejected (worst first), then re-solved
  int min_views = 4;             // never reject below this many views
  void Validate() const;         // throws UsageError
};

struct CalibrationView {
  std::string name;  // e.g. the file name, for the report
  cv::Mat image;     // 8-bit grey or BGR; empty = unreadable
};

struct ViewReport {
  std::string name;
  bool board_found = false;
  bool used = false;
  double rms_px = -1;       // reprojection RMS with the final intrinsics (when found)
  std::string rejection;    // why it is not used ("" when used)
};

struct IntrinsicsResult {
  PinholeCamera camera;
  double rms_px = 0;               // over the used views
  std::vector<ViewReport> views;   // in input order
  int used_views() const;
};

// Throws InputError when fewer than options.min_views views show the board, or views differ in size.
IntrinsicsResult CalibrateIntrinsics(const std::vector<CalibrationView>& views, const IntrinsicsOptions& options);

}  // namespace mrloc
