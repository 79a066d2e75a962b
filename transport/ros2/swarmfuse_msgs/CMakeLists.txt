# The swarm broadcast as a ROS 2 interface package: build it in a ROS 2
# workspace (colcon build) to read or write swarmfuse's DDS topic from ROS 2.
# Not built by swarmfuse itself (docs/nodes.md).
cmake_minimum_required(VERSION 3.8)
project(swarmfuse_msgs)
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/UwbRange.msg"
  "msg/Detection.msg"
  "msg/Height.msg"
  "msg/Broadcast.msg"
)
ament_export_dependencies(rosidl_default_runtime)
ament_package()
