// The FP32 multiply-add peak the benchmarks report their share of: measured in the calling
// process on the library's worker threads, not quoted from a data sheet.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <lookaround/core/parallel.hpp>
#include <lookaround/nn/kernels/simd.hpp>
#include <vector>

namespace lookaround::bench {

/// GFLOP/s of independent FMA chains held in registers (enough of them to cover the FMA latency
/// of two units), on every worker thread at once. The best of a few runs, since a shared
/// machine only ever slows it down.
inline double measured_fp32_peak_gflops() {
  using V = nn::kernels::Simd<float>;
  using Clock = std::chrono::steady_clock;
  constexpr int chains = 16;
  constexpr long iterations = 4'000'000;
  std::vector<float> sink(static_cast<std::size_t>(thread_count()) * V::lanes);
  double best = 0;
  for (int run = 0; run < 5; ++run) {
    const auto t0 = Clock::now();
    parallel_for(0, thread_count(), [&](std::ptrdiff_t, std::ptrdiff_t, int k) {
      typename V::Reg acc[chains];
      for (int c = 0; c < chains; ++c) acc[c] = V::broadcast(1.0f + 1e-3f * static_cast<float>(c));
      const auto a = V::broadcast(0.9999999f), b = V::broadcast(1e-7f);
      for (long i = 0; i < iterations; ++i)
        for (int c = 0; c < chains; ++c) acc[c] = V::fmadd(acc[c], a, b);
      for (int c = 1; c < chains; ++c) acc[0] = V::add(acc[0], acc[c]);
      V::store(sink.data() + static_cast<std::size_t>(k) * V::lanes, acc[0]);
    });
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    best = std::max(best, 2.0 * chains * V::lanes * iterations * thread_count() / seconds * 1e-9);
  }
  volatile float keep = sink[0];
  (void)keep;
  return best;
}

}  // namespace lookaround::bench
