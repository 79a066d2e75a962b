# The version and git commit this build is from (apps/build_info.h). The
# commit is read at every build, not at configure time; the header changes
# only when the commit or the tracked files' state does.
set(_swarmfuse_commit_h ${CMAKE_CURRENT_BINARY_DIR}/generated/build_commit.h)
add_custom_target(swarmfuse_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${_swarmfuse_commit_h}
    -P ${PROJECT_SOURCE_DIR}/cmake/GitCommit.cmake
  BYPRODUCTS ${_swarmfuse_commit_h}
  VERBATIM)
# provenance.json beside every results directory (apps/provenance.h).
add_library(swarmfuse_provenance build_info.cc provenance.cc)
add_dependencies(swarmfuse_provenance swarmfuse_git_commit)
target_include_directories(swarmfuse_provenance PUBLIC ${PROJECT_SOURCE_DIR}
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(swarmfuse_provenance PRIVATE SWARMFUSE_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
target_link_libraries(swarmfuse_provenance PUBLIC swarmfuse_core nlohmann_json::nlohmann_json
  PRIVATE swarmfuse_io OpenSSL::Crypto fmt::fmt)
swarmfuse_test(provenance_test SOURCES provenance_test.cc LIBS swarmfuse_provenance swarmfuse_io)

# Simulated logs with the visual frontend's detections (rendered images).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
add_library(swarmfuse_frontend_sim frontend_detections.cc frontend_scoring.cc)
target_include_directories(swarmfuse_frontend_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmfuse_frontend_sim PUBLIC swarmfuse_core swarmfuse_sim swarmfuse_frontend
  swarmfuse_render PRIVATE fmt::fmt ${OpenCV_LIBS})

# Shared by the subcommands, the benchmarks and the integration tests.
add_library(swarmfuse_app_support
  run_config.cc
  options_markdown.cc
  options_table.cc
  experiment.cc
  experiment_output.cc
  experiment_run.cc
  experiment_summary.cc
  fault_config.cc
)
target_include_directories(swarmfuse_app_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmfuse_app_support PUBLIC swarmfuse_estimator swarmfuse_eval swarmfuse_baselines swarmfuse_sim
  swarmfuse_frontend_sim swarmfuse_io yaml-cpp fmt::fmt)

# One drone's estimator as a process over DDS, and the swarm supervisor.
add_library(swarmfuse_node
  node.cc
  swarm.cc
  swarm_merge.cc
)
target_include_directories(swarmfuse_node PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmfuse_node PUBLIC swarmfuse_app_support swarmfuse_transport
  swarmfuse_eval swarmfuse_io fmt::fmt)

add_executable(swarmfuse
  swarmfuse.cc
  cmd_version.cc
  cmd_check.cc
  cmd_simulate.cc
  cmd_run.cc
  cmd_config.cc
  cmd_eval.cc
  cmd_demo.cc
  cmd_results.cc
  cmd_import.cc
  cmd_oracle_ranges.cc
  cmd_experiment.cc
  cmd_node.cc
  cmd_swarm.cc
  cmd_export.cc
  cmd_render.cc
  cmd_detect.cc
  cmd_frontend_eval.cc
)
# The visual frontend's files (camera.yaml, images.csv): docs/frontend.md.
add_library(swarmfuse_frontend_files frontend_files.cc)
target_include_directories(swarmfuse_frontend_files PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmfuse_frontend_files PUBLIC swarmfuse_core swarmfuse_frontend Eigen3::Eigen
  PRIVATE swarmfuse_io fmt::fmt)
swarmfuse_test(frontend_files_test SOURCES frontend_files_test.cc
  LIBS swarmfuse_frontend_files swarmfuse_io)
target_link_libraries(swarmfuse PRIVATE swarmfuse_render swarmfuse_frontend swarmfuse_frontend_files)

target_link_libraries(swarmfuse PRIVATE swarmfuse_provenance swarmfuse_node swarmfuse_app_support swarmfuse_importers swarmfuse_core swarmfuse_io swarmfuse_sim CLI11::CLI11 fmt::fmt Threads::Threads)
target_compile_definitions(swarmfuse PRIVATE SWARMFUSE_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")
if(SWARMFUSE_HAVE_ROSBAG)
  target_link_libraries(swarmfuse PRIVATE swarmfuse_rosbag)
  target_compile_definitions(swarmfuse PRIVATE SWARMFUSE_HAVE_ROSBAG)
endif()

swarmfuse_test(experiment_test SOURCES experiment_test.cc fault_experiment_test.cc
  LIBS swarmfuse_app_support)
swarmfuse_test(frontend_loop_test SOURCES frontend_loop_test.cc LIBS swarmfuse_app_support)
# About a minute of rendering: `long`, which the sanitizer pass skips.
swarmfuse_test(frontend_five_drone_test SOURCES frontend_five_drone_test.cc
  LIBS swarmfuse_app_support LABELS long)
swarmfuse_test(frontend_crossing_test SOURCES frontend_crossing_test.cc
  LIBS swarmfuse_app_support LABELS long)
if(SWARMFUSE_BUILD_TESTS)
  target_compile_definitions(frontend_crossing_test PRIVATE
    SWARMFUSE_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim/scenarios")
endif()
swarmfuse_test(run_config_test SOURCES run_config_test.cc options_table_test.cc
  LIBS swarmfuse_app_support)
swarmfuse_test(real_data_test SOURCES real_data_test.cc
  LIBS swarmfuse_app_support swarmfuse_importers)
if(TARGET real_data_test)  # absent with SWARMFUSE_BUILD_TESTS=OFF
  target_compile_definitions(real_data_test PRIVATE SWARMFUSE_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# Runs real node processes (this build's swarmfuse) over loopback DDS, and in
# network namespaces when root; each swarm on its own discovery tag. The
# swarms run alone (RUN_SERIAL): they are real-time, and any other test on
# the same two cores delays their solves and so their real-time estimates.
if(SWARMFUSE_BUILD_TESTS)
  add_executable(swarm_test swarm_test.cc)
  target_link_libraries(swarm_test PRIVATE swarmfuse_node swarmfuse_sim swarmfuse_io swarmfuse_testing
    GTest::gtest_main)
  add_dependencies(swarm_test swarmfuse dds_stranger)
  target_compile_definitions(swarm_test PRIVATE SWARMFUSE_BINARY="$<TARGET_FILE:swarmfuse>"
    DDS_STRANGER_BINARY="$<TARGET_FILE:dds_stranger>")
  # The tests that compare the nodes' real-time accuracy, loss or coverage
  # with the in-process figure carry the label `realtime`: instrumented, the
  # nodes fall behind their 100 Hz schedule (clock-skew rejections, late
  # solves), so the sanitizer pass skips them; the others run there too.
  set(realtime_tests "SwarmTest.NoLoss*:SwarmTest.LossOn*:SwarmTest.LossFrom*:SwarmTest.AKilled*:SwarmTest.SlowCompute*")
  foreach(kind realtime other)
    set(filter ${realtime_tests})
    set(labels realtime)
    if(kind STREQUAL other)
      set(filter "-${realtime_tests}")
      set(labels swarm)
    endif()
    gtest_discover_tests(swarm_test
      TEST_FILTER "${filter}"
      TEST_LIST swarm_${kind}_tests
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
      PROPERTIES ENVIRONMENT "SWARMFUSE_SOURCE_DIR=${PROJECT_SOURCE_DIR}" RUN_SERIAL TRUE
        TIMEOUT 120 LABELS ${labels}
      DISCOVERY_TIMEOUT 60)
  endforeach()
endif()

# Kills the CLI mid-write (docs/robustness.md): needs the swarmfuse binary.
swarmfuse_test(kill_test SOURCES kill_test.cc LIBS swarmfuse_app_support)
if(TARGET kill_test)
  add_dependencies(kill_test swarmfuse)
  target_compile_definitions(kill_test PRIVATE SWARMFUSE_BINARY="$<TARGET_FILE:swarmfuse>")
endif()
