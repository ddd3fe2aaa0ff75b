// ViewgridBatch: many viewgrids in one contiguous block laid out (count, N, M, C, H, W) like the
// published HDF5 files, with single viewgrids, views and channels exposed as Eigen maps.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/geometry/geometry.hpp"

namespace lookaround {

/// Many viewgrids in one block laid out (count, N, M, C, H, W).
template <ViewgridGeometry G, class Scalar>
class ViewgridBatch {
 public:
  using geometry = G;
  using scalar = Scalar;
  /// One viewgrid as a flat array of N*M*C*H*W values.
  using GridMap = Eigen::Map<Eigen::Array<Scalar, G::grid_size, 1>>;
  using ConstGridMap = Eigen::Map<const Eigen::Array<Scalar, G::grid_size, 1>>;
  /// One view as a flat array of C*H*W values (channel-major, then rows).
  using ViewMap = Eigen::Map<Eigen::Array<Scalar, G::view_size, 1>>;
  using ConstViewMap = Eigen::Map<const Eigen::Array<Scalar, G::view_size, 1>>;
  /// One channel of one view as an H x W row-major image.
  using ChannelMap = Eigen::Map<Eigen::Matrix<Scalar, G::height, G::width, Eigen::RowMajor>>;
  using ConstChannelMap =
      Eigen::Map<const Eigen::Matrix<Scalar, G::height, G::width, Eigen::RowMajor>>;

  ViewgridBatch() = default;
  explicit ViewgridBatch(std::size_t count, Scalar fill = Scalar(0))
      : count_(count), data_(count * G::grid_size, fill) {}
  /// Adopts a flat block of count * N*M*C*H*W values.
  ViewgridBatch(std::size_t count, std::vector<Scalar> data)
      : count_(count), data_(std::move(data)) {
    if (data_.size() != count * static_cast<std::size_t>(G::grid_size))
      throw std::invalid_argument("ViewgridBatch: " + std::to_string(data_.size()) +
                                  " values do not make " + std::to_string(count) +
                                  " viewgrids of " + std::to_string(G::grid_size));
  }

  std::size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  /// Holds `count` viewgrids: new ones zero, kept ones unchanged, the storage kept when it
  /// shrinks (so a buffer reused for batches of one size allocates once).
  void resize(std::size_t count) {
    data_.resize(count * G::grid_size);
    count_ = count;
  }
  Scalar* data() { return data_.data(); }
  const Scalar* data() const { return data_.data(); }
  const std::vector<Scalar>& storage() const { return data_; }

  /// Offset of element (item, elevation, azimuth, channel, row, col) in the flat block.
  static constexpr std::size_t offset(std::size_t item, int e, int a, int c = 0, int y = 0,
                                      int x = 0) {
    return item * G::grid_size + static_cast<std::size_t>(G::view_index(e, a)) * G::view_size +
           static_cast<std::size_t>((c * G::height + y) * G::width + x);
  }

  Scalar& operator()(std::size_t item, int e, int a, int c, int y, int x) {
    return data_[offset(item, e, a, c, y, x)];
  }
  Scalar operator()(std::size_t item, int e, int a, int c, int y, int x) const {
    return data_[offset(item, e, a, c, y, x)];
  }

  GridMap grid(std::size_t item) { return GridMap(data_.data() + checked(item) * G::grid_size); }
  ConstGridMap grid(std::size_t item) const {
    return ConstGridMap(data_.data() + checked(item) * G::grid_size);
  }
  ViewMap view(std::size_t item, int e, int a) {
    return ViewMap(data_.data() + offset(checked(item), e, a));
  }
  ConstViewMap view(std::size_t item, int e, int a) const {
    return ConstViewMap(data_.data() + offset(checked(item), e, a));
  }
  ChannelMap channel(std::size_t item, int e, int a, int c) {
    return ChannelMap(data_.data() + offset(checked(item), e, a, c));
  }
  ConstChannelMap channel(std::size_t item, int e, int a, int c) const {
    return ConstChannelMap(data_.data() + offset(checked(item), e, a, c));
  }

  /// Appends one viewgrid given as N*M*C*H*W values.
  template <class Derived>
  void push_back(const Eigen::DenseBase<Derived>& grid_values) {
    if (grid_values.size() != G::grid_size)
      throw std::invalid_argument("ViewgridBatch::push_back: expected " +
                                  std::to_string(G::grid_size) + " values, got " +
                                  std::to_string(grid_values.size()));
    data_.resize(data_.size() + G::grid_size);
    ++count_;
    grid(count_ - 1) = grid_values.derived().template cast<Scalar>().array();
  }

  /// A new batch holding the items at `indices`, in that order.
  ViewgridBatch select(const std::vector<std::size_t>& indices) const {
    ViewgridBatch out(indices.size());
    for (std::size_t k = 0; k < indices.size(); ++k) out.grid(k) = grid(indices[k]);
    return out;
  }

 private:
  std::size_t checked(std::size_t item) const {
    if (item >= count_)
      throw std::out_of_range("ViewgridBatch: item " + std::to_string(item) + " of " +
                              std::to_string(count_));
    return item;
  }
  std::size_t count_ = 0;
  std::vector<Scalar> data_;
};

/// One owning viewgrid: a batch of one.
template <ViewgridGeometry G, class Scalar>
using Viewgrid = ViewgridBatch<G, Scalar>;

}  // namespace lookaround
