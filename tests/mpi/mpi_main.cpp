// The MPI tests' main: MPI starts before Catch2 and ends after it; a rank whose cases fail aborts
// the job, so its peers never wait in a collective for it.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>
#include <lookaround/adapters/mpi.hpp>

int main(int argc, char** argv) {
  lookaround::mpi::MpiSession session(argc, argv);
  const int failed = Catch::Session().run(argc, argv);
  if (failed != 0) lookaround::mpi::MpiSession::abort(MPI_COMM_WORLD, "test cases failed");
  return 0;
}
