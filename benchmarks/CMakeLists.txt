# Google Benchmark programs. Run them with scripts/run-benchmarks.sh BUILD_DIR.
add_executable(factor_benchmark factor_benchmark.cc)
target_link_libraries(factor_benchmark PRIVATE swarmfuse_factors benchmark::benchmark)

# Solve time of full windows, marginalization, problem construction and a
# whole replay. swarmfuse_app_support (apps/) is defined later; targets
# resolve at generate time.
add_library(swarmfuse_bench_windows STATIC solve_case.cc window_fixture.cc)
target_link_libraries(swarmfuse_bench_windows PUBLIC swarmfuse_app_support swarmfuse_estimator
  swarmfuse_marginalization swarmfuse_sim swarmfuse_eval benchmark::benchmark)
add_executable(solve_benchmark solve_benchmark.cc)
target_link_libraries(solve_benchmark PRIVATE swarmfuse_bench_windows)

# Speed-ups as interleaved A/B pairs in one process (docs/benchmarks.md).
add_executable(paired_benchmark paired_benchmark.cc)
target_link_libraries(paired_benchmark PRIVATE swarmfuse_bench_windows)

# The visual frontend: renderer, detector, tracker per box, frontend per image.
add_executable(frontend_benchmark frontend_benchmark.cc)
target_link_libraries(frontend_benchmark PRIVATE swarmfuse_frontend swarmfuse_render swarmfuse_sim
  benchmark::benchmark)

# The physical limit of one linear solve: Cholesky flops of the window's
# normal equations against the measured time per linear solve.
add_executable(limit_benchmark limit_benchmark.cc)
target_link_libraries(limit_benchmark PRIVATE swarmfuse_bench_windows)
