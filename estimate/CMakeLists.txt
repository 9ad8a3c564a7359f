# mrloc::estimate: Lie groups, the measurement graph, the estimator interface, the registry and
# the estimators. Depends on Eigen, and privately on mrpt-graphslam for estimators/mrpt.cpp, the
# one file that includes MRPT (docs/architecture.md). Every file pair in estimators/ is
# picked up by the glob, so adding an estimator needs no edit here.
file(GLOB MRLOC_ESTIMATOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/estimators/*.cpp)
add_library(mrloc_estimate
  common/chi_square.cpp
  common/fields.cpp
  common/temporary.cpp
  distributed/dcg.cpp
  distributed/gauss_jordan.cpp
  distributed/team.cpp
  estimator.cpp
  registry.cpp
  ${MRLOC_ESTIMATOR_SOURCES}
  graph/certified_graph.cpp
  graph/chordal.cpp
  graph/cost.cpp
  graph/epgo_cost.cpp
  graph/gate.cpp
  graph/graph.cpp
  graph/linearization.cpp
  graph/measurement.cpp
  graph/measurement_set.cpp
  graph/noise.cpp
  graph/pcm.cpp
  graph/project.cpp
  graph/variant.cpp
  lie/se3.cpp
  lie/so3.cpp
  solvers/arrow_solve.cpp
  solvers/certified.cpp
  solvers/epgo_levenberg_marquardt.cpp
  solvers/gradient_descent.cpp
  solvers/incremental_chain.cpp
  solvers/levenberg_marquardt.cpp
  solvers/robust.cpp
  solvers/sync_problem.cpp
)
add_library(mrloc::estimate ALIAS mrloc_estimate)
target_include_directories(mrloc_estimate PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mrloc_estimate PUBLIC Eigen3::Eigen PRIVATE mrloc_warnings mrpt::graphslam)
# What the fuzz targets reach: the option fields of every config section, and a read set's checks.
mrloc_fuzz_coverage(common/fields.cpp graph/measurement_set.cpp registry.cpp)
