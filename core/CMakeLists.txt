add_library(swarmfuse_core
  pose4.cc
)
target_include_directories(swarmfuse_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmfuse_core PUBLIC Eigen3::Eigen)
# The one version string (core/version.h), from project(... VERSION).
target_compile_definitions(swarmfuse_core PUBLIC SWARMFUSE_VERSION="${PROJECT_VERSION}")

swarmfuse_test(core_test SOURCES enum_names_test.cc pose4_test.cc LIBS swarmfuse_core)
