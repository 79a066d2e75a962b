// A terminal progress bar for long runs. Libraries report progress through
// callbacks; only apps/ draws. On a terminal it redraws at most ~10 times a
// second; when stderr is a file or pipe (nohup, CI) it writes a plain line at
// every 10% after the first 3 s instead, so a log still shows how far a long
// run got.
#ifndef SWARMFUSE_APPS_PROGRESS_BAR_H_
#define SWARMFUSE_APPS_PROGRESS_BAR_H_

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

namespace swarmfuse::apps {

class ProgressBar {
 public:
  explicit ProgressBar(std::string label, bool enabled = true)
      : label_(std::move(label)),
        enabled_(enabled),
        tty_(enabled && isatty(fileno(stderr))),
        start_(std::chrono::steady_clock::now()) {}
  ~ProgressBar() { Finish(); }

  // fraction in [0, 1]; safe to call from several threads.
  void Update(double fraction, const std::string& status = "") {
    std::lock_guard<std::mutex> lock(mu_);
    if (done_ || !enabled_) return;
    if (!tty_) {
      const int decile = static_cast<int>(10.0 * (fraction < 0 ? 0 : fraction) + 1e-9);
      if (decile <= last_decile_ || decile >= 10) return;
      // Short runs need no progress lines.
      if (std::chrono::steady_clock::now() - start_ < std::chrono::seconds(3)) return;
      last_decile_ = decile;
      std::fprintf(stderr, "%s %s\n", label_.c_str(), Text(fraction, status).c_str());
      std::fflush(stderr);
      return;
    }
    const auto now = std::chrono::steady_clock::now();
    if (fraction < 1.0 && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    Draw(fraction, status);
  }

  void Finish() {
    std::lock_guard<std::mutex> lock(mu_);
    if (done_) return;
    done_ = true;
    if (tty_) {
      Draw(1.0, "");
      std::fputc('\n', stderr);
    }
  }

 private:
  void Draw(double fraction, const std::string& status) {
    fraction = fraction < 0 ? 0 : (fraction > 1 ? 1 : fraction);
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(fraction * kWidth + 0.5);
    std::fprintf(stderr, "\r%s [%s%s] %s\033[K", label_.c_str(), std::string(filled, '#').c_str(),
                 std::string(kWidth - filled, '.').c_str(), Text(fraction, status).c_str());
    std::fflush(stderr);
  }

  std::string Text(double fraction, const std::string& status) const {
    fraction = fraction < 0 ? 0 : (fraction > 1 ? 1 : fraction);
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double eta = fraction > 1e-3 ? elapsed * (1 - fraction) / fraction : 0.0;
    char buf[96];
    std::snprintf(buf, sizeof(buf), "%5.1f%%  %.0fs elapsed, ~%.0fs left ", 100.0 * fraction,
                  elapsed, eta);
    return buf + status;
  }

  std::string label_;
  bool enabled_;
  bool tty_;
  int last_decile_ = 0;
  bool done_ = false;
  std::chrono::steady_clock::time_point start_, last_;
  std::mutex mu_;
};

}  // namespace swarmfuse::apps

#endif  // SWARMFUSE_APPS_PROGRESS_BAR_H_
