#include "transport/dds_bus.h"

#include <dds/dds.h>
#include <fmt/format.h>

#include <atomic>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <string_view>
#include <thread>

namespace swarmfuse::transport {
namespace {

dds_entity_t Check(dds_entity_t e, const char* call) {
  if (e < 0) throw TransportError(fmt::format("{}: {}", call, dds_strretcode(e)));
  return e;
}

std::string DomainConfig(const DdsOptions& o) {
  // A tag is an XML text node: keep it to characters that need no escaping.
  for (char c : o.tag) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') {
      throw TransportError("DDS tag '" + o.tag + "': only letters, digits, '-', '_' and '.'");
    }
  }
  const std::string tag = o.tag.empty() ? "" : "<Tag>" + o.tag + "</Tag>";
  const std::string spdp = fmt::format("<Discovery><SPDPInterval>{}ms</SPDPInterval>{}</Discovery>",
                                       static_cast<long>(o.spdp_interval_s * 1000), tag);
  const std::string iface =
      o.network == DdsOptions::Network::kLoopback
          ? "<General><Interfaces><NetworkInterface name=\"lo\" multicast=\"true\"/>"
            "</Interfaces></General>"
          : "";
  return "<CycloneDDS><Domain id=\"any\">" + iface + spdp + "</Domain></CycloneDDS>";
}

// Explicitly created domains, shared by the buses of one process (tests
// run a node and a stranger side by side).
struct DomainRegistry {
  std::mutex mu;
  struct Entry {
    dds_entity_t handle;
    int users;
    std::string config;
  };
  std::map<int, Entry> domains;
};
DomainRegistry& Domains() {
  static DomainRegistry r;
  return r;
}

// CycloneDDS's log sink is process-wide; so is this count.
std::atomic<uint64_t> g_undecodable{0};

void LogSink(void*, const dds_log_data_t* m) {
  const std::string_view text(m->message, m->size);
  if (text.find("deserialization") != std::string_view::npos &&
      text.find(kBroadcastTopic) != std::string_view::npos) {
    ++g_undecodable;
    return;
  }
  std::fwrite(m->message, 1, m->size, stderr);
}

void InstallLogSink() {
  static std::once_flag once;
  std::call_once(once, [] { dds_set_log_sink(&LogSink, nullptr); });
}

}  // namespace

DdsOptions::Network ParseNetwork(const std::string& s) {
  if (s == "loopback") return DdsOptions::Network::kLoopback;
  if (s == "default") return DdsOptions::Network::kDefault;
  throw std::invalid_argument("expected 'loopback' or 'default', got '" + s + "'");
}

struct DdsBus::Impl {
  DdsOptions options;
  uint64_t undecodable_at_start = 0;
  bool own_domain = false;
  dds_entity_t participant = 0, topic = 0, writer = 0, reader = 0, waitset = 0;
  std::thread receiver;
  std::atomic<bool> stop{false};

  void AcquireDomain();
  void ReleaseDomain();
  void ReceiveLoop(const SampleHandler& handler);
};

void DdsBus::Impl::AcquireDomain() {
  const bool from_env = options.network == DdsOptions::Network::kDefault &&
                        std::getenv("CYCLONEDDS_URI") && *std::getenv("CYCLONEDDS_URI");
  if (from_env) return;
  auto& reg = Domains();
  std::lock_guard<std::mutex> lock(reg.mu);
  const std::string config = DomainConfig(options);
  auto it = reg.domains.find(options.domain);
  if (it == reg.domains.end()) {
    const dds_entity_t d =
        Check(dds_create_domain(static_cast<dds_domainid_t>(options.domain), config.c_str()),
              "dds_create_domain");
    it = reg.domains.emplace(options.domain, DomainRegistry::Entry{d, 0, config}).first;
  } else if (it->second.config != config) {
    // One process has one configuration per domain (network, tag).
    throw TransportError(
        fmt::format("DDS domain {} is already in use in this process with another network or tag",
                    options.domain));
  }
  ++it->second.users;
  own_domain = true;
}

void DdsBus::Impl::ReleaseDomain() {
  if (!own_domain) return;
  auto& reg = Domains();
  std::lock_guard<std::mutex> lock(reg.mu);
  auto it = reg.domains.find(options.domain);
  if (it != reg.domains.end() && --it->second.users == 0) {
    dds_delete(it->second.handle);
    reg.domains.erase(it);
  }
}

DdsBus::DdsBus(const DdsOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = options;
  if (options.domain < 0 || options.domain > 230) {
    throw TransportError(fmt::format("DDS domain {} is outside 0..230", options.domain));
  }
  InstallLogSink();
  m.undecodable_at_start = g_undecodable;
  m.AcquireDomain();
  try {
    m.participant =
        Check(dds_create_participant(options.domain, nullptr, nullptr), "dds_create_participant");
    m.topic = Check(dds_create_topic(m.participant, &swarmfuse_msgs_msg_dds__Broadcast__desc,
                                     options.topic.c_str(), nullptr, nullptr),
                    "dds_create_topic");
    dds_qos_t* qos = dds_create_qos();
    dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
    dds_qset_ignorelocal(qos, DDS_IGNORELOCAL_PARTICIPANT);  // a node does not hear itself
    m.writer = dds_create_writer(m.participant, m.topic, qos, nullptr);
    dds_delete_qos(qos);
    Check(m.writer, "dds_create_writer");
  } catch (...) {
    if (m.participant > 0) dds_delete(m.participant);
    m.ReleaseDomain();
    throw;
  }
}

DdsBus::~DdsBus() {
  Impl& m = *impl_;
  m.stop = true;
  if (m.waitset > 0) dds_waitset_set_trigger(m.waitset, true);
  if (m.receiver.joinable()) m.receiver.join();
  dds_delete(m.participant);
  m.ReleaseDomain();
}

size_t DdsBus::Publish(const Packet& packet) {
  const WireSample w(packet);
  PublishRaw(w.sample());
  return SerializedSize(packet.ranges.size(), packet.detections.size(), packet.heights.size());
}

void DdsBus::PublishRaw(const WireBroadcast& sample) {
  Check(dds_write(impl_->writer, &sample), "dds_write");
}

void DdsBus::Impl::ReceiveLoop(const SampleHandler& handler) {
  constexpr int kBatch = 32;
  void* samples[kBatch];
  dds_sample_info_t infos[kBatch];
  while (!stop) {
    dds_waitset_wait(waitset, nullptr, 0, DDS_MSECS(100));
    for (;;) {
      for (auto& s : samples) s = nullptr;
      const int n = dds_take(reader, samples, infos, kBatch, kBatch);
      if (n <= 0) break;
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        try {
          handler(*static_cast<const WireBroadcast*>(samples[i]));
        } catch (const std::exception& e) {
          // The handler must not take the node down; it reports through stats.
          fmt::print(stderr, "swarmfuse: receive handler: {}\n", e.what());
        }
      }
      dds_return_loan(reader, samples, n);
    }
  }
}

void DdsBus::StartReceiving(SampleHandler handler) {
  Impl& m = *impl_;
  if (m.reader > 0) throw TransportError("StartReceiving called twice");
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, m.options.reader_depth);
  dds_qset_ignorelocal(qos, DDS_IGNORELOCAL_PARTICIPANT);
  m.reader = dds_create_reader(m.participant, m.topic, qos, nullptr);
  dds_delete_qos(qos);
  Check(m.reader, "dds_create_reader");
  m.waitset = Check(dds_create_waitset(m.participant), "dds_create_waitset");
  const dds_entity_t cond =
      Check(dds_create_readcondition(m.reader, DDS_ANY_STATE), "dds_create_readcondition");
  Check(dds_waitset_attach(m.waitset, cond, m.reader), "dds_waitset_attach");
  m.receiver = std::thread([this, h = std::move(handler)]() { impl_->ReceiveLoop(h); });
}

int DdsBus::MatchedReaders() const {
  dds_publication_matched_status_t st;
  if (dds_get_publication_matched_status(impl_->writer, &st) < 0) return 0;
  return static_cast<int>(st.current_count);
}

int DdsBus::MatchedWriters() const {
  if (impl_->reader <= 0) return 0;
  dds_subscription_matched_status_t st;
  if (dds_get_subscription_matched_status(impl_->reader, &st) < 0) return 0;
  return static_cast<int>(st.current_count);
}

uint64_t DdsBus::MalformedSamples() const { return g_undecodable - impl_->undecodable_at_start; }

}  // namespace swarmfuse::transport
