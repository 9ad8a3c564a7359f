cmake_minimum_required(VERSION 3.25)
project(mrloc VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Offline multi-robot collaborative localization pipeline")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MRLOC_BUILD_TESTS "Build the unit and CLI tests" ON)
option(MRLOC_BUILD_BENCH "Build the Google Benchmark programs in bench/" ON)
option(MRLOC_WERROR "Treat the project's own warnings as errors" OFF)
option(MRLOC_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MRLOC_BUILD_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only)" OFF)
option(MRLOC_WITH_MPI "Spread batch and reproduce over the ranks of mpirun when MPI is found" ON)

# ccache when installed (not required): a rebuild of unchanged units takes no compile time.
find_program(MRLOC_CCACHE ccache)
if(MRLOC_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${MRLOC_CCACHE})
endif()
# Only the shared libraries a binary uses (GCC on Debian does this by default, clang does not:
# without it every sanitized test process loaded MRPT's 300 libraries, 0.45 s a test).
add_link_options(LINKER:--as-needed)

# The sanitizer build (preset `sanitize`, docs/testing.md): every error aborts the test that hit it.
if(MRLOC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()
if(MRLOC_BUILD_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "MRLOC_BUILD_FUZZ needs clang (preset `sanitize` uses clang++-14)")
endif()
# mrloc_fuzz_coverage(source...): libFuzzer's coverage instrumentation for these sources of the
# calling directory's targets: the readers the fuzz targets reach (tests/fuzz/CMakeLists.txt),
# and only them. Instrumenting every unit made the numeric code the unit tests run 3x slower under
# the sanitizers and guided the fuzzer no better.
function(mrloc_fuzz_coverage)
  if(MRLOC_BUILD_FUZZ)
    set_property(SOURCE ${ARGN} APPEND PROPERTY COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
  endif()
endfunction()

# Dependencies: Debian 12 packages (scripts/install-deps.sh). Link through imported targets only,
# so that third-party headers are system includes and do not warn.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d imgcodecs)
find_package(apriltag REQUIRED)
find_package(mrpt-graphslam REQUIRED)  # estimate/estimators/mrpt.cpp only
# Optional: Open MPI (libopenmpi-dev) for `mpirun -np N mrloc batch` (pipeline/cluster.h).
# Without it the build is the same, with one rank.
if(MRLOC_WITH_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API only, from C++
  find_package(MPI COMPONENTS CXX)
endif()
set(MRLOC_HAVE_MPI ${MPI_CXX_FOUND})

# Warnings for the project's own targets. -Wno-restrict: GCC 12 reports false positives on
# std::string concatenation at -O3 (GCC bug 105329).
add_library(mrloc_warnings INTERFACE)
target_compile_options(mrloc_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>
                       $<$<BOOL:${MRLOC_WERROR}>:-Werror>)

add_subdirectory(estimate)
add_subdirectory(calib)
add_subdirectory(detect)
add_subdirectory(evaluate)
add_subdirectory(datasets)
add_subdirectory(pipeline)

if(MRLOC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(MRLOC_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(MRLOC_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
