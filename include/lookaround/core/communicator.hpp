// Communicator: the seam through which training and evaluation spread over processes (MPI's
// ranks, adapters/mpi.hpp), and LocalCommunicator, the one-process default that does nothing.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace lookaround {

/// What a data-parallel run needs from its processes. Work is cut into a number of pieces
/// chosen without looking at the process count (the "canonical" pieces); process r computes the
/// contiguous pieces range(pieces).first .. second, every piece's results are gathered on every
/// process in piece order, and every process then combines them in that order. So results depend
/// on the pieces, never on the number of processes or on message arrival.
///
/// A virtual interface rather than a template policy: it crosses the trainer, the evaluation and
/// the experiment, which would each need one more template parameter; one call per step costs
/// nothing next to a step.
///
/// Contract of an implementation: every collective call is made by every process in the same
/// order with the same sizes (the callers guarantee it: their control flow depends only on
/// replicated state); a failed peer makes the calls throw or end the job, never hang forever.
class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  bool root() const { return rank() == 0; }

  /// all: pieces * stride values; mine: this process's range(pieces) of them (stride values per
  /// piece, pieces in order). Afterwards every process holds every piece's values in `all`.
  virtual void all_gather(std::span<const float> mine, std::span<float> all,
                          std::size_t pieces) = 0;
  virtual void all_gather(std::span<const double> mine, std::span<double> all,
                          std::size_t pieces) = 0;
  virtual void all_gather(std::span<const std::uint64_t> mine, std::span<std::uint64_t> all,
                          std::size_t pieces) = 0;
  /// Every process receives rank 0's values.
  virtual void broadcast(std::span<float> values) = 0;
  virtual void broadcast(std::span<double> values) = 0;
  virtual void broadcast(std::span<std::uint64_t> values) = 0;
  /// Returns once every process has called it (e.g. after rank 0 wrote a file the others read).
  virtual void barrier() = 0;

  /// The pieces [first, second) this process computes: piece counts differ by at most one.
  std::pair<std::size_t, std::size_t> range(std::size_t pieces) const {
    const auto k = static_cast<std::size_t>(size()), r = static_cast<std::size_t>(rank());
    return {pieces * r / k, pieces * (r + 1) / k};
  }

 protected:
  // Checks the sizes every all_gather implementation relies on.
  template <class T>
  std::size_t check_gather(std::span<const T> mine, std::span<T> all, std::size_t pieces) const {
    if (pieces == 0 || all.size() % pieces != 0)
      throw std::invalid_argument("Communicator::all_gather: " + std::to_string(all.size()) +
                                  " values do not split into " + std::to_string(pieces) +
                                  " pieces");
    const std::size_t stride = all.size() / pieces;
    const auto [lo, hi] = range(pieces);
    if (mine.size() != (hi - lo) * stride)
      throw std::invalid_argument("Communicator::all_gather: rank " + std::to_string(rank()) +
                                  " gives " + std::to_string(mine.size()) + " values, its " +
                                  std::to_string(hi - lo) + " pieces hold " +
                                  std::to_string((hi - lo) * stride));
    return stride;
  }
};

/// Implements the typed virtuals once, through the derived class's templates
/// `gather<T>(mine, all, pieces)` and `bcast<T>(values)`, so a communicator writes each once.
template <class Derived>
class TypedCommunicator : public Communicator {
 public:
  void all_gather(std::span<const float> mine, std::span<float> all, std::size_t pieces) override {
    self().gather(mine, all, pieces);
  }
  void all_gather(std::span<const double> mine, std::span<double> all,
                  std::size_t pieces) override {
    self().gather(mine, all, pieces);
  }
  void all_gather(std::span<const std::uint64_t> mine, std::span<std::uint64_t> all,
                  std::size_t pieces) override {
    self().gather(mine, all, pieces);
  }
  void broadcast(std::span<float> values) override { self().bcast(values); }
  void broadcast(std::span<double> values) override { self().bcast(values); }
  void broadcast(std::span<std::uint64_t> values) override { self().bcast(values); }

 private:
  Derived& self() { return static_cast<Derived&>(*this); }
};

/// One process: it computes every piece; gathering is a copy, broadcasting nothing.
class LocalCommunicator final : public TypedCommunicator<LocalCommunicator> {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void barrier() override {}

 private:
  friend class TypedCommunicator<LocalCommunicator>;
  template <class T>
  void gather(std::span<const T> mine, std::span<T> all, std::size_t pieces) {
    check_gather(mine, all, pieces);
    if (mine.data() != all.data()) std::copy(mine.begin(), mine.end(), all.begin());
  }
  template <class T>
  void bcast(std::span<T>) {}
};

/// Throws on every process, naming the ranks that differ from rank 0, unless every process
/// gives the same value (a fingerprint of the build, geometry or data set: `what` names it).
inline void check_same(Communicator& comm, std::uint64_t value, const std::string& what) {
  std::vector<std::uint64_t> all(static_cast<std::size_t>(comm.size()));
  const std::uint64_t mine[1] = {value};
  comm.all_gather(std::span<const std::uint64_t>(mine), std::span<std::uint64_t>(all), all.size());
  std::string differ;
  for (std::size_t r = 1; r < all.size(); ++r)
    if (all[r] != all[0]) differ += (differ.empty() ? "" : ", ") + std::to_string(r);
  if (!differ.empty())
    throw std::runtime_error("lookaround: the " + what + " of rank(s) " + differ +
                             " differs from rank 0's (" + std::to_string(comm.size()) +
                             " ranks): every rank must run the same build on the same data");
}

/// The process-wide default: a LocalCommunicator.
inline Communicator& local_communicator() {
  static LocalCommunicator c;
  return c;
}

}  // namespace lookaround
