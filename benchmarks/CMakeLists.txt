# Google Benchmark programs. Run them with scripts/run-benchmarks.sh BUILD_DIR.
add_executable(factor_benchmark factor_benchmark.cc)
target_link_libraries(factor_benchmark PRIVATE swarmfuse_factors benchmark::benchmark)

# Solve time of full windows, marginalization, problem construction and a
# whole replay. swarmfuse_app_support (apps/) is defined later; targets
# resolve at generate time.
add_executable(solve_benchmark solve_benchmark.cc window_fixture.cc)
target_link_libraries(solve_benchmark PRIVATE swarmfuse_app_support swarmfuse_estimator
  swarmfuse_marginalization swarmfuse_sim swarmfuse_eval benchmark::benchmark)

# The visual frontend: renderer, detector, tracker per box, frontend per image.
add_executable(frontend_benchmark frontend_benchmark.cc)
target_link_libraries(frontend_benchmark PRIVATE swarmfuse_frontend swarmfuse_render swarmfuse_sim
  benchmark::benchmark)
