# libFuzzer targets, one per reader of outside input (docs/testing.md, "Fuzzing"). Built by the
# `sanitize` preset (clang-14, ASan + UBSan). Each target's seed corpus is corpus/<target>/, made
# from tests/data by make_corpus.py. ctest runs each briefly on its corpus (fuzz_brief.sh);
# scripts/fuzz.sh runs them for as long as asked.
add_library(mrloc_fuzz_util STATIC fuzz_util.cpp)
target_include_directories(mrloc_fuzz_util PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mrloc_fuzz_util PUBLIC mrloc::estimate PRIVATE mrloc_warnings)
# The harnesses are instrumented for coverage like the readers they call (mrloc_fuzz_coverage).
target_compile_options(mrloc_fuzz_util PUBLIC -fsanitize=fuzzer-no-link)

set(MRLOC_FUZZ_TARGETS
  measurement_set=mrloc::datasets
  estimates=mrloc::datasets
  config=mrloc::pipeline
  run=mrloc::pipeline
  camera=mrloc::calib
  targets=mrloc::datasets
  overhead=mrloc::datasets
  image_list=mrloc::datasets
  mrclam=mrloc::datasets
  g2o=mrloc::datasets)
set(MRLOC_FUZZ_SECONDS 20 CACHE STRING "Seconds each fuzz target runs under ctest")
math(EXPR MRLOC_FUZZ_TIMEOUT "${MRLOC_FUZZ_SECONDS} + 100")  # the corpus replay, then the fuzzing
foreach(entry IN LISTS MRLOC_FUZZ_TARGETS)
  string(REPLACE "=" ";" parts "${entry}")
  list(GET parts 0 name)
  list(GET parts 1 lib)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE mrloc_fuzz_util ${lib} mrloc_warnings)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  if(MRLOC_BUILD_TESTS)
    add_test(NAME fuzz.${name}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_brief.sh $<TARGET_FILE:fuzz_${name}>
                     ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${MRLOC_FUZZ_SECONDS})
    set_tests_properties(fuzz.${name} PROPERTIES TIMEOUT ${MRLOC_FUZZ_TIMEOUT} LABELS fuzz)
  endif()
endforeach()
