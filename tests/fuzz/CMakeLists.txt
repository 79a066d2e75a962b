# The reader contract (docs/robustness.md): checks shared by the libFuzzer
# targets and by the regression test that replays their seeds and crashes.
add_library(swarmfuse_fuzz_checks fuzz_checks.cc importer_checks.cc log_template.cc)
target_include_directories(swarmfuse_fuzz_checks PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmfuse_fuzz_checks
  PUBLIC swarmfuse_app_support swarmfuse_importers swarmfuse_io swarmfuse_sim yaml-cpp fmt::fmt)

swarmfuse_test(fuzz_regression_test SOURCES fuzz_regression_test.cc LIBS swarmfuse_fuzz_checks)

if(NOT SWARMFUSE_FUZZ)
  return()
endif()

# Coverage feedback for the parsing code only; the math stays uninstrumented
# (it is not what the inputs steer, and it would slow the sanitizer pass).
foreach(lib swarmfuse_io swarmfuse_importers swarmfuse_sim swarmfuse_app_support
            swarmfuse_fuzz_checks)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()

# One executable per target: fuzz_<name>. `fuzz_smoke` tests run each for
# SWARMFUSE_FUZZ_SMOKE_S seconds from its seed corpus (scripts/dev.sh test).
set(SWARMFUSE_FUZZ_SMOKE_S 30 CACHE STRING "Seconds each fuzz target runs in the smoke test")
# A fixed libFuzzer seed: CI's smoke run takes the same mutation path each
# time (how far it gets depends on the machine's speed); fuzzing campaigns by
# hand (run_fuzzer.sh) draw a random seed.
set(SWARMFUSE_FUZZ_SMOKE_SEED 1 CACHE STRING "libFuzzer -seed of the smoke test")
set(targets log_vio log_uwb log_detections log_groundtruth log_meta scenario_yaml run_config
            experiment_config import_miluv import_murp import_mrclam)
foreach(t ${targets})
  add_executable(fuzz_${t} fuzz_main.cc)
  target_compile_definitions(fuzz_${t} PRIVATE SWARMFUSE_FUZZ_TARGET="${t}")
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${t} PRIVATE swarmfuse_fuzz_checks)
  add_test(NAME fuzz_smoke_${t}
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/fuzz/run_fuzzer.sh $<TARGET_FILE:fuzz_${t}>
            ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/${t} ${CMAKE_BINARY_DIR}/fuzz/${t}
            ${SWARMFUSE_FUZZ_SMOKE_S} -seed=${SWARMFUSE_FUZZ_SMOKE_SEED})
  set_tests_properties(fuzz_smoke_${t} PROPERTIES LABELS fuzz_smoke TIMEOUT 600)
endforeach()
