# mrloc::pipeline: the command functions, config loading, progress; and the `mrloc` binary.
add_library(mrloc_pipeline batch.cpp batch_figures.cpp calibrate_command.cpp commands.cpp config.cpp counts.cpp detect_command.cpp noise_command.cpp exchange_command.cpp cluster.cpp process.cpp rejection.cpp sweep_table.cpp
  progress.cpp reproduce.cpp run_config.cpp stage.cpp worker_pool.cpp yaml_fields.cpp
  stages/check.cpp stages/detect.cpp stages/estimates.cpp stages/measurements.cpp stages/odometry.cpp
  stages/report.cpp stages/truth.cpp)
target_compile_definitions(mrloc_pipeline PRIVATE MRLOC_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
add_library(mrloc::pipeline ALIAS mrloc_pipeline)
if(MRLOC_HAVE_MPI)
  target_link_libraries(mrloc_pipeline PRIVATE MPI::MPI_CXX)
  set_source_files_properties(cluster.cpp PROPERTIES COMPILE_DEFINITIONS MRLOC_HAVE_MPI)
endif()
target_link_libraries(mrloc_pipeline
  PUBLIC mrloc::estimate mrloc::evaluate mrloc::datasets mrloc::calib mrloc::detect
  PRIVATE yaml-cpp opencv_imgcodecs mrloc_warnings)
mrloc_fuzz_coverage(config.cpp run_config.cpp yaml_fields.cpp)

add_executable(mrloc main.cpp interrupt.cpp)
target_link_libraries(mrloc PRIVATE mrloc::pipeline CLI11::CLI11 mrloc_warnings)
