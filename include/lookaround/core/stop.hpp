// A process-wide request to stop long work early (Ctrl-C caught by a host such as the Python
// module): every episode batch (rollout::Rollout::run, the one glimpse loop of training,
// validation, evaluation and transfer) checks it first and throws StopRequested.
#pragma once

#include <atomic>
#include <stdexcept>

namespace lookaround {

/// Thrown where work stopped on request; the run's files are as a crash at that point leaves
/// them (checkpoints are written whole, so the last one is usable).
struct StopRequested : std::runtime_error {
  StopRequested() : std::runtime_error("stopped on request (interrupted)") {}
};

namespace detail {
inline std::atomic<bool>& stop_flag() {
  static std::atomic<bool> flag{false};
  return flag;
}
}  // namespace detail

/// Async-signal-safe (a lock-free atomic store): a SIGINT handler may call it.
inline void request_stop() noexcept {
  detail::stop_flag().store(true, std::memory_order_relaxed);
}
inline void clear_stop_request() noexcept {
  detail::stop_flag().store(false, std::memory_order_relaxed);
}
inline bool stop_requested() noexcept {
  return detail::stop_flag().load(std::memory_order_relaxed);
}
inline void throw_if_stop_requested() {
  if (stop_requested()) throw StopRequested();
}

}  // namespace lookaround
