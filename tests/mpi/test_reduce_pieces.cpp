// MpiCommunicator::reduce_pieces, the ordered reduce-scatter: on 1 to K ranks (K the job's
// size) it gives the bits of the one-process piece-order sum, for piece counts and widths that
// do not divide by the rank count, and it moves fewer bytes than gathering every piece.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <lookaround/adapters/mpi.hpp>
#include <random>
#include <vector>

#include "first_ranks.hpp"

using namespace lookaround;

namespace {
// The same values on every rank (one seed), spread over 12 decades so that the order of
// additions shows in the sums' last bits.
template <class T>
std::vector<T> spread_values(std::size_t n, std::uint32_t seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), decade(-6.0, 6.0);
  std::vector<T> v(n);
  for (auto& x : v) x = static_cast<T>(unit(gen) * std::pow(10.0, decade(gen)));
  return v;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

// Sum over the sub-communicator's ranks.
std::uint64_t summed(std::uint64_t v, MPI_Comm comm) {
  std::uint64_t s = 0;
  MPI_Allreduce(&v, &s, 1, MPI_UINT64_T, MPI_SUM, comm);
  return s;
}

template <class T>
void check_reduce(mpi::MpiCommunicator& world) {
  for (std::size_t pieces : {2u, 4u, 7u})
    for (std::size_t width : {3u, 1037u}) {
      const auto all = spread_values<T>(pieces * width, static_cast<std::uint32_t>(pieces * width));
      const double inv = 1.0 / static_cast<double>(pieces);
      std::vector<T> expected(width);
      local_communicator().reduce_pieces(std::span<const T>(all), std::span<T>(expected), pieces,
                                         inv);
      for (int n = 1; n <= world.size(); ++n) {
        testing::FirstRanks sub(world.comm(), n);
        if (!sub.member()) continue;
        INFO(n << " ranks, " << pieces << " pieces of " << width << " values");
        mpi::MpiCommunicator c(sub.comm());
        const auto range = c.range(pieces);
        const std::span<const T> mine(all.data() + range.first * width,
                                      (range.second - range.first) * width);
        std::vector<T> out(width);
        c.reduce_pieces(mine, std::span<T>(out), pieces, inv);
        CHECK(same_bits(out, expected));
        const mpi::Traffic reduce = c.last_traffic();
        std::vector<T> gathered(pieces * width);
        c.all_gather(mine, std::span<T>(gathered), pieces);
        const mpi::Traffic gather = c.last_traffic();
        // What one rank sends, another receives.
        CHECK(summed(reduce.sent, c.comm()) == summed(reduce.received, c.comm()));
        CHECK(summed(gather.sent, c.comm()) == summed(gather.received, c.comm()));
        if (n == 1) CHECK((reduce.sent == 0 && reduce.received == 0));
        // From 3 ranks and as many pieces on, every rank receives less than the gather brings.
        if (n >= 3 && pieces >= static_cast<std::size_t>(n) && width > 3)
          CHECK(reduce.received < gather.received);
      }
    }
}
}  // namespace

TEST_CASE("reduce_pieces sums in piece order on 1 to K ranks, bit for bit", "[mpi][ranks]") {
  mpi::MpiCommunicator world;
  check_reduce<float>(world);
  check_reduce<double>(world);
}
