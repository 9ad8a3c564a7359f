#include "calib/intrinsics.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "estimate/common/error.h"

namespace mrloc {

BoardSpec BoardSpec::Parse(const std::string& text) {
  BoardSpec b;
  const std::string bad = "board '" + text + "' is not chessboard:COLSxROWS:SQUARE (e.g. chessboard:9x6:0.025)";
  const std::string prefix = "chessboard:";
  if (text.rfind(prefix, 0) != 0) throw UsageError(bad);
  const std::string rest = text.substr(prefix.size());
  const auto x = rest.find('x'), colon = rest.find(':');
  if (x == std::string::npos || colon == std::string::npos || colon < x) throw UsageError(bad);
  try {
    size_t used = 0;
    b.cols = std::stoi(rest.substr(0, x), &used);
    if (used != x) throw UsageError(bad);
    b.rows = std::stoi(rest.substr(x + 1, colon - x - 1), &used);
    if (used != colon - x - 1) throw UsageError(bad);
    b.square = std::stod(rest.substr(colon + 1), &used);
    if (used != rest.size() - colon - 1) throw UsageError(bad);
  } catch (const std::logic_error&) {
    throw UsageError(bad);
  }
  if (b.cols < 2 || b.rows < 2 || !(b.square > 0)) throw UsageError(bad + ": sizes must be positive, at least 2x2");
  return b;
}

std::string BoardSpec::ToString() const {
  std::ostringstream os;
  os << "chessboard:" << cols << "x" << rows << ":" << square;
  return os.str();
}

void IntrinsicsOptions::Validate() const {
  if (distortion_terms != 4 && distortion_terms != 5 && distortion_terms != 8)
    throw UsageError("distortion_terms must be 4, 5 or 8");
  if (!(max_view_rms_px > 0)) throw UsageError("max_view_rms_px must be > 0");
  if (min_views < 3) throw UsageError("min_views must be >= 3");
  if (image_width < 0 || image_height < 0 || (image_width == 0) != (image_height == 0))
    throw UsageError("the image size is WxH with both positive, or unset");
}

std::string ViewTable(const std::vector<ViewReport>& views) {
  std::ostringstream os;
  os << "view,used,rms_px,note\n";
  for (const auto& v : views)
    os << v.name << "," << (v.used ? 1 : 0) << "," << (v.rms_px >= 0 ? std::to_string(v.rms_px) : "") << ","
       << v.rejection << "\n";
  return os.str();
}

namespace {

cv::Mat Grey(const cv::Mat& im) {
  cv::Mat grey;
  if (im.channels() == 3) cv::cvtColor(im, grey, cv::COLOR_BGR2GRAY);
  else if (im.channels() == 4) cv::cvtColor(im, grey, cv::COLOR_BGRA2GRAY);
  else grey = im;
  if (grey.depth() != CV_8U) grey.convertTo(grey, CV_8U);
  return grey;
}

// The size most readable views share (ties: the first seen), or options' size when given.
cv::Size CameraSize(const std::vector<CalibrationView>& views, const IntrinsicsOptions& options) {
  if (options.image_width > 0) return {options.image_width, options.image_height};
  std::vector<std::pair<cv::Size, int>> counts;
  for (const auto& v : views) {
    if (v.image.empty()) continue;
    auto it = std::find_if(counts.begin(), counts.end(), [&](const auto& c) { return c.first == v.image.size(); });
    if (it == counts.end()) counts.emplace_back(v.image.size(), 1);
    else ++it->second;
  }
  cv::Size best;
  int n = 0;
  for (const auto& [size, count] : counts)
    if (count > n) { best = size; n = count; }
  return best;
}

}  // namespace

int IntrinsicsResult::used_views() const {
  return static_cast<int>(std::count_if(views.begin(), views.end(), [](const ViewReport& v) { return v.used; }));
}

IntrinsicsResult CalibrateIntrinsics(const std::vector<CalibrationView>& views, const IntrinsicsOptions& options) {
  options.Validate();
  const BoardSpec& b = options.board;
  std::vector<cv::Point3f> board_pts;
  for (int i = 0; i < b.rows; ++i)
    for (int j = 0; j < b.cols; ++j)
      board_pts.emplace_back(static_cast<float>(j * b.square), static_cast<float>(i * b.square), 0.f);

  IntrinsicsResult result;
  const cv::Size size = CameraSize(views, options);
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<size_t> index;  // view index of each entry of `corners`
  for (size_t v = 0; v < views.size(); ++v) {
    ViewReport rep;
    rep.name = views[v].name;
    const cv::Mat& im = views[v].image;
    if (im.empty()) {
      rep.rejection = "unreadable image";
      result.views.push_back(rep);
      continue;
    }
    const cv::Mat grey = Grey(im);
    if (grey.size() != size) {
      rep.rejection = "image size " + std::to_string(grey.cols) + "x" + std::to_string(grey.rows) + " differs from " +
                      std::to_string(size.width) + "x" + std::to_string(size.height);
      result.views.push_back(rep);
      continue;
    }
    std::vector<cv::Point2f> c;
    const bool found = cv::findChessboardCorners(grey, cv::Size(b.cols, b.rows), c,
                                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
    if (!found) {
      rep.rejection = "board not found";
      result.views.push_back(rep);
      continue;
    }
    cv::cornerSubPix(grey, c, cv::Size(5, 5), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 50, 1e-4));
    rep.board_found = true;
    rep.used = true;
    corners.push_back(c);
    index.push_back(result.views.size());
    result.views.push_back(rep);
  }
  if (static_cast<int>(corners.size()) < options.min_views)
    throw CalibrationFailed("calibration: the board " + b.ToString() + " was found in " + std::to_string(corners.size()) +
                                " of " + std::to_string(views.size()) + " views of " + std::to_string(size.width) +
                                "x" + std::to_string(size.height) + "; at least " + std::to_string(options.min_views) +
                                " are needed (the per-view table says why each view was not used)",
                            result.views);

  int flags = 0;
  if (options.distortion_terms == 4) flags |= cv::CALIB_FIX_K3;
  if (options.distortion_terms == 8) flags |= cv::CALIB_RATIONAL_MODEL;
  std::vector<bool> active(corners.size(), true);
  cv::Mat K, D;
  std::vector<double> per_view(corners.size(), -1);
  for (;;) {
    std::vector<std::vector<cv::Point3f>> obj;
    std::vector<std::vector<cv::Point2f>> img;
    std::vector<size_t> which;
    for (size_t i = 0; i < corners.size(); ++i)
      if (active[i]) { obj.push_back(board_pts); img.push_back(corners[i]); which.push_back(i); }
    std::vector<cv::Mat> rvecs, tvecs;
    K = cv::Mat();
    D = cv::Mat();
    result.rms_px = cv::calibrateCamera(obj, img, size, K, D, rvecs, tvecs, flags,
                                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
    // Per-view RMS of every found view (also the rejected ones, against the current intrinsics).
    for (size_t i = 0; i < corners.size(); ++i) {
      cv::Mat rv, tv;
      cv::solvePnP(board_pts, corners[i], K, D, rv, tv);
      std::vector<cv::Point2f> proj;
      cv::projectPoints(board_pts, rv, tv, K, D, proj);
      double s = 0;
      for (size_t k = 0; k < proj.size(); ++k) {
        const cv::Point2f e = proj[k] - corners[i][k];
        s += e.dot(e);
      }
      per_view[i] = std::sqrt(s / static_cast<double>(proj.size()));
    }
    // Reject the worst active view above the threshold, while enough remain.
    size_t worst = corners.size();
    for (size_t i = 0; i < corners.size(); ++i)
      if (active[i] && per_view[i] > options.max_view_rms_px && (worst == corners.size() || per_view[i] > per_view[worst]))
        worst = i;
    if (worst == corners.size() || static_cast<int>(which.size()) <= options.min_views) break;
    active[worst] = false;
    std::ostringstream os;
    os.precision(3);
    os << "reprojection RMS " << per_view[worst] << " px > " << options.max_view_rms_px << " px";
    result.views[index[worst]].used = false;
    result.views[index[worst]].rejection = os.str();
  }
  for (size_t i = 0; i < corners.size(); ++i) result.views[index[i]].rms_px = per_view[i];
  PinholeCamera& c = result.camera;
  c.width = size.width;
  c.height = size.height;
  c.fx = K.at<double>(0, 0);
  c.fy = K.at<double>(1, 1);
  c.cx = K.at<double>(0, 2);
  c.cy = K.at<double>(1, 2);
  c.distortion.assign(D.begin<double>(), D.end<double>());
  if (options.distortion_terms == 5 && c.distortion.size() > 5) c.distortion.resize(5);
  return result;
}

}  // namespace mrloc
