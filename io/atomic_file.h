// Files that appear complete or not at all. Every writer of the project
// (logs, results, experiment outputs) writes under a temporary name in the
// same directory and renames when done, so that a process killed mid-write
// leaves a "*.tmp-<pid>" file, never a half file under the real name.
#ifndef SWARMFUSE_IO_ATOMIC_FILE_H_
#define SWARMFUSE_IO_ATOMIC_FILE_H_

#include <fmt/os.h>

#include <filesystem>
#include <string_view>

namespace swarmfuse::io {

// A file being written: print to out(), then Commit() to give it its name.
// Destroyed without Commit() (an exception), the temporary is removed.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();

  fmt::ostream& out() { return out_; }
  // Flushes, closes and renames over `path`. Throws on I/O failure.
  void Commit();

 private:
  std::filesystem::path path_, tmp_;
  fmt::ostream out_;
  bool committed_ = false;
};

// The whole file at once.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view text);

// Removes temporaries that killed writers left in `dir` ("*.tmp-*").
void RemoveStaleTemporaries(const std::filesystem::path& dir);

}  // namespace swarmfuse::io

#endif  // SWARMFUSE_IO_ATOMIC_FILE_H_
