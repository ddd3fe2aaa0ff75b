// FirstRanks: the first n ranks of an MPI communicator as a communicator of their own, so one
// K-rank job runs the 1-, 2-, ..., K-rank versions of a computation side by side.
#pragma once

#include <mpi.h>

namespace lookaround::testing {

/// Collective over `comm`: ranks below n get the sub-communicator, the others MPI_COMM_NULL
/// (member() false). Freed at scope end.
class FirstRanks {
 public:
  FirstRanks(MPI_Comm comm, int n) {
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_split(comm, rank < n ? 0 : MPI_UNDEFINED, rank, &sub_);
  }
  ~FirstRanks() {
    if (sub_ != MPI_COMM_NULL) MPI_Comm_free(&sub_);
  }
  FirstRanks(const FirstRanks&) = delete;
  FirstRanks& operator=(const FirstRanks&) = delete;
  bool member() const { return sub_ != MPI_COMM_NULL; }
  MPI_Comm comm() const { return sub_; }

 private:
  MPI_Comm sub_ = MPI_COMM_NULL;
};

}  // namespace lookaround::testing
