// The Communicator seam: how pieces split over processes, the one-process gather and ordered
// sum, the checks.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <lookaround/core/communicator.hpp>
#include <random>
#include <vector>

using namespace lookaround;

namespace {
// range() alone: rank r of k, no collectives.
struct RankOf final : Communicator {
  int r, k;
  RankOf(int rank, int size) : r(rank), k(size) {}
  int rank() const override { return r; }
  int size() const override { return k; }
  void all_gather(std::span<const float>, std::span<float>, std::size_t) override {}
  void all_gather(std::span<const double> mine, std::span<double> all, std::size_t p) override {
    check_gather(mine, all, p);
  }
  void all_gather(std::span<const std::uint64_t>, std::span<std::uint64_t>, std::size_t) override {}
  void broadcast(std::span<float>) override {}
  void broadcast(std::span<double>) override {}
  void broadcast(std::span<std::uint64_t>) override {}
  void barrier() override {}
};
}  // namespace

TEST_CASE("pieces split into contiguous ranges that cover them once", "[core]") {
  for (int k = 1; k <= 5; ++k)
    for (std::size_t pieces : {1u, 4u, 7u, 13u}) {
      std::size_t next = 0;
      for (int r = 0; r < k; ++r) {
        const auto [lo, hi] = RankOf(r, k).range(pieces);
        CHECK(lo == next);
        CHECK(hi >= lo);
        CHECK(hi - lo <= pieces / static_cast<std::size_t>(k) + 1);
        next = hi;
      }
      CHECK(next == pieces);
    }
}

TEST_CASE("the local communicator gathers by copying and checks sizes", "[core]") {
  Communicator& c = local_communicator();
  CHECK(c.root());
  CHECK(c.size() == 1);
  const std::vector<double> mine{1, 2, 3, 4, 5, 6};
  std::vector<double> all(6);
  c.all_gather(std::span<const double>(mine), std::span<double>(all), 3);
  CHECK(all == mine);
  std::vector<double> odd(7);
  CHECK_THROWS_WITH(c.all_gather(std::span<const double>(mine), std::span<double>(odd), 3),
                    Catch::Contains("do not split into 3 pieces"));
  // Rank 1 of 2 owns pieces 2..3 of 4: two pieces of 3 values, not six.
  RankOf second(1, 2);
  std::vector<double> twelve(12);
  CHECK_THROWS_WITH(
      second.all_gather(std::span<const double>(mine.data(), 3), std::span<double>(twelve), 4),
      Catch::Contains("rank 1 gives 3 values, its 2 pieces hold 6"));
  CHECK_NOTHROW(check_same(c, 42, "build"));
}

namespace {
// One process through Communicator's default reduce_pieces (all_gather, then the sum).
struct GatherThenSum final : Communicator {
  int rank() const override { return 0; }
  int size() const override { return 1; }
  template <class T>
  void copy(std::span<const T> mine, std::span<T> all, std::size_t p) {
    check_gather(mine, all, p);
    std::copy(mine.begin(), mine.end(), all.begin());
  }
  void all_gather(std::span<const float> m, std::span<float> a, std::size_t p) override {
    copy(m, a, p);
  }
  void all_gather(std::span<const double> m, std::span<double> a, std::size_t p) override {
    copy(m, a, p);
  }
  void all_gather(std::span<const std::uint64_t> m, std::span<std::uint64_t> a,
                  std::size_t p) override {
    copy(m, a, p);
  }
  void broadcast(std::span<float>) override {}
  void broadcast(std::span<double>) override {}
  void broadcast(std::span<std::uint64_t>) override {}
  void barrier() override {}
};

// Values spread over 12 decades, so the order of additions shows in the sums' last bits.
std::vector<float> spread_values(std::size_t n, std::uint32_t seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<float> normal;
  std::uniform_real_distribution<float> decade(-6.0f, 6.0f);
  std::vector<float> v(n);
  for (auto& x : v) x = normal(gen) * std::pow(10.0f, decade(gen));
  return v;
}
}  // namespace

TEST_CASE("reduce_pieces gives the bits of the piece-order loop in double", "[core]") {
  for (std::size_t pieces : {1u, 3u, 4u, 7u})
    for (std::size_t width : {1u, 511u, 513u, 1037u}) {
      INFO(pieces << " pieces of " << width);
      const auto all = spread_values(pieces * width, static_cast<std::uint32_t>(pieces + width));
      // The loop PieceSteps::combine ran before reduce_pieces existed.
      const double inv = 1.0 / static_cast<double>(pieces);
      std::vector<double> sum(width, 0.0);
      for (std::size_t c = 0; c < pieces; ++c)
        for (std::size_t j = 0; j < width; ++j) sum[j] += static_cast<double>(all[c * width + j]);
      std::vector<float> old(width);
      for (std::size_t j = 0; j < width; ++j) old[j] = static_cast<float>(sum[j] * inv);
      std::vector<float> local(width), gathered(width);
      local_communicator().reduce_pieces(all, std::span<float>(local), pieces, inv);
      GatherThenSum g;
      g.reduce_pieces(all, std::span<float>(gathered), pieces, inv);
      CHECK(std::memcmp(local.data(), old.data(), width * sizeof(float)) == 0);
      CHECK(std::memcmp(gathered.data(), old.data(), width * sizeof(float)) == 0);
      // Doubles too, unscaled: the sums themselves, whose last bits show the order of additions.
      std::vector<double> all_d(all.begin(), all.end()), sums(width);
      local_communicator().reduce_pieces(all_d, std::span<double>(sums), pieces);
      CHECK(sums == sum);
      if (pieces >= 3 && width >= 511) {
        // Summed backwards, some differ: the check above can fail.
        std::vector<double> backwards(width, 0.0);
        for (std::size_t c = pieces; c-- > 0;)
          for (std::size_t j = 0; j < width; ++j) backwards[j] += all_d[c * width + j];
        CHECK(backwards != sums);
      }
    }
  std::vector<float> six(6), two(2);
  CHECK_THROWS_WITH(local_communicator().reduce_pieces(six, std::span<float>(two), 2),
                    Catch::Contains("rank 0 gives 6 values, its 2 pieces of 2 hold 4"));
  CHECK_THROWS_WITH(local_communicator().reduce_pieces(six, std::span<float>(two), 0),
                    Catch::Contains("no pieces"));
}
