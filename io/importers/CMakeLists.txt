# importers module: public datasets (MiLUV, MURP, UTIAS MRCLAM) → swarm logs
# (docs/datasets.md).
add_library(swarmfuse_importers
  antenna_fit.cc
  dataset_paths.cc
  import_report.cc
  import_util.cc
  miluv_config.cc
  miluv_importer.cc
  mrclam_importer.cc
  murp_importer.cc
  odometry.cc
  range_oracle.cc
  table_reader.cc
  truth_check.cc
  vio_synthesis.cc
)
target_link_libraries(swarmfuse_importers
  PUBLIC swarmfuse_io swarmfuse_sim swarmfuse_core
  PRIVATE yaml-cpp fmt::fmt)

swarmfuse_test(importers_test
  SOURCES antenna_fit_test.cc dataset_paths_test.cc miluv_importer_test.cc mrclam_importer_test.cc
          murp_importer_test.cc odometry_test.cc range_oracle_test.cc stream_cleaning_test.cc table_reader_test.cc
  LIBS swarmfuse_importers fmt::fmt)
if(TARGET importers_test)  # absent with SWARMFUSE_BUILD_TESTS=OFF
  target_compile_definitions(importers_test PRIVATE SWARMFUSE_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
