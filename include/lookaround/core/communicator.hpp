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

/// out[j] = T(sum over pieces c in order of double(first[c * stride + j]), from 0.0, times
/// scale): the one summation every reduce_pieces implementation uses. Blocked over j (the
/// running sums sit on the stack), which keeps each value's order of additions.
template <class T>
void sum_pieces(const T* first, std::size_t pieces, std::size_t stride, std::span<T> out,
                double scale) {
  constexpr std::size_t block = 512;
  double acc[block];
  for (std::size_t j0 = 0; j0 < out.size(); j0 += block) {
    const std::size_t n = std::min(block, out.size() - j0);
    std::fill(acc, acc + n, 0.0);
    for (std::size_t c = 0; c < pieces; ++c) {
      const T* in = first + c * stride + j0;
      for (std::size_t j = 0; j < n; ++j) acc[j] += static_cast<double>(in[j]);
    }
    for (std::size_t j = 0; j < n; ++j) out[j0 + j] = static_cast<T>(acc[j] * scale);
  }
}

/// What a data-parallel run needs from its processes. Work is cut into a number of pieces
/// chosen without looking at the process count (the "canonical" pieces); process r computes the
/// contiguous pieces range(pieces).first .. second, and every piece's results are gathered on
/// every process in piece order and combined there in that order (all_gather), or summed in piece
/// order without gathering them (reduce_pieces). So results depend on the pieces, never on the
/// number of processes or on message arrival.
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
  /// The piece-order sum of every piece, without gathering the pieces: mine holds this
  /// process's range(pieces) pieces of out.size() values each (pieces in order); afterwards
  /// every process holds out[j] = T((((0.0 + p0[j]) + p1[j]) + ... + p_last[j]) * scale), the
  /// sum taken in double from 0.0 in piece order, so the result depends on the pieces alone,
  /// never on the process count. out must not overlap mine. The default gathers every piece
  /// (all_gather) and sums; MpiCommunicator sums each segment of out on one process and moves
  /// about (pieces / size + 1) pieces' worth per process instead of `pieces`.
  virtual void reduce_pieces(std::span<const float> mine, std::span<float> out, std::size_t pieces,
                             double scale = 1.0) {
    gather_then_sum(mine, out, pieces, scale);
  }
  virtual void reduce_pieces(std::span<const double> mine, std::span<double> out,
                             std::size_t pieces, double scale = 1.0) {
    gather_then_sum(mine, out, pieces, scale);
  }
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
  // Checks reduce_pieces' sizes: mine holds this process's pieces of out.size() values.
  template <class T>
  void check_reduce(std::span<const T> mine, std::span<T> out, std::size_t pieces) const {
    if (pieces == 0) throw std::invalid_argument("Communicator::reduce_pieces: no pieces");
    const auto [lo, hi] = range(pieces);
    if (mine.size() != (hi - lo) * out.size())
      throw std::invalid_argument(
          "Communicator::reduce_pieces: rank " + std::to_string(rank()) + " gives " +
          std::to_string(mine.size()) + " values, its " + std::to_string(hi - lo) + " pieces of " +
          std::to_string(out.size()) + " hold " + std::to_string((hi - lo) * out.size()));
  }

 private:
  template <class T>
  void gather_then_sum(std::span<const T> mine, std::span<T> out, std::size_t pieces,
                       double scale) {
    check_reduce(mine, out, pieces);
    std::vector<T> all(pieces * out.size());
    all_gather(mine, std::span<T>(all), pieces);
    sum_pieces(all.data(), pieces, out.size(), out, scale);
  }
};

/// Implements the typed virtuals once, through the derived class's templates
/// `gather<T>(mine, all, pieces)`, `reduce<T>(mine, out, pieces, scale)` and `bcast<T>(values)`,
/// so a communicator writes each once.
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
  void reduce_pieces(std::span<const float> mine, std::span<float> out, std::size_t pieces,
                     double scale = 1.0) override {
    self().reduce(mine, out, pieces, scale);
  }
  void reduce_pieces(std::span<const double> mine, std::span<double> out, std::size_t pieces,
                     double scale = 1.0) override {
    self().reduce(mine, out, pieces, scale);
  }
  void broadcast(std::span<float> values) override { self().bcast(values); }
  void broadcast(std::span<double> values) override { self().bcast(values); }
  void broadcast(std::span<std::uint64_t> values) override { self().bcast(values); }

 private:
  Derived& self() { return static_cast<Derived&>(*this); }
};

/// One process: it computes every piece; gathering is a copy, reducing the ordered sum,
/// broadcasting nothing.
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
  void reduce(std::span<const T> mine, std::span<T> out, std::size_t pieces, double scale) {
    check_reduce(mine, out, pieces);
    sum_pieces(mine.data(), pieces, out.size(), out, scale);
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
