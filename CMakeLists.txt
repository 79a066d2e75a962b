cmake_minimum_required(VERSION 3.18)
project(swarmfuse VERSION 0.1.0 LANGUAGES C CXX)  # C: the idlc-generated DDS types

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
add_compile_options(-Wall -Wextra)

option(SWARMFUSE_BUILD_TESTS "Build the unit tests" ON)
option(SWARMFUSE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# The second CI pass (scripts/dev.sh test, docs/robustness.md): everything
# built with AddressSanitizer and UndefinedBehaviorSanitizer, any report fatal.
option(SWARMFUSE_SANITIZE "Build with -fsanitize=address,undefined" OFF)
# libFuzzer targets of every reader of outside input (tests/fuzz); needs clang.
option(SWARMFUSE_FUZZ "Build the libFuzzer targets (clang)" OFF)

if(SWARMFUSE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SWARMFUSE_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "SWARMFUSE_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++")
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
# Boost.Math (header-only): χ² quantiles of the estimator's innovation test.
find_package(Boost 1.74 REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # SHA-256 of provenance.json

if(SWARMFUSE_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  include(GoogleTest)
endif()
if(SWARMFUSE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# swarmfuse_test(<name> SOURCES <files...> LIBS <targets...> [LABELS <labels...>])
# Unit tests live next to the code they test (foo_test.cc beside foo.cc).
# LABELS no_sanitizer keeps a test out of the sanitizer pass (docs/robustness.md).
function(swarmfuse_test name)
  if(NOT SWARMFUSE_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} swarmfuse_testing GTest::gtest_main)
  set(props ENVIRONMENT "SWARMFUSE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  if(ARG_LABELS)
    list(APPEND props LABELS "${ARG_LABELS}")
  endif()
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES ${props}
    DISCOVERY_TIMEOUT 60)
endfunction()

if(SWARMFUSE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
# Modules, in dependency order. Each folder is one library target.
add_subdirectory(core)
add_subdirectory(factors)
add_subdirectory(marginalization)
add_subdirectory(io)
add_subdirectory(sim)
add_subdirectory(render)    # the synthetic camera (OSMesa)
add_subdirectory(frontend)  # images -> 3-D detections (OpenCV)
add_subdirectory(io/importers)
add_subdirectory(io/rosbag)
add_subdirectory(graph)
add_subdirectory(estimator)
add_subdirectory(eval)
add_subdirectory(eval/baselines)
add_subdirectory(transport)
if(SWARMFUSE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
add_subdirectory(apps)
if(SWARMFUSE_BUILD_TESTS)
  add_subdirectory(tests/fuzz)  # the fuzz checks' regression test; the fuzzers with SWARMFUSE_FUZZ
endif()

# Precompiled third-party headers for every target (SWARMFUSE_PCH).
include(cmake/Pch.cmake)

# install() and the swarmfuse CMake package (find_package(swarmfuse)).
include(cmake/Install.cmake)
