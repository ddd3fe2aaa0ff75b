// The procedural scenes both scene programs run on (lookaround_sun360 and the 16 x 16 recipe
// benchmark): train / val / test splits of make_scene_dataset for any scene geometry.
#pragma once

#include <lookaround/scenes/scene_dataset.hpp>

#include "run_example.hpp"

namespace lookaround::examples {

template <ViewgridGeometry G>
auto procedural_scenes(std::string description) {
  return [description](std::size_t train, std::size_t val, std::size_t test, std::uint64_t seed) {
    SceneDatasetOptions so;
    so.train = train;
    so.val = val;
    so.test = test;
    so.seed = seed;
    ExampleData<G> d;
    d.train = make_scene_dataset<G>(so);
    d.test = d.train.test.viewgrids;
    d.test_description = description;
    return d;
  };
}

}  // namespace lookaround::examples
