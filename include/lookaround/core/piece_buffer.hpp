// PieceBuffer: the values of work cut into fixed pieces, each process writing the pieces it owns
// (Communicator::range) and every process then holding all of them, piece by piece in order.
#pragma once

#include <cstddef>
#include <span>
#include <utility>
#include <vector>

#include "lookaround/core/communicator.hpp"

namespace lookaround {

/// `pieces` pieces of `stride` values each. With no communicator, or one process, the pieces
/// are written straight into the result and nothing is copied.
template <class T>
class PieceBuffer {
 public:
  PieceBuffer(Communicator* comm, std::size_t pieces, std::size_t stride)
      : comm_(comm && comm->size() > 1 ? comm : nullptr),
        range_(comm ? comm->range(pieces) : std::pair<std::size_t, std::size_t>{0, pieces}),
        pieces_(pieces),
        stride_(stride),
        all_(pieces * stride) {
    if (comm_) own_.resize((range_.second - range_.first) * stride);
  }

  std::size_t first() const { return range_.first; }  ///< this process's pieces: first..last
  std::size_t last() const { return range_.second; }
  bool owns(std::size_t c) const { return c >= range_.first && c < range_.second; }
  /// Where piece c's stride values go; c must be one this process owns.
  T* piece(std::size_t c) {
    return (comm_ ? own_.data() : all_.data() + range_.first * stride_) +
           (c - range_.first) * stride_;
  }
  /// Every piece's values, pieces * stride, the same on every process (a collective call).
  std::vector<T> gather() && {
    if (comm_) comm_->all_gather(std::span<const T>(own_), std::span<T>(all_), pieces_);
    return std::move(all_);
  }

 private:
  Communicator* comm_;
  std::pair<std::size_t, std::size_t> range_;
  std::size_t pieces_, stride_;
  std::vector<T> all_, own_;
};

}  // namespace lookaround
