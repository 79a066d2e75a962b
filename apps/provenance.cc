#include "apps/provenance.h"

#include <fmt/core.h>
#include <openssl/evp.h>

#include <algorithm>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "apps/build_info.h"
#include "io/atomic_file.h"

namespace swarmfuse::apps {

namespace fs = std::filesystem;

namespace {

// One SHA-256 computation (OpenSSL's EVP interface).
class Sha256 {
 public:
  Sha256() : ctx_(EVP_MD_CTX_new(), EVP_MD_CTX_free) {
    if (!ctx_ || EVP_DigestInit_ex(ctx_.get(), EVP_sha256(), nullptr) != 1) {
      throw std::runtime_error("SHA-256: OpenSSL could not initialize a digest");
    }
  }
  void Update(const char* data, size_t n) { EVP_DigestUpdate(ctx_.get(), data, n); }
  std::string HexDigest() {
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int n = 0;
    EVP_DigestFinal_ex(ctx_.get(), digest, &n);
    std::string hex;
    for (unsigned int i = 0; i < n; ++i) hex += fmt::format("{:02x}", digest[i]);
    return hex;
  }

 private:
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx_;
};

nlohmann::json LogProvenanceJson(const Provenance& p) {
  nlohmann::json j = {{"kind", p.kind}};
  if (!p.scenario.empty()) j["scenario"] = p.scenario;
  if (p.kind == "simulated") j["seed"] = p.seed;
  if (!p.software_version.empty()) j["software_version"] = p.software_version;
  if (!p.dataset.empty()) j["dataset"] = p.dataset;
  if (!p.sequence.empty()) j["sequence"] = p.sequence;
  if (!p.notes.empty()) j["notes"] = p.notes;
  return j;
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot read", path.string()));
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

std::string Sha256Hex(const std::string& data) {
  Sha256 h;
  h.Update(data.data(), data.size());
  return h.HexDigest();
}

std::string FileSha256Hex(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot read", path.string()));
  Sha256 h;
  std::vector<char> buf(1 << 20);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    h.Update(buf.data(), static_cast<size_t>(in.gcount()));
  }
  if (in.bad()) throw std::runtime_error(fmt::format("{}: read error", path.string()));
  return h.HexDigest();
}

nlohmann::json DirectoryHashes(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  nlohmann::json j = nlohmann::json::object();
  for (const fs::path& f : files) j[fs::relative(f, dir).generic_string()] = FileSha256Hex(f);
  return j;
}

std::vector<std::string> CommandLine() {
  std::vector<std::string> args;
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::string arg;
  while (std::getline(in, arg, '\0')) args.push_back(arg);
  return args;
}

nlohmann::json ProvenanceJson(const ProvenanceInputs& in) {
  const BuildInfo& b = GetBuildInfo();
  nlohmann::json j = {{"swarmfuse_version", b.version},
                      {"git_commit", b.git_commit},
                      {"git_dirty", b.git_dirty},
                      {"build_type", b.build_type},
                      {"command", in.command},
                      {"command_line", CommandLine()},
                      {"working_directory", fs::current_path().string()}};
  if (!in.method.empty()) j["method"] = in.method;
  if (!in.preset.empty()) j["preset"] = in.preset;
  if (!in.config_path.empty()) {
    const std::string text = ReadText(in.config_path);
    j["config"] = {{"path", fs::absolute(in.config_path).lexically_normal().string()},
                   {"sha256", Sha256Hex(text)},
                   {"text", text}};
  }
  if (!in.effective_options.empty()) j["effective_options"] = in.effective_options;
  if (!in.log_dir.empty()) {
    nlohmann::json log = {{"path", fs::absolute(in.log_dir).lexically_normal().string()}};
    if (in.log_meta) log["provenance"] = LogProvenanceJson(in.log_meta->provenance);
    log["files_sha256"] = DirectoryHashes(in.log_dir);
    j["log"] = std::move(log);
  }
  return j;
}

void WriteProvenance(const fs::path& dir, const ProvenanceInputs& in) {
  fs::create_directories(dir);
  io::WriteFileAtomic(dir / kProvenanceFile, ProvenanceJson(in).dump(2) + "\n");
}

bool OutputDirUsable(const fs::path& dir, bool force) {
  if (force || !fs::exists(dir) || (fs::is_directory(dir) && fs::is_empty(dir))) return true;
  fmt::print(stderr, "error: {} exists and is not an empty directory (use --force)\n",
             dir.string());
  return false;
}

}  // namespace swarmfuse::apps
