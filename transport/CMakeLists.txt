# transport module: the swarm broadcast over CycloneDDS (docs/nodes.md).
find_package(CycloneDDS REQUIRED)

# idlc compiles the IDL into C types and their topic descriptor at build time.
idlc_generate(TARGET swarmfuse_msgs FILES swarmfuse_msgs.idl WARNINGS no-implicit-extensibility)

add_library(swarmfuse_transport
  codec.cc
  dds_bus.cc
  inbox.cc
  netns.cc
  packet.cc
  packetizer.cc
)
# The generated header is included as "transport/swarmfuse_msgs.h"; its C
# source is compiled into this library only.
target_include_directories(swarmfuse_transport PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
target_link_libraries(swarmfuse_transport PUBLIC swarmfuse_core swarmfuse_sim CycloneDDS::ddsc
  nlohmann_json::nlohmann_json Threads::Threads PRIVATE swarmfuse_msgs fmt::fmt)

swarmfuse_test(transport_test
  SOURCES codec_test.cc inbox_test.cc packetizer_test.cc ros2_msgs_test.cc
  LIBS swarmfuse_transport)
# Loopback only, each test on its own discovery tag.
swarmfuse_test(dds_bus_test SOURCES dds_bus_test.cc LIBS swarmfuse_transport)

if(SWARMFUSE_BUILD_TESTS)
  # A stranger on the topic, for the node tests (apps/node_test.cc).
  idlc_generate(TARGET stranger_msgs FILES testing/stranger_msgs.idl NO_TYPE_INFO
    WARNINGS no-implicit-extensibility)
  add_executable(dds_stranger testing/dds_stranger.cc)
  target_link_libraries(dds_stranger PRIVATE stranger_msgs CycloneDDS::ddsc)
endif()
