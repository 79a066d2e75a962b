# Shared by the subcommands, the benchmarks and the integration tests.
add_library(swarmfuse_app_support
  run_config.cc
  experiment.cc
  experiment_output.cc
  experiment_run.cc
  experiment_summary.cc
  fault_config.cc
)
target_include_directories(swarmfuse_app_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmfuse_app_support PUBLIC swarmfuse_graph swarmfuse_eval swarmfuse_baselines swarmfuse_sim
  swarmfuse_io yaml-cpp fmt::fmt)

add_executable(swarmfuse
  swarmfuse.cc
  cmd_version.cc
  cmd_check.cc
  cmd_simulate.cc
  cmd_run.cc
  cmd_eval.cc
  cmd_demo.cc
  cmd_results.cc
  cmd_import.cc
  cmd_experiment.cc
)
target_link_libraries(swarmfuse PRIVATE swarmfuse_app_support swarmfuse_importers swarmfuse_core swarmfuse_io swarmfuse_sim CLI11::CLI11 fmt::fmt Threads::Threads)
target_compile_definitions(swarmfuse PRIVATE SWARMFUSE_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")

swarmfuse_test(experiment_test SOURCES experiment_test.cc fault_experiment_test.cc
  LIBS swarmfuse_app_support)
swarmfuse_test(run_config_test SOURCES run_config_test.cc LIBS swarmfuse_app_support)
# Kills the CLI mid-write (docs/robustness.md): needs the swarmfuse binary.
swarmfuse_test(kill_test SOURCES kill_test.cc LIBS swarmfuse_app_support)
if(TARGET kill_test)
  add_dependencies(kill_test swarmfuse)
  target_compile_definitions(kill_test PRIVATE SWARMFUSE_BINARY="$<TARGET_FILE:swarmfuse>")
endif()
