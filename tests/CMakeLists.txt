# Shared test helpers. Unit tests live next to the code they test; tests
# that join modules (simulator + estimator + eval) live here.
add_library(swarmfuse_testing INTERFACE)
target_include_directories(swarmfuse_testing INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmfuse_testing INTERFACE Ceres::ceres Eigen3::Eigen GTest::gtest)

swarmfuse_test(end_to_end_test SOURCES end_to_end/estimator_end_to_end_test.cc
  LIBS swarmfuse_estimator swarmfuse_sim swarmfuse_eval)
target_compile_definitions(end_to_end_test PRIVATE
  SWARMFUSE_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim/scenarios")

# Executes notebooks/strategies.ipynb on a tiny experiment (skips without Debian's jupyter stack).
add_test(NAME notebook_strategies
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/notebook_test.sh $<TARGET_FILE:swarmfuse>)
set_tests_properties(notebook_strategies PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# The outputs users' tools read (docs/eval.md "Export for evo", docs/rosbag.md):
# export files checked against eval by an independent reader, and a ROS bag
# written by ROS's Python library imported back.
add_test(NAME outputs_export_evo
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/outputs_test.sh export $<TARGET_FILE:swarmfuse>)
add_test(NAME outputs_rosbag_roundtrip
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/outputs_test.sh rosbag $<TARGET_FILE:swarmfuse>)
set_tests_properties(outputs_export_evo outputs_rosbag_roundtrip PROPERTIES
  SKIP_RETURN_CODE 77 TIMEOUT 300)

# `swarmfuse --version`: the project version and the git commit of the source tree.
add_test(NAME version_command
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/version_test.sh $<TARGET_FILE:swarmfuse>
    ${PROJECT_VERSION})

# `swarmfuse results` on 40 s of one MURP trial, two drift seeds (skips without the data).
add_test(NAME results_command
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/results_test.sh $<TARGET_FILE:swarmfuse>)
set_tests_properties(results_command PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# `swarmfuse oracle-ranges` on a simulated log: exact and inliers copies, and the refusals.
add_test(NAME oracle_ranges_command
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/oracle_ranges_test.sh $<TARGET_FILE:swarmfuse>)
set_tests_properties(oracle_ranges_command PROPERTIES TIMEOUT 120)

# The installed CMake package, used by a project outside this tree (tests/consumer).
add_test(NAME cmake_package_consumer
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/consumer_test.sh ${PROJECT_BINARY_DIR} ${CMAKE_GENERATOR}
    ${CMAKE_CXX_COMPILER} "$<$<BOOL:${SWARMFUSE_SANITIZE}>:-fsanitize=address,undefined>")
set_tests_properties(cmake_package_consumer PROPERTIES TIMEOUT 600)

# The script tests drive the swarmfuse CLI (label `cli`); both passes run them.
set_tests_properties(notebook_strategies outputs_export_evo outputs_rosbag_roundtrip
  version_command results_command oracle_ranges_command cmake_package_consumer
  PROPERTIES LABELS cli)
