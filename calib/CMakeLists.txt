# mrloc::calib: intrinsic calibration, calibration file formats (cameras, target map, overhead).
# Uses estimate (types) and OpenCV (architecture.md).
add_library(mrloc_calib camera_io.cpp intrinsics.cpp)
add_library(mrloc::calib ALIAS mrloc_calib)
target_link_libraries(mrloc_calib PUBLIC mrloc::estimate opencv_core
                      PRIVATE opencv_imgproc opencv_calib3d yaml-cpp mrloc_warnings)
mrloc_fuzz_coverage(camera_io.cpp)
