# The swarmfuse CMake package: `cmake --install` puts the libraries of
# SWARMFUSE_EXPORTED_MODULES and their headers under the prefix, with
# swarmfuseConfig.cmake, so that another project can
#   find_package(swarmfuse 0.1 REQUIRED)
#   target_link_libraries(app PRIVATE swarmfuse::graph)
# (docs/library.md). In this tree the same names exist as aliases, for
# projects that add_subdirectory(swarmfuse).
#
# Kept here rather than in each module's CMakeLists: a module's targets keep
# their in-tree definitions, and this file sets what installing needs.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The math layers, in dependency order: pose algebra and ids, residuals,
# marginalization, the sliding-window graph and the estimator of one drone.
set(SWARMFUSE_EXPORTED_MODULES core factors marginalization graph estimator)
set(_swarmfuse_include ${CMAKE_INSTALL_INCLUDEDIR}/swarmfuse)
set(_swarmfuse_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/swarmfuse)

set(_swarmfuse_targets "")
foreach(module ${SWARMFUSE_EXPORTED_MODULES})
  set(target swarmfuse_${module})
  # Headers are included as "core/pose4.h": from the source root here, from
  # include/swarmfuse once installed.
  set_target_properties(${target} PROPERTIES
    EXPORT_NAME ${module}
    INTERFACE_INCLUDE_DIRECTORIES
      "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>;$<INSTALL_INTERFACE:${_swarmfuse_include}>")
  target_compile_features(${target} PUBLIC cxx_std_17)
  add_library(swarmfuse::${module} ALIAS ${target})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${module}/ DESTINATION ${_swarmfuse_include}/${module}
    FILES_MATCHING PATTERN "*.h"
    PATTERN "*_test.h" EXCLUDE PATTERN "*test_util.h" EXCLUDE)
  list(APPEND _swarmfuse_targets ${target})
endforeach()

install(TARGETS ${_swarmfuse_targets} EXPORT swarmfuseTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT swarmfuseTargets NAMESPACE swarmfuse:: DESTINATION ${_swarmfuse_cmake_dir})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/swarmfuseConfig.cmake.in
  ${PROJECT_BINARY_DIR}/swarmfuseConfig.cmake INSTALL_DESTINATION ${_swarmfuse_cmake_dir})
# 0.x: a minor version may break the interface.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/swarmfuseConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/swarmfuseConfig.cmake
  ${PROJECT_BINARY_DIR}/swarmfuseConfigVersion.cmake DESTINATION ${_swarmfuse_cmake_dir})
