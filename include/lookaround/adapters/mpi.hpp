// MPI adapter: MpiCommunicator (a Communicator over an MPI communicator, for data-parallel
// training and sharded evaluation) and MpiSession (MPI's start and end, and a failing rank
// ending the whole job). Link lookaround::mpi (CMake option LOOKAROUND_WITH_MPI).
#pragma once

#include <mpi.h>

#include <climits>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/core/communicator.hpp"

namespace lookaround::mpi {

namespace detail {
template <class T>
MPI_Datatype datatype();
template <>
inline MPI_Datatype datatype<float>() {
  return MPI_FLOAT;
}
template <>
inline MPI_Datatype datatype<double>() {
  return MPI_DOUBLE;
}
template <>
inline MPI_Datatype datatype<std::uint64_t>() {
  return MPI_UINT64_T;
}

inline int checked_count(std::size_t n, const char* what) {
  if (n > static_cast<std::size_t>(INT_MAX))
    throw std::length_error(std::string("lookaround::mpi: ") + what + " of " + std::to_string(n) +
                            " values exceeds MPI's int count");
  return static_cast<int>(n);
}

inline void check(int code, const char* call) {
  if (code == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int len = 0;
  MPI_Error_string(code, text, &len);
  throw std::runtime_error(std::string("lookaround::mpi: ") + call +
                           " failed: " + std::string(text, static_cast<std::size_t>(len)));
}
}  // namespace detail

/// Starts MPI (thread level "funneled": only the thread that made the session calls MPI; the
/// worker threads of parallel_for never do) and ends it. One per process, before any
/// MpiCommunicator.
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv) {
    int provided = 0;
    detail::check(MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  }
  ~MpiSession() {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Finalize();
  }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  /// Runs main(); an exception on any rank prints "rank r of K: what" and aborts the whole job
  /// with status 1 (MPI_Abort), so the other ranks, blocked in a collective, do not wait for
  /// ever. Returns main's status.
  template <class F>
  static int run(F&& main, MPI_Comm comm = MPI_COMM_WORLD) {
    try {
      return main();
    } catch (const std::exception& e) {
      abort(comm, e.what());
    } catch (...) {
      abort(comm, "unknown exception");
    }
    return 1;
  }
  /// Prints why on stderr, naming the rank, and ends every rank of comm with status 1.
  [[noreturn]] static void abort(MPI_Comm comm, const std::string& why) {
    int rank = -1, size = 0;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    std::fprintf(stderr, "lookaround: rank %d of %d failed: %s\n", rank, size, why.c_str());
    std::fflush(stderr);
    MPI_Abort(comm, 1);
    std::abort();  // MPI_Abort does not return; this keeps [[noreturn]] honest
  }
};

/// A Communicator over the processes of an MPI communicator (MPI_COMM_WORLD by default, or
/// MPI_COMM_SELF for a one-process reference). Errors come back as exceptions rather than
/// MPI's default abort, so they carry a message; a dead peer still ends the job through mpirun.
class MpiCommunicator final : public TypedCommunicator<MpiCommunicator> {
 public:
  explicit MpiCommunicator(MPI_Comm comm = MPI_COMM_WORLD) : comm_(comm) {
    int initialized = 0;
    MPI_Initialized(&initialized);
    if (!initialized)
      throw std::logic_error("MpiCommunicator: MPI is not initialised (make an MpiSession first)");
    detail::check(MPI_Comm_set_errhandler(comm_, MPI_ERRORS_RETURN), "MPI_Comm_set_errhandler");
    detail::check(MPI_Comm_rank(comm_, &rank_), "MPI_Comm_rank");
    detail::check(MPI_Comm_size(comm_, &size_), "MPI_Comm_size");
  }

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  MPI_Comm comm() const { return comm_; }

  void barrier() override { detail::check(MPI_Barrier(comm_), "MPI_Barrier"); }

 private:
  friend class TypedCommunicator<MpiCommunicator>;
  template <class T>
  void gather(std::span<const T> mine, std::span<T> all, std::size_t pieces) {
    const std::size_t stride = check_gather(mine, all, pieces);
    // Each rank's pieces land at their place in `all`: the order is fixed by the piece index,
    // not by arrival.
    std::vector<int> counts(static_cast<std::size_t>(size_)), offsets(counts.size());
    for (int r = 0; r < size_; ++r) {
      const auto ru = static_cast<std::size_t>(r), k = static_cast<std::size_t>(size_);
      const std::size_t lo = pieces * ru / k, hi = pieces * (ru + 1) / k;
      counts[ru] = detail::checked_count((hi - lo) * stride, "all_gather");
      offsets[ru] = detail::checked_count(lo * stride, "all_gather");
    }
    detail::check(
        MPI_Allgatherv(mine.data(), counts[static_cast<std::size_t>(rank_)], detail::datatype<T>(),
                       all.data(), counts.data(), offsets.data(), detail::datatype<T>(), comm_),
        "MPI_Allgatherv");
  }
  template <class T>
  void bcast(std::span<T> values) {
    detail::check(MPI_Bcast(values.data(), detail::checked_count(values.size(), "broadcast"),
                            detail::datatype<T>(), 0, comm_),
                  "MPI_Bcast");
  }

  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
};

}  // namespace lookaround::mpi
