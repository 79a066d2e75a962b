#include "transport/netns.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <nlohmann/json.hpp>

#include "transport/dds_bus.h"

namespace swarmfuse::transport {
namespace {

struct CommandResult {
  int status = -1;     // exit code, or -1 if it could not run
  std::string output;  // stdout and stderr
};

// Runs argv[0] (found on PATH) without a shell.
CommandResult Run(const std::vector<std::string>& argv) {
  CommandResult r;
  // Built before fork: a child of a threaded process may not allocate.
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  int fds[2];
  if (pipe(fds) != 0) return r;
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    return r;
  }
  if (pid == 0) {
    dup2(fds[1], 1);
    dup2(fds[1], 2);
    close(fds[0]);
    close(fds[1]);
    execvp(args[0], args.data());
    _exit(127);
  }
  close(fds[1]);
  char buf[512];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0 || (n < 0 && errno == EINTR);) {
    if (n > 0) r.output.append(buf, static_cast<size_t>(n));
  }
  close(fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string Join(const std::vector<std::string>& argv) {
  std::string s;
  for (const auto& a : argv) s += (s.empty() ? "" : " ") + a;
  return s;
}

void MustRun(const std::vector<std::string>& argv) {
  const CommandResult r = Run(argv);
  if (r.status != 0) {
    throw TransportError(fmt::format("`{}` failed ({}): {}", Join(argv), r.status, r.output));
  }
}

}  // namespace

std::string NetnsSwarm::Unavailable() {
  if (geteuid() != 0) return "network namespaces need root";
  if (Run({"nft", "--version"}).status != 0) return "`nft` (nftables) is not installed";
  // Root is not enough in some containers: make one, and a rule in it.
  const std::string probe = fmt::format("sfprobe{}", getpid());
  const CommandResult add = Run({"ip", "netns", "add", probe});
  if (add.status != 0) return "`ip netns add` fails here: " + add.output;
  const CommandResult nft = Run({"ip", "netns", "exec", probe, "nft", "add table inet probe"});
  Run({"ip", "netns", "del", probe});
  if (nft.status != 0) return "nftables does not work in a namespace here: " + nft.output;
  return "";
}

NetnsSwarm::NetnsSwarm(const std::string& prefix, const std::vector<DroneId>& drones, double loss)
    : prefix_(prefix), drones_(drones) {
  if (!(loss >= 0.0 && loss <= 1.0)) throw TransportError("netns: loss must be in [0, 1]");
  if (drones.size() > 250) throw TransportError("netns: at most 250 drones");
  const std::string hub = prefix_ + "h";
  const long drop = std::lround(loss * 10000.0);
  try {
    MustRun({"ip", "netns", "add", hub});
    made_.push_back(hub);
    MustRun({"ip", "-n", hub, "link", "add", "br0", "type", "bridge", "mcast_snooping", "0"});
    MustRun({"ip", "-n", hub, "link", "set", "br0", "up"});
    for (size_t i = 0; i < drones.size(); ++i) {
      const std::string ns = Namespace(drones[i]), peer = fmt::format("p{}", i);
      MustRun({"ip", "netns", "add", ns});
      made_.push_back(ns);
      MustRun({"ip", "-n", ns, "link", "set", "lo", "up"});
      MustRun({"ip", "-n", ns, "link", "add", "eth0", "type", "veth", "peer", "name", peer, "netns",
               hub});
      MustRun({"ip", "-n", ns, "addr", "add", fmt::format("10.87.0.{}/24", i + 1), "dev", "eth0"});
      MustRun({"ip", "-n", ns, "link", "set", "eth0", "up"});
      MustRun({"ip", "-n", hub, "link", "set", peer, "master", "br0", "up"});
      const std::vector<std::string> nft = {"ip", "netns", "exec", ns, "nft"};
      auto with = [&](const std::string& rule) {
        std::vector<std::string> a = nft;
        a.push_back(rule);
        return a;
      };
      MustRun(with("add table inet swarmfuse"));
      MustRun(
          with("add chain inet swarmfuse input { type filter hook input priority 0 ; "
               "policy accept ; }"));
      if (drop > 0) {
        MustRun(with(fmt::format(
            "add rule inet swarmfuse input meta l4proto udp numgen random mod 10000 < {} drop",
            drop)));
      }
      const int fd = open(("/run/netns/" + ns).c_str(), O_RDONLY | O_CLOEXEC);
      if (fd < 0) throw TransportError("cannot open /run/netns/" + ns);
      fds_[drones[i]] = fd;
    }
  } catch (...) {
    Remove();
    throw;
  }
}

NetnsSwarm::~NetnsSwarm() { Remove(); }

std::string NetnsSwarm::Namespace(DroneId drone) const {
  return fmt::format("{}n{}", prefix_, drone);
}

bool NetnsSwarm::Enter(DroneId drone) const noexcept {
  const auto it = fds_.find(drone);
  if (it == fds_.end()) {
    errno = ENOENT;
    return false;
  }
  return setns(it->second, CLONE_NEWNET) == 0;
}

InterfaceCounters NetnsSwarm::Counters(DroneId drone) const {
  InterfaceCounters c;
  const CommandResult r = Run({"ip", "-n", Namespace(drone), "-s", "-j", "link", "show", "eth0"});
  if (r.status != 0) return c;
  const auto j = nlohmann::json::parse(r.output, nullptr, false);
  if (!j.is_array() || j.empty() || !j[0].contains("stats64")) return c;
  const auto& s = j[0]["stats64"];
  c.tx_bytes = s["tx"].value("bytes", uint64_t{0});
  c.tx_packets = s["tx"].value("packets", uint64_t{0});
  c.rx_bytes = s["rx"].value("bytes", uint64_t{0});
  c.rx_packets = s["rx"].value("packets", uint64_t{0});
  return c;
}

void NetnsSwarm::Remove() noexcept {
  for (auto& [d, fd] : fds_) close(fd);
  fds_.clear();
  // Deleting a namespace deletes its interfaces, veth peers and rules too.
  for (auto it = made_.rbegin(); it != made_.rend(); ++it) Run({"ip", "netns", "del", *it});
  made_.clear();
}

}  // namespace swarmfuse::transport
