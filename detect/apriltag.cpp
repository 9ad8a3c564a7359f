#include "detect/apriltag.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/common/image_u8.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>
}

#include "estimate/common/check.h"
#include "estimate/common/error.h"

namespace mrloc {
namespace {

struct FamilyEntry {
  const char* name;
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};
constexpr FamilyEntry kFamilies[] = {
    {"tag36h11", tag36h11_create, tag36h11_destroy},
    {"tag36h10", tag36h10_create, tag36h10_destroy},
    {"tag25h9", tag25h9_create, tag25h9_destroy},
    {"tag16h5", tag16h5_create, tag16h5_destroy},
    {"tagCircle21h7", tagCircle21h7_create, tagCircle21h7_destroy},
    {"tagCircle49h12", tagCircle49h12_create, tagCircle49h12_destroy},
    {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
    {"tagStandard52h13", tagStandard52h13_create, tagStandard52h13_destroy},
    {"tagCustom48h12", tagCustom48h12_create, tagCustom48h12_destroy},
};

struct ImageU8Deleter {
  void operator()(image_u8_t* im) const { image_u8_destroy(im); }
};
struct DetectionsDeleter {
  void operator()(zarray_t* z) const { apriltag_detections_destroy(z); }
};

// apriltag's ideal tag has corners (-1,1), (1,1), (1,-1), (-1,-1) with y along bitmap rows, so
// p[0..3] are bottom-left, bottom-right, top-right, top-left as read; mrloc's order is
// top-left, top-right, bottom-right, bottom-left (tests/detect/test_apriltag.cpp checks both).
constexpr int kFromApriltagCorner[4] = {3, 2, 1, 0};
// apriltag puts pixel centres at half-integers; OpenCV at integers (checked in the same test).
constexpr double kPixelCentreShift = -0.5;

}  // namespace

std::vector<std::string> TagFamilyNames() {
  std::vector<std::string> names;
  for (const auto& f : kFamilies) names.emplace_back(f.name);
  return names;
}

TagFamily::TagFamily(const std::string& name) : name_(name) {
  for (const auto& f : kFamilies) {
    if (name == f.name) {
      family_ = f.create();
      destroy_ = f.destroy;
      return;
    }
  }
  std::string known;
  for (const auto& n : TagFamilyNames()) known += (known.empty() ? "" : ", ") + n;
  throw UsageError("unknown tag family '" + name + "' (known: " + known + ")");
}

TagFamily::~TagFamily() {
  if (family_) destroy_(family_);
}

int TagFamily::num_codes() const { return static_cast<int>(family_->ncodes); }
int TagFamily::width_at_border() const { return family_->width_at_border; }
int TagFamily::total_width() const { return family_->total_width; }

cv::Mat TagFamily::Bitmap(int id) const {
  if (id < 0 || id >= num_codes())
    throw UsageError("tag id " + std::to_string(id) + " is outside family " + name_ + " (0.." +
                     std::to_string(num_codes() - 1) + ")");
  std::unique_ptr<image_u8_t, ImageU8Deleter> im(apriltag_to_image(family_, id));
  MRLOC_CHECK(im && im->width == total_width() && im->height == total_width(), name_);
  cv::Mat out(im->height, im->width, CV_8UC1);
  for (int r = 0; r < im->height; ++r)
    for (int c = 0; c < im->width; ++c) out.at<uint8_t>(r, c) = im->buf[r * im->stride + c];
  return out;
}

void DetectorOptions::Validate() const {
  TagFamily check(family);  // throws for an unknown name
  if (!(decimate >= 1.0)) throw UsageError("detector decimate must be >= 1");
  if (!(blur_sigma >= 0.0)) throw UsageError("detector blur_sigma must be >= 0");
  if (threads < 1) throw UsageError("detector threads must be >= 1");
  if (max_hamming < 0 || max_hamming > 2) throw UsageError("detector max_hamming must be 0, 1 or 2");
  if (!(decode_sharpening >= 0.0)) throw UsageError("detector decode_sharpening must be >= 0");
  if (!(min_decision_margin >= 0.0)) throw UsageError("detector min_decision_margin must be >= 0");
}

AprilTagDetector::AprilTagDetector(const DetectorOptions& options)
    : options_(options), family_(options.family) {
  options_.Validate();
  detector_ = apriltag_detector_create();
  MRLOC_CHECK(detector_ != nullptr, "apriltag_detector_create");
  apriltag_detector_add_family_bits(detector_, family_.get(), options_.max_hamming);
  detector_->quad_decimate = static_cast<float>(options_.decimate);
  detector_->quad_sigma = static_cast<float>(options_.blur_sigma);
  detector_->nthreads = options_.threads;
  detector_->refine_edges = options_.refine_edges;
  detector_->decode_sharpening = options_.decode_sharpening;
}

AprilTagDetector::~AprilTagDetector() {
  if (detector_) apriltag_detector_destroy(detector_);
}

std::vector<TagDetection> AprilTagDetector::Detect(const cv::Mat& image) const {
  cv::Mat grey;
  if (image.type() == CV_8UC1) {
    grey = image.isContinuous() ? image : image.clone();
  } else if (image.type() == CV_8UC3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else if (image.type() == CV_8UC4) {
    cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
  } else {
    throw UsageError("AprilTagDetector: expected an 8-bit grey or colour image");
  }
  image_u8_t im{grey.cols, grey.rows, static_cast<int32_t>(grey.step[0]), grey.data};
  std::unique_ptr<zarray_t, DetectionsDeleter> dets(apriltag_detector_detect(detector_, &im));
  std::vector<TagDetection> out;
  for (int i = 0; i < zarray_size(dets.get()); ++i) {
    apriltag_detection_t* d = nullptr;
    zarray_get(dets.get(), i, &d);
    if (d->decision_margin < options_.min_decision_margin) continue;
    TagDetection t;
    t.id = d->id;
    t.hamming = d->hamming;
    t.decision_margin = d->decision_margin;
    for (int k = 0; k < 4; ++k) {
      const int a = kFromApriltagCorner[k];
      t.corners[k] = Eigen::Vector2d(d->p[a][0] + kPixelCentreShift, d->p[a][1] + kPixelCentreShift);
    }
    t.centre = Eigen::Vector2d(d->c[0] + kPixelCentreShift, d->c[1] + kPixelCentreShift);
    out.push_back(t);
  }
  std::sort(out.begin(), out.end(), [](const TagDetection& a, const TagDetection& b) {
    return a.id != b.id ? a.id < b.id : a.decision_margin > b.decision_margin;
  });
  return out;
}

}  // namespace mrloc
