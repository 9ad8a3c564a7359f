# mrloc::datasets: measurement-set and pose-file readers and writers, simulators.
add_library(mrloc_datasets
  io/covariance_io.cpp
  io/csv.cpp
  io/g2o_io.cpp
  io/trajectory_io.cpp
  io/image_list.cpp
  io/measurement_io.cpp
  io/outlier_io.cpp
  io/truth.cpp
  sim/outliers.cpp
  sim/simulator.cpp
  sim/vmf.cpp
  render/renderer.cpp
  odometry/diff_drive.cpp
  odometry/fusion.cpp
  sim/recorded_run.cpp
  adapters/mrclam.cpp
  adapters/mrclam_table.cpp
)
add_library(mrloc::datasets ALIAS mrloc_datasets)
target_link_libraries(mrloc_datasets PUBLIC mrloc::estimate mrloc::detect mrloc::calib opencv_core
                      PRIVATE opencv_imgproc opencv_calib3d opencv_imgcodecs mrloc_warnings)
mrloc_fuzz_coverage(io/covariance_io.cpp io/csv.cpp io/g2o_io.cpp io/trajectory_io.cpp io/image_list.cpp
                    io/measurement_io.cpp io/outlier_io.cpp io/truth.cpp odometry/diff_drive.cpp
                    adapters/mrclam.cpp adapters/mrclam_table.cpp)
