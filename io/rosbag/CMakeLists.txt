# rosbag module: ROS 1 bags in and out (docs/rosbag.md). Debian 12 ships ROS 1
# Noetic's bag and message libraries (scripts/install-deps.sh); they are found
# by name, not through their CMake configs (which break under a non-system
# Python). Without them the module is off and `import rosbag` / `export
# --format rosbag` say so.
# With SWARMFUSE_REQUIRE_ROSBAG a missing library is a configure error (CI sets it).
option(SWARMFUSE_REQUIRE_ROSBAG "Fail when the ROS 1 bag libraries are missing" OFF)
find_path(SWARMFUSE_ROSBAG_INCLUDE_DIR rosbag/bag.h)
set(_swarmfuse_ros_missing "")
find_path(SWARMFUSE_NAV_MSGS_INCLUDE_DIR nav_msgs/Odometry.h)
# rosbag/bag.h includes pluginlib, which Debian installs ROS 2 style, one
# directory deeper (/usr/include/pluginlib/pluginlib/...), with its own
# dependencies likewise.
set(SWARMFUSE_ROSBAG_INCLUDE_DIRS "")
foreach(hdr pluginlib/class_loader.hpp class_loader/class_loader.hpp rcutils/shared_library.h
            rcpputils/shared_library.hpp ament_index_cpp/get_package_prefix.hpp)
  get_filename_component(_dir ${hdr} DIRECTORY)
  string(MAKE_C_IDENTIFIER ${_dir} _id)
  find_path(SWARMFUSE_ROS_${_id}_INCLUDE_DIR ${hdr} PATH_SUFFIXES ${_dir})
  if(SWARMFUSE_ROS_${_id}_INCLUDE_DIR)
    list(APPEND SWARMFUSE_ROSBAG_INCLUDE_DIRS ${SWARMFUSE_ROS_${_id}_INCLUDE_DIR})
  else()
    list(APPEND _swarmfuse_ros_missing ${hdr})
  endif()
endforeach()
set(_swarmfuse_ros_libs rosbag_storage roscpp_serialization rostime cpp_common console_bridge)
set(SWARMFUSE_ROSBAG_LIBRARIES "")
foreach(lib ${_swarmfuse_ros_libs})
  find_library(SWARMFUSE_ROS_${lib}_LIBRARY ${lib})
  if(SWARMFUSE_ROS_${lib}_LIBRARY)
    list(APPEND SWARMFUSE_ROSBAG_LIBRARIES ${SWARMFUSE_ROS_${lib}_LIBRARY})
  else()
    list(APPEND _swarmfuse_ros_missing lib${lib})
  endif()
endforeach()
if(NOT SWARMFUSE_ROSBAG_INCLUDE_DIR)
  list(APPEND _swarmfuse_ros_missing "rosbag/bag.h")
endif()
if(NOT SWARMFUSE_NAV_MSGS_INCLUDE_DIR)
  list(APPEND _swarmfuse_ros_missing "nav_msgs/Odometry.h")
endif()
find_package(Boost QUIET COMPONENTS filesystem)

if(_swarmfuse_ros_missing OR NOT Boost_FOUND)
  if(SWARMFUSE_REQUIRE_ROSBAG)
    message(FATAL_ERROR "ROS bag support required but missing: ${_swarmfuse_ros_missing} "
      "(run scripts/install-deps.sh)")
  endif()
  message(STATUS "ROS bag support off (missing: ${_swarmfuse_ros_missing}; "
    "scripts/install-deps.sh installs them)")
  set(SWARMFUSE_HAVE_ROSBAG OFF PARENT_SCOPE)
  return()
endif()
message(STATUS "ROS bag support on (${SWARMFUSE_ROSBAG_INCLUDE_DIR})")
set(SWARMFUSE_HAVE_ROSBAG ON PARENT_SCOPE)

add_library(swarmfuse_rosbag
  bag_config.cc
  dynamic_message.cc
  odometry_bag.cc
  rosbag_importer.cc
)
target_include_directories(swarmfuse_rosbag PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(swarmfuse_rosbag SYSTEM PRIVATE ${SWARMFUSE_ROSBAG_INCLUDE_DIR}
  ${SWARMFUSE_NAV_MSGS_INCLUDE_DIR} ${SWARMFUSE_ROSBAG_INCLUDE_DIRS})
target_link_libraries(swarmfuse_rosbag
  PUBLIC swarmfuse_importers swarmfuse_io swarmfuse_core
  PRIVATE ${SWARMFUSE_ROSBAG_LIBRARIES} Boost::filesystem yaml-cpp fmt::fmt)

swarmfuse_test(rosbag_test
  SOURCES dynamic_message_test.cc bag_config_test.cc rosbag_importer_test.cc odometry_bag_test.cc
  LIBS swarmfuse_rosbag ${SWARMFUSE_ROSBAG_LIBRARIES} Boost::filesystem fmt::fmt)
if(TARGET rosbag_test)
  target_include_directories(rosbag_test SYSTEM PRIVATE ${SWARMFUSE_ROSBAG_INCLUDE_DIR}
    ${SWARMFUSE_ROSBAG_INCLUDE_DIRS})
endif()
