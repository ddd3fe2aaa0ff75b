// What the fuzz targets and the seed writer (make_seeds.cpp) agree on.
#pragma once

#include <lookaround/geometry/geometry.hpp>
#include <lookaround/nn/tensor.hpp>
#include <lookaround/sidekicks/one_view_cache.hpp>
#include <memory>

namespace lookaround::fuzz {
/// The key the one-view seeds are written for and the target loads with.
inline constexpr sidekicks::OneViewKey one_view_key{2, 0x0123456789abcdefull,
                                                    0xfedcba9876543210ull};
/// A small model, so that a whole checkpoint stays a small seed.
using CheckpointGeometry = Geometry<2, 4, 8, 8, 1>;
/// Two parameters whose state the checkpoint seeds hold ("w" 2x3, "b" 1x4).
struct SmallParameters {
  std::unique_ptr<nn::Parameter<float>> w, b;
  nn::ParameterList<float> list;
};
inline SmallParameters small_parameters() {
  SmallParameters p;
  p.w = std::make_unique<nn::Parameter<float>>("w", 2, 3);
  p.b = std::make_unique<nn::Parameter<float>>("b", 1, 4);
  p.list = {p.w.get(), p.b.get()};
  return p;
}
/// The HDF5 target's geometry: 128-byte viewgrids.
using Hdf5Geometry = Geometry<1, 2, 8, 8, 1>;
}  // namespace lookaround::fuzz
