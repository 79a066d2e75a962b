# estimator module: the estimator of one drone, as components around the
# graph (swarmfuse_estimator).
add_library(swarmfuse_estimator
  alignment_initializer.cc
  association.cc
  factor_builder.cc
  frame_builder.cc
  health_monitor.cc
  height_tracker.cc
  joint_initializer.cc
  keyframe_policy.cc
  swarm_estimator.cc
  swarm_estimator_placement.cc
  telemetry.cc
  vio_buffer.cc
  vio_jump.cc
  window.cc
)
target_include_directories(swarmfuse_estimator PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmfuse_estimator PUBLIC swarmfuse_graph swarmfuse_factors fmt::fmt Boost::headers
  swarmfuse_marginalization swarmfuse_core Ceres::ceres)

# One unit test per component; swarm_estimator_test drives the whole
# estimator with small synthetic swarms.
swarmfuse_test(estimator_test
  SOURCES
    alignment_initializer_test.cc
    association_test.cc
    factor_builder_test.cc
    frame_builder_test.cc
    health_monitor_test.cc
    height_tracker_test.cc
    keyframe_policy_test.cc
    swarm_estimator_test.cc
    vio_buffer_test.cc
  LIBS swarmfuse_estimator swarmfuse_sim swarmfuse_eval)
