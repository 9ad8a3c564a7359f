# mrloc::estimate: Lie groups, the measurement graph, the estimator interface and estimators.
# Depends on Eigen only (architecture.md).
add_library(mrloc_estimate
  estimator.cpp
  estimators/dr.cpp
  estimators/drpgo.cpp
  estimators/local_graph.cpp
  estimators/rpgo.cpp
  graph/cost.cpp
  graph/gate.cpp
  graph/graph.cpp
  graph/measurement.cpp
  graph/measurement_set.cpp
  graph/project.cpp
  lie/se3.cpp
  lie/so3.cpp
  solvers/gradient_descent.cpp
  solvers/levenberg_marquardt.cpp
)
add_library(mrloc::estimate ALIAS mrloc_estimate)
target_include_directories(mrloc_estimate PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mrloc_estimate PUBLIC Eigen3::Eigen PRIVATE mrloc_warnings)
