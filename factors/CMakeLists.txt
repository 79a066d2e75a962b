# factors module (library target swarmfuse_factors)
add_library(swarmfuse_factors
  detection_factor.cc
  height_factor.cc
  jacobian_mode.cc
  loss.cc
  pair_stack_factor.cc
  pose_prior_factor.cc
  stacked_factor.cc
  uwb_range_factor.cc
  vio_motion_factor.cc
)
target_include_directories(swarmfuse_factors PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmfuse_factors PUBLIC swarmfuse_core Ceres::ceres)

swarmfuse_test(factors_test
  SOURCES
    detection_factor_test.cc
    factors_solve_test.cc
    height_factor_test.cc
    loss_test.cc
    pair_stack_factor_test.cc
    pose_prior_factor_test.cc
    stacked_factor_test.cc
    uwb_range_factor_test.cc
    vio_motion_factor_test.cc
  LIBS swarmfuse_factors)
