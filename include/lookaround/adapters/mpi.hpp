// MPI adapter: MpiCommunicator (a Communicator over an MPI communicator, for data-parallel
// training and sharded evaluation) and MpiSession (MPI's start and end, and a failing rank
// ending the whole job). Link lookaround::mpi (CMake option LOOKAROUND_WITH_MPI).
#pragma once

#include <mpi.h>

#include <algorithm>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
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

/// The bytes one process sent to and received from the others, counted as if each collective
/// sent every value straight to each process that needs it (its own part not counted). MPI's
/// algorithms may forward values (a tree broadcast's inner nodes send more), but for the
/// exchanges of a step, whose parts are balanced, a ring or pairwise exchange moves these.
struct Traffic {
  std::uint64_t sent = 0, received = 0;
  Traffic& operator+=(const Traffic& o) {
    sent += o.sent;
    received += o.received;
    return *this;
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

  void barrier() override {
    detail::check(MPI_Barrier(comm_), "MPI_Barrier");
    last_ = {};
  }

  /// This process's traffic in the last collective call, and summed since construction or
  /// reset_traffic() (what benchmarks and tests read per step).
  const Traffic& last_traffic() const { return last_; }
  const Traffic& total_traffic() const { return total_; }
  void reset_traffic() { total_ = last_ = {}; }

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
    const std::size_t others = static_cast<std::size_t>(size_) - 1;
    count<T>(mine.size() * others, all.size() - mine.size());
  }

  // The ordered reduce-scatter, then an all-gather. The out.size() values split into size()
  // contiguous segments, segment r owned by rank r. (1) Every rank sends each owner its
  // pieces' slices of the owner's segment (MPI_Alltoallv); the slices arrive in rank order,
  // which is piece order, since ranks own contiguous, increasing pieces. (2) Each owner sums
  // its segment over all pieces in piece order, in double from 0.0, and scales and rounds it to
  // T there. (3) The rounded segments are all-gathered into out. Step 3 sends the final T
  // values rather than the double sums: T(sum * scale) is one correctly rounded IEEE operation
  // on the same double on any rank, so it gives the same bits as the gather-then-sum on every
  // rank, and floats halve that step's bytes. Per rank and direction that is about
  // (pieces / size + 1) x out.size() x (size - 1) / size values, against the gather's
  // (pieces - pieces / size) x out.size().
  template <class T>
  void reduce(std::span<const T> mine, std::span<T> out, std::size_t pieces, double scale) {
    check_reduce(mine, out, pieces);
    if (size_ == 1) {  // nothing to exchange: LocalCommunicator's sum, without the copies
      sum_pieces(mine.data(), pieces, out.size(), out, scale);
      count<T>(0, 0);
      return;
    }
    const std::size_t width = out.size(), k = static_cast<std::size_t>(size_);
    const auto me = static_cast<std::size_t>(rank_);
    const std::size_t lo = pieces * me / k, own = pieces * (me + 1) / k - lo;
    const auto seg = [&](std::size_t r) { return width * r / k; };  // segment r: seg(r)..seg(r+1)
    const std::size_t my_lo = seg(me), my_n = seg(me + 1) - my_lo;
    std::vector<T>& send = buffer<T>(0);
    std::vector<T>& recv = buffer<T>(1);
    send.resize(mine.size());
    recv.resize(pieces * my_n);
    std::vector<int> scounts(k), sdispls(k), rcounts(k), rdispls(k);
    T* to = send.data();
    for (std::size_t r = 0; r < k; ++r) {
      const std::size_t a = seg(r), n = seg(r + 1) - a;
      scounts[r] = detail::checked_count(own * n, "reduce_pieces");
      sdispls[r] = detail::checked_count(own * a, "reduce_pieces");
      for (std::size_t c = 0; c < own; ++c)
        to = std::copy(mine.data() + c * width + a, mine.data() + c * width + a + n, to);
      const std::size_t plo = pieces * r / k, phi = pieces * (r + 1) / k;
      rcounts[r] = detail::checked_count((phi - plo) * my_n, "reduce_pieces");
      rdispls[r] = detail::checked_count(plo * my_n, "reduce_pieces");
    }
    detail::check(
        MPI_Alltoallv(send.data(), scounts.data(), sdispls.data(), detail::datatype<T>(),
                      recv.data(), rcounts.data(), rdispls.data(), detail::datatype<T>(), comm_),
        "MPI_Alltoallv");
    sum_pieces(recv.data(), pieces, my_n, out.subspan(my_lo, my_n), scale);
    std::vector<int> counts(k), offsets(k);
    for (std::size_t r = 0; r < k; ++r) {
      counts[r] = detail::checked_count(seg(r + 1) - seg(r), "reduce_pieces");
      offsets[r] = detail::checked_count(seg(r), "reduce_pieces");
    }
    detail::check(MPI_Allgatherv(MPI_IN_PLACE, 0, detail::datatype<T>(), out.data(), counts.data(),
                                 offsets.data(), detail::datatype<T>(), comm_),
                  "MPI_Allgatherv");
    const std::size_t others = k - 1;
    count<T>(mine.size() - own * my_n + my_n * others, recv.size() - own * my_n + width - my_n);
  }

  template <class T>
  void bcast(std::span<T> values) {
    detail::check(MPI_Bcast(values.data(), detail::checked_count(values.size(), "broadcast"),
                            detail::datatype<T>(), 0, comm_),
                  "MPI_Bcast");
    const std::size_t others = static_cast<std::size_t>(size_) - 1;
    if (root())
      count<T>(values.size() * others, 0);
    else
      count<T>(0, values.size());
  }

  template <class T>
  void count(std::size_t sent, std::size_t received) {
    last_ = {sent * sizeof(T), received * sizeof(T)};
    total_ += last_;
  }
  // reduce_pieces' scratch (0: packed slices to send, 1: received slices), kept between steps.
  template <class T>
  std::vector<T>& buffer(std::size_t which) {
    if constexpr (std::is_same_v<T, float>)
      return float_buffers_[which];
    else
      return double_buffers_[which];
  }

  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  Traffic last_, total_;
  std::vector<float> float_buffers_[2];
  std::vector<double> double_buffers_[2];
};

}  // namespace lookaround::mpi
