// Progress: a one-line progress bar on stderr (epoch, batch, loss, validation error, rate, ETA)
// that falls back to plain lines when stderr is not a terminal (CI logs, files).
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

#if __has_include(<unistd.h>)
#include <unistd.h>
#endif

namespace lookaround::training {

inline bool stderr_is_terminal() {
#if __has_include(<unistd.h>)
  return isatty(2) != 0;
#else
  return false;
#endif
}

/// A one-line progress bar on stderr (plain lines when not a terminal).
class Progress {
 public:
  /// total: work units (batches) in the whole run; label: what runs ("one-view", "lookaround").
  Progress(std::string label, long total, bool enabled = true)
      : label_(std::move(label)),
        total_(total),
        enabled_(enabled),
        tty_(stderr_is_terminal()),
        start_(std::chrono::steady_clock::now()) {}

  /// Reports unit `done` (1-based) of `total`, within epoch `epoch` of `epochs`.
  void update(long done, int epoch, int epochs, long batch, long batches, double loss,
              double val_error) {
    if (!enabled_) return;
    const double elapsed = seconds();
    const double rate = elapsed > 0 ? done / elapsed : 0.0;
    const double eta = rate > 0 ? (total_ - done) / rate : 0.0;
    char line[256];
    std::snprintf(
        line, sizeof line, "%s epoch %d/%d batch %ld/%ld loss %.4f val %s  %.2f it/s ETA %s",
        label_.c_str(), epoch, epochs, batch, batches, loss,
        val_error >= 0 ? format_error(val_error).c_str() : "-", rate, format_time(eta).c_str());
    if (tty_) {
      const int width = 30;
      const int filled = total_ > 0 ? static_cast<int>(width * done / total_) : 0;
      std::fprintf(stderr, "\r[%s%s] %s\033[K", std::string(filled, '#').c_str(),
                   std::string(width - filled, '.').c_str(), line);
      if (done >= total_) std::fputc('\n', stderr);
    } else if (batch == batches) {
      std::fprintf(stderr, "%s\n", line);  // one line per epoch in logs
    }
    std::fflush(stderr);
  }
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  static std::string format_time(double s) {
    char buf[32];
    const long t = static_cast<long>(s + 0.5);
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
    return buf;
  }

 private:
  static std::string format_error(double e) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", e * 1000.0);
    return std::string(buf) + "e-3";
  }
  std::string label_;
  long total_;
  bool enabled_, tty_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace lookaround::training
