// Small procedural scene datasets for the training tests (no test split).
#pragma once

#include <lookaround/scenes/scene_dataset.hpp>

namespace lookaround::testing {

template <ViewgridGeometry G>
Dataset<G> scene_splits(std::size_t train, std::size_t val, std::uint64_t seed) {
  SceneDatasetOptions so;
  so.train = train;
  so.val = val;
  so.test = 0;
  so.seed = seed;
  return make_scene_dataset<G>(so);
}

}  // namespace lookaround::testing
