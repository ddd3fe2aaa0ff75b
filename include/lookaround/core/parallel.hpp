// parallel_for: split an index range into one contiguous chunk per worker thread. The split
// depends only on the range and the thread count, so results are reproducible for a given count.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace lookaround {

namespace detail {
// A fixed pool of workers that run one job (a chunked range) at a time; the caller runs chunk 0.
class WorkerPool {
 public:
  explicit WorkerPool(int threads) { resize(threads); }
  ~WorkerPool() { stop(); }
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }

  void resize(int threads) {
    stop();
    stopping_.store(false, std::memory_order_relaxed);
    // New workers start from the current generation: a job that already ran is not theirs.
    const unsigned long now = generation_.load(std::memory_order_relaxed);
    for (int k = 1; k < std::max(1, threads); ++k)
      workers_.emplace_back([this, k, now] { loop(k, now); });
  }

  // Runs job(chunk) for chunk = 0 .. size()-1, chunk 0 on the calling thread.
  void run(const std::function<void(int)>& job) {
    std::unique_lock lock(job_mutex_);  // one job at a time; nested calls run serially
    job_.store(&job, std::memory_order_relaxed);
    error_ = nullptr;
    pending_.store(size() - 1, std::memory_order_relaxed);
    // Published without the mutex (a spinning worker sees it within ~0.1 us); only sleepers
    // need the condition variable. seq_cst pairs this increment and the load of sleepers_ with
    // a sleeper's increment of sleepers_ and its load of generation_: one of them sees the other.
    generation_.fetch_add(1, std::memory_order_seq_cst);
    if (sleepers_.load(std::memory_order_seq_cst) > 0) {
      std::lock_guard g(m_);
      cv_.notify_all();
    }
    std::exception_ptr mine;
    try {
      job(0);
    } catch (...) {
      mine = std::current_exception();
    }
    spin_until([this] { return pending_.load(std::memory_order_acquire) == 0; });
    if (pending_.load(std::memory_order_seq_cst) != 0) {
      std::unique_lock g(m_);
      caller_waiting_.store(true, std::memory_order_seq_cst);
      done_.wait(g, [this] { return pending_.load(std::memory_order_seq_cst) == 0; });
      caller_waiting_.store(false, std::memory_order_relaxed);
    }
    job_.store(nullptr, std::memory_order_relaxed);
    if (mine) std::rethrow_exception(mine);
    if (error_) std::rethrow_exception(error_);
  }

 private:
  // Jobs come in quick succession (a layer's pass, then the next layer's): waiting a few
  // microseconds before sleeping saves the futex wake-up, which costs as much as a small job.
  template <class Ready>
  static void spin_until(Ready&& ready) {
    const auto until = std::chrono::steady_clock::now() + spin_time;
    for (int i = 1; !ready(); ++i) {
      pause();
      if (i % 64 == 0 && std::chrono::steady_clock::now() > until) return;
    }
  }
  static void pause() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#else
    std::this_thread::yield();
#endif
  }

  void loop(int chunk, unsigned long seen) {
    const auto changed = [&] {
      return generation_.load(std::memory_order_seq_cst) != seen ||
             stopping_.load(std::memory_order_relaxed);
    };
    for (;;) {
      spin_until(changed);
      if (!changed()) {
        std::unique_lock g(m_);
        sleepers_.fetch_add(1, std::memory_order_seq_cst);
        cv_.wait(g, changed);
        sleepers_.fetch_sub(1, std::memory_order_relaxed);
      }
      if (stopping_.load(std::memory_order_relaxed)) return;
      seen = generation_.load(std::memory_order_acquire);
      const std::function<void(int)>* job = job_.load(std::memory_order_relaxed);
      try {
        (*job)(chunk);
      } catch (...) {
        std::lock_guard g(m_);
        if (!error_) error_ = std::current_exception();
      }
      // The last worker wakes the caller only if it went to sleep (the same pairing as above).
      if (pending_.fetch_sub(1, std::memory_order_seq_cst) == 1 &&
          caller_waiting_.load(std::memory_order_seq_cst)) {
        std::lock_guard g(m_);
        done_.notify_one();
      }
    }
  }
  void stop() {
    {
      std::lock_guard g(m_);
      stopping_.store(true, std::memory_order_relaxed);
    }
    cv_.notify_all();
    for (auto& w : workers_) w.join();
    workers_.clear();
  }

  static constexpr std::chrono::microseconds spin_time{50};

  std::vector<std::thread> workers_;
  std::mutex m_, job_mutex_;
  std::condition_variable cv_, done_;
  std::atomic<const std::function<void(int)>*> job_{nullptr};
  std::atomic<int> pending_{0};
  std::atomic<unsigned long> generation_{0};
  std::atomic<int> sleepers_{0};             // workers waiting on cv_
  std::atomic<bool> caller_waiting_{false};  // run() waiting on done_
  std::atomic<bool> stopping_{false};
  std::exception_ptr error_;
};

inline int default_thread_count() {
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(std::min(hw, 2u));
}
inline WorkerPool& pool() {
  static WorkerPool p(default_thread_count());
  return p;
}
inline thread_local bool inside_parallel_region = false;
}  // namespace detail

/// Number of threads parallel_for uses (default: min(2, hardware threads)).
inline int thread_count() {
  return detail::pool().size();
}
/// Sets the number of threads (>= 1). Not to be called from inside parallel_for.
inline void set_thread_count(int threads) {
  detail::pool().resize(threads);
}

/// Calls body(begin_k, end_k, k) on contiguous chunks covering [begin, end), one chunk per
/// thread k. Chunks are empty when the range is shorter than the thread count. A call made
/// from inside another parallel_for runs serially as a single chunk.
template <class Body>
void parallel_for(std::ptrdiff_t begin, std::ptrdiff_t end, Body&& body) {
  const std::ptrdiff_t n = std::max<std::ptrdiff_t>(0, end - begin);
  if (detail::inside_parallel_region || thread_count() == 1 || n <= 1) {
    body(begin, begin + n, 0);
    return;
  }
  const int parts = thread_count();
  const std::function<void(int)> job = [&](int k) {
    const std::ptrdiff_t lo = begin + n * k / parts, hi = begin + n * (k + 1) / parts;
    detail::inside_parallel_region = true;
    try {
      if (lo < hi) body(lo, hi, k);
    } catch (...) {
      detail::inside_parallel_region = false;
      throw;
    }
    detail::inside_parallel_region = false;
  };
  detail::pool().run(job);
}

}  // namespace lookaround
