// Intrinsic calibration from chessboard views (OpenCV findChessboardCorners + cornerSubPix +
// calibrateCamera), with per-view reprojection errors and outlier-view rejection.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "estimate/common/error.h"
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
  int image_width = 0;           // the camera's image size; 0 = the size most readable views share
  int image_height = 0;          //   (ties: the one seen first); views of another size are rejected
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

// Calibration failed for want of views; views() says why each one was not used.
class CalibrationFailed : public InputError {
 public:
  CalibrationFailed(const std::string& what, std::vector<ViewReport> views)
      : InputError(what), views_(std::move(views)) {}
  const std::vector<ViewReport>& views() const { return views_; }

 private:
  std::vector<ViewReport> views_;
};

// The per-view table "view,used,rms_px,note" (CSV, one row per view, in input order).
std::string ViewTable(const std::vector<ViewReport>& views);

// Throws CalibrationFailed when fewer than options.min_views views of the camera's size show the
// board. Views of another size are rejected with their reason, the others are used.
IntrinsicsResult CalibrateIntrinsics(const std::vector<CalibrationView>& views, const IntrinsicsOptions& options);

}  // namespace mrloc
