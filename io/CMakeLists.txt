# io module: the on-disk swarm log format (docs/log-format.md).
add_library(swarmfuse_io
  atomic_file.cc
  csv_reader.cc
  detection_frame.cc
  log_error.cc
  log_format.cc
  log_reader.cc
  log_summary.cc
  log_writer.cc
  meta_yaml.cc
  yaml_field.cc
)
target_link_libraries(swarmfuse_io PUBLIC swarmfuse_core yaml-cpp fmt::fmt)

swarmfuse_test(io_test
  SOURCES
    csv_reader_test.cc
    detection_frame_test.cc
    log_reader_test.cc
    log_summary_test.cc
    log_writer_test.cc
    yaml_field_test.cc
  LIBS swarmfuse_io fmt::fmt)

if(SWARMFUSE_BUILD_BENCHMARKS)
  add_executable(io_benchmark log_io_benchmark.cc)
  target_link_libraries(io_benchmark PRIVATE swarmfuse_io benchmark::benchmark_main)
endif()
