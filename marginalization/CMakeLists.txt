# marginalization module (library target swarmfuse_marginalization): depends
# on core, Ceres and Eigen only.
add_library(swarmfuse_marginalization
  fej_cost_function.cc
  linearize.cc
  marginal_prior.cc
  marginalize.cc
  schur.cc
  strategy.cc
)
target_include_directories(swarmfuse_marginalization PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmfuse_marginalization PUBLIC swarmfuse_core Ceres::ceres Eigen3::Eigen)

swarmfuse_test(marginalization_test
  SOURCES
    fej_cost_function_test.cc
    linearize_test.cc
    marginal_prior_test.cc
    marginalize_test.cc
    schur_test.cc
    strategy_test.cc
  LIBS swarmfuse_marginalization swarmfuse_factors swarmfuse_graph)

if(SWARMFUSE_BUILD_BENCHMARKS)
  add_executable(marginalization_benchmark marginalize_benchmark.cc)
  target_link_libraries(marginalization_benchmark PRIVATE
    swarmfuse_marginalization swarmfuse_factors swarmfuse_graph benchmark::benchmark_main)
endif()
