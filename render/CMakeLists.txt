# render module: the synthetic camera of every drone (library target
# swarmfuse_render), offscreen OpenGL through OSMesa (docs/frontend.md).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
find_library(OSMESA_LIBRARY OSMesa REQUIRED)
add_library(swarmfuse_render mesh.cc renderer.cc flight_camera.cc)
target_include_directories(swarmfuse_render PUBLIC ${PROJECT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(swarmfuse_render PUBLIC swarmfuse_core swarmfuse_sim Eigen3::Eigen ${OpenCV_LIBS}
  PRIVATE ${OSMESA_LIBRARY})

# Mesa is not instrumented; the few bytes it keeps after a context is
# destroyed are suppressed in tests/sanitizer/lsan.supp.
swarmfuse_test(render_test SOURCES renderer_test.cc LIBS swarmfuse_render)
