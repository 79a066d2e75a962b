# A project outside swarmfuse that uses its installed CMake package: what a
# researcher writes to link a factor and the estimator (docs/library.md).
# Built by tests/consumer_test.sh against a temporary install prefix.
cmake_minimum_required(VERSION 3.18)
project(swarmfuse_consumer LANGUAGES CXX)

find_package(swarmfuse 0.1 REQUIRED)

add_executable(consumer consumer.cc)
target_link_libraries(consumer PRIVATE swarmfuse::factors swarmfuse::estimator)
