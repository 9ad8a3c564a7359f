# Unit tests, golden data and CLI smoke tests. tests/<module>/test_<unit>.cpp; data in tests/data.
add_library(mrloc_test_util INTERFACE)
target_include_directories(mrloc_test_util INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(mrloc_test_util INTERFACE
  MRLOC_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  MRLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MRLOC_BINARY="$<TARGET_FILE:mrloc>")

function(mrloc_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE mrloc::pipeline mrloc_test_util GTest::gtest_main
                        mrloc_warnings)
  add_dependencies(${name} mrloc)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

mrloc_test(test_lie lie/test_lie.cpp)
mrloc_test(test_estimate estimate/test_graph.cpp estimate/test_dr.cpp estimate/test_project.cpp
           estimate/test_cost.cpp estimate/test_solvers.cpp estimate/test_rpgo_drpgo.cpp
           estimate/test_landmarks.cpp)
mrloc_test(test_datasets datasets/test_measurement_io.cpp datasets/test_sim.cpp datasets/test_vmf.cpp
           datasets/test_renderer.cpp datasets/test_odometry.cpp datasets/test_mrclam.cpp)
target_link_libraries(test_datasets PRIVATE opencv_imgproc opencv_calib3d)
mrloc_test(test_evaluate evaluate/test_errors.cpp evaluate/test_bootstrap.cpp evaluate/test_plot.cpp)
target_link_libraries(test_evaluate PRIVATE opencv_imgcodecs)
mrloc_test(test_pipeline pipeline/test_cli.cpp pipeline/test_config.cpp pipeline/test_batch.cpp
           pipeline/test_reproduce.cpp pipeline/test_image_cli.cpp pipeline/test_process.cpp
           pipeline/test_golden.cpp)
target_link_libraries(test_pipeline PRIVATE opencv_imgcodecs)
mrloc_test(test_detect detect/test_apriltag.cpp detect/test_target_pose.cpp detect/test_overhead.cpp)
mrloc_test(test_calib calib/test_intrinsics.cpp calib/test_camera_io.cpp)
