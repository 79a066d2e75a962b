# graph module: the generic sliding-window factor graph (swarmfuse_graph).
add_library(swarmfuse_graph
  sliding_window_graph.cc
  sliding_window_graph_marginalization.cc
  sliding_window_graph_solve.cc
)
target_include_directories(swarmfuse_graph PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmfuse_graph PUBLIC swarmfuse_core swarmfuse_marginalization Ceres::ceres)

swarmfuse_test(graph_test
  SOURCES graph_truth_test.cc sliding_window_graph_test.cc
  LIBS swarmfuse_graph swarmfuse_factors)
