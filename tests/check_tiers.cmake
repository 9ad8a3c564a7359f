# tiers.EveryTestHasOneTier (tests/CMakeLists.txt): every test of the build directory BUILD_DIR has
# exactly one of the labels unit, cli, study and fuzz. Run by ctest as
# cmake -DCTEST=ctest -DBUILD_DIR=dir -P check_tiers.cmake.
function(count_tests out)
  execute_process(COMMAND ${CTEST} -N ${ARGN} WORKING_DIRECTORY ${BUILD_DIR}
                  OUTPUT_VARIABLE text RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0 OR NOT text MATCHES "Total Tests: ([0-9]+)")
    message(FATAL_ERROR "ctest -N ${ARGN} failed in ${BUILD_DIR}:\n${text}")
  endif()
  set(${out} ${CMAKE_MATCH_1} PARENT_SCOPE)
endfunction()

count_tests(all)
set(sum 0)
foreach(tier unit cli study fuzz)
  count_tests(n -L "^${tier}$")
  math(EXPR sum "${sum} + ${n}")
  message(STATUS "${tier}: ${n}")
endforeach()
count_tests(some -L "^(unit|cli|study|fuzz)$")
if(NOT some EQUAL all)
  math(EXPR missing "${all} - ${some}")
  execute_process(COMMAND ${CTEST} -N -LE "^(unit|cli|study|fuzz)$" WORKING_DIRECTORY ${BUILD_DIR}
                  OUTPUT_VARIABLE list)
  message(FATAL_ERROR "${missing} of ${all} tests have no tier label (unit, cli, study, fuzz):\n${list}")
endif()
if(NOT sum EQUAL all)
  message(FATAL_ERROR "some of the ${all} tests carry two tier labels (the tiers add up to ${sum})")
endif()
message(STATUS "all ${all} tests have one tier")
