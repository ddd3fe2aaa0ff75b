// Procedural scene datasets: many seeded panoramas projected to viewgrids in parallel, and whole
// train/val/test Datasets with "category" labels, for any scene geometry.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lookaround/core/parallel.hpp"
#include "lookaround/core/random.hpp"
#include "lookaround/data/dataset.hpp"
#include "lookaround/scenes/equirectangular.hpp"
#include "lookaround/scenes/scene_generator.hpp"

namespace lookaround {

/// How procedural scenes are turned into viewgrids.
struct SceneRenderOptions {
  double fov_deg = 60.0;   ///< camera field of view (sun360: 60)
  int panorama_width = 0;  ///< 0: recommended_panorama_width<G>(fov_deg); height is width / 2
  double sun_glow = 0;     ///< add_sun_glow's strength, [0, 1]; 0: the scenes as described
};

/// The viewgrids of scenes of the given categories: item k is drawn from
/// derived_rng(seed, stream + k), so the bytes depend only on (seed, stream + k, category) and
/// not on the thread count. Gray geometries (C = 1) get the luminance of the RGB scene.
template <ViewgridGeometry G>
ViewgridBatch<G, std::uint8_t> generate_scene_viewgrids(const std::vector<int>& categories,
                                                        std::uint64_t seed,
                                                        std::uint64_t stream = 0,
                                                        const SceneRenderOptions& options = {}) {
  static_assert(G::channels == 1 || G::channels == 3,
                "generate_scene_viewgrids: scenes are RGB (C = 3) or gray (C = 1)");
  for (int c : categories)
    if (c < 0 || c >= scene_category_count)
      throw std::out_of_range("generate_scene_viewgrids: category " + std::to_string(c) +
                              " is not in [0, " + std::to_string(scene_category_count) + ")");
  const int w = options.panorama_width > 0 ? options.panorama_width
                                           : recommended_panorama_width<G>(options.fov_deg);
  const EquirectangularProjector<G> projector(w, std::max(1, w / 2), options.fov_deg);
  ViewgridBatch<G, std::uint8_t> out(categories.size());
  parallel_for(0, static_cast<std::ptrdiff_t>(categories.size()),
               [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
                 for (std::ptrdiff_t k = lo; k < hi; ++k) {
                   Rng rng = derived_rng(seed, stream + static_cast<std::uint64_t>(k));
                   SceneDescription scene =
                       describe_scene(categories[static_cast<std::size_t>(k)], rng);
                   add_sun_glow(scene, rng, options.sun_glow);
                   const Image pano = render_panorama(scene, projector.panorama_width(),
                                                      projector.panorama_height());
                   if constexpr (G::channels == 1)
                     projector.project(to_gray(pano), out, static_cast<std::size_t>(k));
                   else
                     projector.project(pano, out, static_cast<std::size_t>(k));
                 }
               });
  return out;
}

/// What make_scene_dataset builds.
struct SceneDatasetOptions {
  std::size_t train = 2000, val = 160, test = 160;  ///< viewgrids per split
  std::uint64_t seed = 1;
  int categories = scene_category_count;  ///< use the first this many categories (2 or more)
  SceneRenderOptions render{};
};

/// A train/val/test Dataset of procedural scenes with a "category" label and category_names.
/// Each split holds every category equally often (up to one), in a seeded random order; the
/// splits use disjoint random streams, so no scene is in two splits.
template <ViewgridGeometry G>
Dataset<G> make_scene_dataset(const SceneDatasetOptions& options = {}) {
  if (options.categories < 2 || options.categories > scene_category_count)
    throw std::invalid_argument("make_scene_dataset: categories must be in [2, " +
                                std::to_string(scene_category_count) + "], got " +
                                std::to_string(options.categories));
  Dataset<G> d;
  const auto& names = scene_category_names();
  d.category_names.assign(names.begin(), names.begin() + options.categories);
  const std::size_t counts[3] = {options.train, options.val, options.test};
  for (int s = 0; s < 3; ++s) {
    // Balanced labels, shuffled by Fisher-Yates with the library's portable draws.
    std::vector<int> cats(counts[s]);
    for (std::size_t k = 0; k < cats.size(); ++k)
      cats[k] = static_cast<int>(k % static_cast<std::size_t>(options.categories));
    Rng order = derived_rng(options.seed, (std::uint64_t{3} << 60) + static_cast<std::uint64_t>(s));
    for (std::size_t k = cats.size(); k > 1; --k)
      std::swap(cats[k - 1], cats[uniform_index(order, k)]);
    DatasetSplit<G>& split = d.split(s == 0 ? "train" : s == 1 ? "val" : "test");
    split.viewgrids = generate_scene_viewgrids<G>(
        cats, options.seed, static_cast<std::uint64_t>(s) << 40, options.render);
    split.labels["category"].assign(cats.begin(), cats.end());
  }
  return d;
}

}  // namespace lookaround
