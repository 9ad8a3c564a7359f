// RAII wrapper of the apriltag C library (libapriltag 3.x): families, tag bitmaps, the detector.
// Corners come out in OpenCV's pixel-centre convention (camera.h) and in tag-frame order.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

struct apriltag_family;
struct apriltag_detector;

namespace mrloc {

// The families this build knows: tag36h11, tag36h10, tag25h9, tag16h5, tagCircle21h7,
// tagCircle49h12, tagStandard41h12, tagStandard52h13, tagCustom48h12.
std::vector<std::string> TagFamilyNames();

// An apriltag family, owned. Throws UsageError for an unknown name.
class TagFamily {
 public:
  explicit TagFamily(const std::string& name);
  ~TagFamily();
  TagFamily(const TagFamily&) = delete;
  TagFamily& operator=(const TagFamily&) = delete;

  const std::string& name() const { return name_; }
  int num_codes() const;
  int width_at_border() const;  // cells across the square whose corners are detected
  int total_width() const;      // cells across the whole bitmap, quiet zone included
  // The printed tag, total_width² cells, one pixel per cell (0 black, 255 white); row 0 is the
  // top edge as the tag is read. Throws UsageError for an id outside [0, num_codes).
  cv::Mat Bitmap(int id) const;
  apriltag_family* get() const { return family_; }

 private:
  std::string name_;
  apriltag_family* family_ = nullptr;
  void (*destroy_)(apriltag_family*) = nullptr;
};

// The detector's options (apriltag_detector_t fields of the same meaning).
struct DetectorOptions {
  std::string family = "tag36h11";  // tag family, see TagFamilyNames()
  double decimate = 1.0;            // quad_decimate: detect quads on an image this many times smaller
  double blur_sigma = 0.0;          // quad_sigma: Gaussian blur before quad detection, pixels
  int threads = 1;                  // nthreads inside one detection
  bool refine_edges = true;         // refine_edges: snap quad edges to strong gradients
  double decode_sharpening = 0.25;  // decode_sharpening
  int max_hamming = 1;              // bit errors corrected when decoding (0..2)
  double min_decision_margin = 0.0; // drop detections with a lower decision margin

  void Validate() const;  // throws UsageError
};

// One detected tag.
struct TagDetection {
  int id = -1;
  int hamming = 0;
  double decision_margin = 0;
  // Corners in OpenCV pixel coordinates, in tag-frame order: the tag's (-s/2, s/2), (s/2, s/2),
  // (s/2, -s/2), (-s/2, -s/2), i.e. top-left, top-right, bottom-right, bottom-left as read.
  std::array<Eigen::Vector2d, 4> corners;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
};

// Not thread-safe: use one detector per thread.
class AprilTagDetector {
 public:
  explicit AprilTagDetector(const DetectorOptions& options);
  ~AprilTagDetector();
  AprilTagDetector(const AprilTagDetector&) = delete;
  AprilTagDetector& operator=(const AprilTagDetector&) = delete;

  // `image`: 8-bit grey (CV_8UC1) or BGR (converted). Detections sorted by id.
  std::vector<TagDetection> Detect(const cv::Mat& image) const;
  const TagFamily& family() const { return family_; }
  const DetectorOptions& options() const { return options_; }

 private:
  DetectorOptions options_;
  TagFamily family_;
  apriltag_detector* detector_ = nullptr;
};

}  // namespace mrloc
