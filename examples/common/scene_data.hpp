// The procedural scenes both scene programs run on (lookaround_sun360 and the 16 x 16 recipe
// benchmark): train / val / test splits of make_scene_dataset for any scene geometry, and the
// scenes' own flag (--sun-glow).
#pragma once

#include <lookaround/scenes/scene_dataset.hpp>

#include "run_example.hpp"

namespace lookaround::examples {

/// Declares the procedural scenes' flags.
inline void scene_flags(adapters::ExperimentFlags& flags) {
  flags.option("sun-glow", "0",
               "procedural scenes: strength in [0, 1] of a sun glow from a random azimuth (sky "
               "whiter towards it, sky and ground darker away), so that views differ by azimuth "
               "where no shape stands (0: none)");
}

template <ViewgridGeometry G>
MakeData<G> procedural_scenes(std::string description) {
  return [description](std::size_t train, std::size_t val, std::size_t test, std::uint64_t seed,
                       const adapters::ExperimentFlags& flags) {
    SceneDatasetOptions so;
    so.train = train;
    so.val = val;
    so.test = test;
    so.seed = seed;
    const double glow = adapters::flag_values::real("sun-glow", flags.value("sun-glow"), true);
    if (glow > 1)
      throw std::invalid_argument("--sun-glow must lie in [0, 1], got " + flags.value("sun-glow"));
    so.render.sun_glow = glow;
    ExampleData<G> d;
    d.train = make_scene_dataset<G>(so);
    d.test = d.train.test.viewgrids;
    d.test_description =
        description + (glow > 0 ? " with a sun glow of " + flags.value("sun-glow") : "");
    return d;
  };
}

}  // namespace lookaround::examples
