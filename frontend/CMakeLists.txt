# frontend module: images -> boxes -> tracks -> 3-D detections (library target
# swarmfuse_frontend; docs/frontend.md). Depends on core and OpenCV only.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc dnn tracking)
add_library(swarmfuse_frontend depth.cc detector.cc frontend.cc tracker.cc)
target_include_directories(swarmfuse_frontend PUBLIC ${PROJECT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(swarmfuse_frontend PUBLIC swarmfuse_core Eigen3::Eigen ${OpenCV_LIBS})
# The committed model, which the tests load (CI never trains).
target_compile_definitions(swarmfuse_frontend PUBLIC
  SWARMFUSE_DEFAULT_DETECTOR_MODEL="${PROJECT_SOURCE_DIR}/frontend/model/drone_detector.onnx")

swarmfuse_test(frontend_test SOURCES frontend_test.cc LIBS swarmfuse_frontend)
