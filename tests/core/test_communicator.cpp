// The Communicator seam: how pieces split over processes, the one-process gather, the checks.
#include <catch2/catch.hpp>
#include <lookaround/core/communicator.hpp>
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
