add_library(swarmfuse_eval
  replay.cc
  results_io.cc
  metrics.cc
  samples.cc
  error_detail.cc
  export.cc
  statistics.cc
  labels.cc
)
target_include_directories(swarmfuse_eval PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmfuse_eval PUBLIC swarmfuse_core swarmfuse_io fmt::fmt
  nlohmann_json::nlohmann_json Threads::Threads)

swarmfuse_test(results_io_test SOURCES results_io_test.cc LIBS swarmfuse_eval)
swarmfuse_test(eval_test SOURCES replay_test.cc statistics_test.cc nees_test.cc labels_test.cc
  LIBS swarmfuse_eval)
swarmfuse_test(eval_detail_test SOURCES error_detail_test.cc export_test.cc LIBS swarmfuse_eval)
