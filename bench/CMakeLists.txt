# Google Benchmark programs: speed targets live here, never in unit tests.
add_executable(bench_io bench_io.cpp)
target_link_libraries(bench_io PRIVATE mrloc::pipeline benchmark::benchmark_main mrloc_warnings)

add_executable(bench_estimators bench_estimators.cpp)
target_link_libraries(bench_estimators PRIVATE mrloc::estimate mrloc::datasets benchmark::benchmark_main
                      mrloc_warnings)

add_executable(bench_study bench_study.cpp)
target_link_libraries(bench_study PRIVATE mrloc::pipeline benchmark::benchmark_main mrloc_warnings)
target_compile_definitions(bench_study PRIVATE MRLOC_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")

add_executable(bench_detect bench_detect.cpp)
target_link_libraries(bench_detect PRIVATE mrloc::pipeline benchmark::benchmark_main mrloc_warnings)
target_compile_definitions(bench_detect PRIVATE MRLOC_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")

add_executable(bench_certified bench_certified.cpp)
target_link_libraries(bench_certified PRIVATE mrloc::estimate mrloc::datasets benchmark::benchmark_main mrloc_warnings)
# Ceres (libceres-dev, optional): the reference timings in the same run.
find_package(Ceres QUIET)
if(Ceres_FOUND)
  target_link_libraries(bench_certified PRIVATE Ceres::ceres)
  target_compile_definitions(bench_certified PRIVATE MRLOC_HAVE_CERES)
endif()

