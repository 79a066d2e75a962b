// Test helper: publishes samples of the wrong size on the swarm's topic.
//   dds_stranger DOMAIN TAG COUNT
// It links CycloneDDS alone (its type would clash with swarmfuse_transport's).
#include <dds/dds.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "stranger_msgs.h"  // generated from stranger_msgs.idl

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: dds_stranger DOMAIN TAG COUNT\n");
    return 2;
  }
  const int domain = std::atoi(argv[1]), count = std::atoi(argv[3]);
  const std::string cfg =
      "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\" "
      "multicast=\"true\"/></Interfaces></General><Discovery><SPDPInterval>1000ms</SPDPInterval>"
      "<Tag>" +
      std::string(argv[2]) + "</Tag></Discovery></Domain></CycloneDDS>";
  if (dds_create_domain(domain, cfg.c_str()) < 0) return 1;
  const dds_entity_t pp = dds_create_participant(domain, nullptr, nullptr);
  const dds_entity_t tp = dds_create_topic(pp, &swarmfuse_msgs_msg_dds__Broadcast__desc,
                                           "rt/swarmfuse/broadcast", nullptr, nullptr);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  const dds_entity_t wr = dds_create_writer(pp, tp, qos, nullptr);
  dds_delete_qos(qos);
  if (wr < 0) return 1;
  // Wait (up to 10 s) for the node's reader.
  for (int i = 0; i < 1000; ++i) {
    dds_publication_matched_status_t st;
    dds_get_publication_matched_status(wr, &st);
    if (st.current_count > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  for (int i = 0; i < count; ++i) {
    swarmfuse_msgs_msg_dds__Broadcast_ m{1.0, static_cast<uint32_t>(i)};
    dds_write(wr, &m);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  dds_delete(pp);
  return 0;
}
