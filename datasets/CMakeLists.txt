# mrloc::datasets: measurement-set and pose-file readers and writers, simulators.
add_library(mrloc_datasets
  io/csv.cpp
  io/measurement_io.cpp
  sim/simulator.cpp
  sim/vmf.cpp
)
add_library(mrloc::datasets ALIAS mrloc_datasets)
target_link_libraries(mrloc_datasets PUBLIC mrloc::estimate PRIVATE mrloc_warnings)
