# mrloc::evaluate: error definitions, ensemble statistics, tables.
add_library(mrloc_evaluate bootstrap.cpp errors.cpp)
add_library(mrloc::evaluate ALIAS mrloc_evaluate)
target_link_libraries(mrloc_evaluate PUBLIC mrloc::estimate PRIVATE mrloc_warnings)
