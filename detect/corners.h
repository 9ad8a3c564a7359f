// From a detection to pose-ready corners: sub-pixel edge refinement, then undistortion.
//
// apriltag's corners are 0.1–0.3 px off even in noise-free images (its edge refinement samples
// coarsely). mrloc re-fits each of the tag's four outer edges: along the edge it locates the
// mid-grey crossing of the intensity profile across the edge, undistorts those edge points, fits a
// line to them (total least squares) and intersects adjacent lines. Lines are straight in ideal
// pixels, so this also handles lens distortion exactly.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include <opencv2/core.hpp>

#include "detect/apriltag.h"
#include "detect/undistort.h"

namespace mrloc {

struct CornerRefineOptions {
  bool enabled = true;        // false: apriltag's corners, only undistorted
  double max_shift_px = 2.0;  // fall back to apriltag's corners if a refined one moves further
  double min_contrast = 12;   // grey levels between the dark and light side of an edge sample
  int min_edge_points = 4;    // per edge, else fall back
  void Validate() const;      // throws UsageError
};

// Sub-pixel points on one outer edge of a tag, undistorted.
struct EdgeSamples {
  std::vector<Eigen::Vector2d> ideal;  // on the edge from corner k to corner k+1, ideal pixels
  double whitening = 1.0;              // 1/‖Jᵀn‖: ideal-pixel normal distance → image pixels
};

// One tag as seen, ready for pose estimation.
struct TagObservation {
  int id = -1;
  std::array<Eigen::Vector2d, 4> ideal;       // corners in ideal pixels, tag-frame order
  std::array<Eigen::Matrix2d, 4> J_ideal_px;  // d ideal / d image pixel at each corner
  bool refined = false;                       // edge refinement succeeded
  std::array<EdgeSamples, 4> edges;           // when refined: edge k runs from corner k to k+1
  double decision_margin = 0;
  int hamming = 0;
};

TagObservation ObserveTag(const cv::Mat& grey, const TagDetection& detection,
                          const Undistorter& undistorter, const CornerRefineOptions& options);

}  // namespace mrloc
