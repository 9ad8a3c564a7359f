# Unit tests, golden data and CLI smoke tests. tests/<module>/test_<unit>.cpp; data in tests/data.
# A module's unit tests link only that module (and the modules that make their fixtures: the
# simulator and renderer of datasets/); only tests/pipeline/ links mrloc::pipeline or runs the
# mrloc binary.
add_library(mrloc_test_util INTERFACE)
target_include_directories(mrloc_test_util INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(mrloc_test_util INTERFACE
  MRLOC_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  MRLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Every test has exactly one tier, its ctest label (docs/testing.md, "Tiers"):
#   unit   a library function against independent truth, well under 1 s in Release;
#   cli    the mrloc binary end to end on small inputs;
#   study  a long end-to-end check (a whole-dataset chain, a Monte Carlo study, the golden of a long
#          run), which says in a comment what bug it protects against; scripts/test.sh runs it in
#          Release, the sanitizer pass does not;
#   fuzz   the libFuzzer targets (tests/fuzz, sanitize preset).
# A test executable has the tier unit or cli; a test in it is study when its name says so: its
# suite ends in Study (TEST(ChainStudy, X)) or its instantiation is named Study
# (INSTANTIATE_TEST_SUITE_P(Study, Chain, ...)). A parameter is the size knob that runs one test
# body at a study size and, in another instantiation, at a unit size that the sanitizers run.
# Timeouts are the budget: 60 s a test in Release, 120 s under the sanitizers. The test
# tiers.EveryTestHasOneTier fails when any test, however added, lacks a tier or has two.
set(MRLOC_STUDY_TESTS "Study/*:*Study.*")
if(MRLOC_SANITIZE)
  set(MRLOC_TEST_TIMEOUT 120)
else()
  set(MRLOC_TEST_TIMEOUT 60)
endif()

# mrloc_test(NAME TIER unit|cli LIBS lib... SOURCES file...)
function(mrloc_test name)
  cmake_parse_arguments(T "" "TIER" "LIBS;SOURCES" ${ARGN})
  if(NOT T_TIER MATCHES "^(unit|cli)$")
    message(FATAL_ERROR "mrloc_test(${name}): TIER must be unit or cli (study tests are named *Study)")
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} mrloc_test_util GTest::gtest_main mrloc_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${MRLOC_STUDY_TESTS}"
                       PROPERTIES LABELS ${T_TIER} TIMEOUT ${MRLOC_TEST_TIMEOUT})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${MRLOC_STUDY_TESTS}"
                       PROPERTIES LABELS study TIMEOUT ${MRLOC_TEST_TIMEOUT})
endfunction()

add_test(NAME tiers.EveryTestHasOneTier
         COMMAND ${CMAKE_COMMAND} -DCTEST=${CMAKE_CTEST_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_tiers.cmake)
set_tests_properties(tiers.EveryTestHasOneTier PROPERTIES LABELS unit TIMEOUT ${MRLOC_TEST_TIMEOUT})

mrloc_test(test_lie TIER unit LIBS mrloc::estimate SOURCES lie/test_lie.cpp)
mrloc_test(test_estimate TIER unit LIBS mrloc::estimate mrloc::datasets mrloc::evaluate
           SOURCES estimate/test_graph.cpp estimate/test_dr.cpp estimate/test_project.cpp
           estimate/test_cost.cpp estimate/test_linearization.cpp estimate/test_solvers.cpp
           estimate/test_rpgo_drpgo.cpp estimate/test_landmarks.cpp estimate/test_registry.cpp
           estimate/test_noise.cpp estimate/test_weighting.cpp estimate/test_epgo.cpp
           estimate/test_iekf.cpp estimate/test_mrpt.cpp estimate/test_dcg.cpp
           estimate/test_gauss_jordan.cpp estimate/test_dmap.cpp estimate/test_ekf.cpp
           estimate/test_incremental_chain.cpp estimate/test_robust.cpp
           estimate/test_robust_epgo.cpp estimate/test_pcm.cpp
           estimate/test_ci_ekf.cpp estimate/test_sci_ekf.cpp estimate/test_cc_ekf.cpp estimate/test_drpgo_cov.cpp
           estimate/test_chordal.cpp estimate/test_certified.cpp estimate/test_arrow_solve.cpp)
mrloc_test(test_datasets TIER unit LIBS mrloc::datasets opencv_imgproc opencv_calib3d
           SOURCES datasets/test_measurement_io.cpp datasets/test_sim.cpp datasets/test_vmf.cpp
           datasets/test_renderer.cpp datasets/test_odometry.cpp datasets/test_mrclam.cpp
           datasets/test_fusion.cpp datasets/test_covariance_io.cpp datasets/test_outliers.cpp
           datasets/test_g2o_io.cpp datasets/test_trajectory_io.cpp)
mrloc_test(test_evaluate TIER unit LIBS mrloc::evaluate mrloc::datasets opencv_imgcodecs
           SOURCES evaluate/test_errors.cpp evaluate/test_bootstrap.cpp evaluate/test_plot.cpp evaluate/test_alignment.cpp
           evaluate/test_tables.cpp evaluate/test_consistency.cpp evaluate/test_crlb.cpp)
mrloc_test(test_detect TIER unit LIBS mrloc::detect mrloc::datasets
           SOURCES detect/test_apriltag.cpp detect/test_target_pose.cpp detect/test_overhead.cpp)
mrloc_test(test_calib TIER unit LIBS mrloc::calib mrloc::detect mrloc::datasets
           SOURCES calib/test_intrinsics.cpp calib/test_camera_io.cpp)
mrloc_test(test_pipeline TIER unit LIBS mrloc::pipeline
           SOURCES pipeline/test_counts.cpp pipeline/test_noise_calibration.cpp
           pipeline/test_reproduce.cpp pipeline/test_stage.cpp)
# test_config.cpp is here for its one test that runs the binary on every estimator's options.
mrloc_test(test_cli TIER cli LIBS mrloc::pipeline opencv_imgcodecs
           SOURCES pipeline/test_cli.cpp pipeline/test_config.cpp pipeline/test_batch.cpp pipeline/test_image_cli.cpp
           pipeline/test_process.cpp pipeline/test_golden.cpp pipeline/test_module_cli.cpp
           pipeline/test_rejection.cpp pipeline/test_interrupt.cpp pipeline/test_exchange_cli.cpp
           pipeline/test_certified_cli.cpp)
target_compile_definitions(test_cli PRIVATE MRLOC_BINARY="$<TARGET_FILE:mrloc>")
if(MRLOC_HAVE_MPI)  # mpirun -np 3 against one process (pipeline/cluster.h)
  mrloc_test(test_mpi TIER cli LIBS mrloc::datasets SOURCES pipeline/test_mpi.cpp)
  target_compile_definitions(test_mpi PRIVATE MRLOC_BINARY="$<TARGET_FILE:mrloc>" MRLOC_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(test_mpi mrloc)
endif()
add_dependencies(test_cli mrloc)
