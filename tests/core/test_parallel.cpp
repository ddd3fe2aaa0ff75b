#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <lookaround/core/parallel.hpp>
#include <lookaround/core/random.hpp>
#include <numeric>
#include <stdexcept>
#include <thread>
#include <vector>

using namespace lookaround;

TEST_CASE("parallel_for covers the range once, in contiguous chunks", "[parallel]") {
  for (int threads : {1, 2, 3}) {
    set_thread_count(threads);
    CHECK(thread_count() == threads);
    std::vector<int> hits(101, 0);
    std::vector<int> chunk_of(101, -1);
    parallel_for(0, 101, [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int k) {
      for (auto i = lo; i < hi; ++i) {
        ++hits[static_cast<std::size_t>(i)];
        chunk_of[static_cast<std::size_t>(i)] = k;
      }
    });
    CHECK(std::all_of(hits.begin(), hits.end(), [](int h) { return h == 1; }));
    CHECK(std::is_sorted(chunk_of.begin(), chunk_of.end()));
    CHECK(chunk_of.back() == threads - 1);
  }
  set_thread_count(2);
}

TEST_CASE("parallel_for propagates exceptions and runs nested calls serially", "[parallel]") {
  set_thread_count(2);
  CHECK_THROWS_AS(parallel_for(0, 10,
                               [](std::ptrdiff_t lo, std::ptrdiff_t, int) {
                                 if (lo > 0) throw std::runtime_error("boom");
                               }),
                  std::runtime_error);
  std::atomic<int> total{0}, inner_chunks_not_zero{0};
  parallel_for(0, 4, [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
    parallel_for(lo, hi, [&](std::ptrdiff_t a, std::ptrdiff_t b, int k) {
      // Counted, not CHECKed: Catch's assertions are not thread-safe (ThreadSanitizer says so).
      if (k != 0) ++inner_chunks_not_zero;
      total += static_cast<int>(b - a);
    });
  });
  CHECK(total == 4);
  CHECK(inner_chunks_not_zero == 0);
}

TEST_CASE("portable random draws are in range and seeded", "[random]") {
  Rng a(5), b(5);
  for (int i = 0; i < 1000; ++i) {
    const int x = uniform_int(a, 7);
    CHECK(x == uniform_int(b, 7));
    CHECK((x >= 0 && x < 7));
    const double u = uniform01(a);
    CHECK(u == uniform01(b));
    CHECK((u >= 0.0 && u < 1.0));
  }
  // The mean of many standard normals is near 0 and their variance near 1.
  double s = 0, s2 = 0;
  for (int i = 0; i < 20000; ++i) {
    const double z = normal01(a);
    s += z;
    s2 += z * z;
  }
  CHECK(std::abs(s / 20000) < 0.03);
  CHECK(std::abs(s2 / 20000 - 1.0) < 0.05);
  Rng c = derived_rng(1, 2), d = derived_rng(1, 3);
  CHECK(c() != d());
}

TEST_CASE("parallel_for: jobs back to back and after the workers have gone to sleep",
          "[parallel]") {
  // Workers spin a little after a job, then sleep: both ways of taking the next job are taken.
  set_thread_count(2);
  std::atomic<long> total{0};
  for (int round = 0; round < 200; ++round) {
    if (round % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    parallel_for(0, 10, [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) { total += hi - lo; });
  }
  CHECK(total == 2000);
}

TEST_CASE("parallel_for: the caller waits for a slow worker, with one to three workers",
          "[parallel]") {
  // A chunk longer than the spin time sends the caller to sleep until the last worker wakes it;
  // alternating slow chunks and pauses send some workers to sleep and leave others spinning.
  for (int threads : {2, 3, 4}) {
    set_thread_count(threads);
    std::vector<int> seen(static_cast<std::size_t>(threads), 0);
    for (int round = 0; round < 40; ++round) {
      if (round % 7 == 3) std::this_thread::sleep_for(std::chrono::microseconds(300));
      parallel_for(0, threads, [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int k) {
        if (k == (round % threads) && round % 2 == 0)
          std::this_thread::sleep_for(std::chrono::microseconds(500));
        for (std::ptrdiff_t i = lo; i < hi; ++i) ++seen[static_cast<std::size_t>(i)];
      });
      // Every chunk finished before parallel_for returned.
      for (int v : seen) REQUIRE(v == round + 1);
    }
  }
  set_thread_count(2);
}
