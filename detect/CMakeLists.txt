# mrloc::detect: AprilTag wrapper, tag and target pose with covariance, overhead ground truth.
# Uses estimate (types), OpenCV and apriltag (architecture.md).
add_library(mrloc_detect
  apriltag.cpp
  corners.cpp
  overhead.cpp
  target_pose.cpp
  undistort.cpp
)
add_library(mrloc::detect ALIAS mrloc_detect)
target_link_libraries(mrloc_detect
  PUBLIC mrloc::estimate opencv_core
  PRIVATE opencv_imgproc opencv_calib3d apriltag::apriltag apriltag::apriltag-utils mrloc_warnings)
