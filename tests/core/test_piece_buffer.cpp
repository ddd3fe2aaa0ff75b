// PieceBuffer on one process: every piece is owned, written in place, and gathered in order.
#include <catch2/catch.hpp>
#include <lookaround/core/piece_buffer.hpp>

using namespace lookaround;

TEST_CASE("a piece buffer on one process holds its pieces in order", "[core][communicator]") {
  for (Communicator* comm : {static_cast<Communicator*>(nullptr), &local_communicator()}) {
    PieceBuffer<double> b(comm, 3, 2);
    CHECK(b.first() == 0);
    CHECK(b.last() == 3);
    CHECK(b.owns(2));
    CHECK_FALSE(b.owns(3));
    for (std::size_t c = 0; c < 3; ++c) {
      b.piece(c)[0] = 10.0 * c;
      b.piece(c)[1] = 10.0 * c + 1;
    }
    CHECK(std::move(b).gather() == std::vector<double>{0, 1, 10, 11, 20, 21});
  }
}
