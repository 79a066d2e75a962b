#include "io/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <system_error>

namespace swarmfuse::io {
namespace fs = std::filesystem;

namespace {

// "<name>.tmp-<pid>-<n>": unique per process and writer, so that parallel
// writers (experiment jobs) never share a temporary.
fs::path TemporaryFor(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  return path.parent_path() / fmt::format("{}.tmp-{}-{}", path.filename().string(),
                                          static_cast<int>(::getpid()), counter++);
}

}  // namespace

AtomicFile::AtomicFile(fs::path path)
    : path_(std::move(path)), tmp_(TemporaryFor(path_)), out_(fmt::output_file(tmp_.string())) {}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  try {
    out_.close();
  } catch (...) {
  }
  std::error_code ec;
  fs::remove(tmp_, ec);
}

void AtomicFile::Commit() {
  out_.close();  // flushes; throws fmt::system_error on a write error
  fs::rename(tmp_, path_);
  committed_ = true;
}

void WriteFileAtomic(const fs::path& path, std::string_view text) {
  AtomicFile f(path);
  f.out().print("{}", text);
  f.Commit();
}

void RemoveStaleTemporaries(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().filename().string().find(".tmp-") != std::string::npos) fs::remove(e.path(), ec);
  }
}

}  // namespace swarmfuse::io
