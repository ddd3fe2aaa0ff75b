// Object datasets: objects rendered into viewgrids under the paper's light setup, with the labels
// "category", "light" and "surface_area", and whole procedural train/val/test Datasets.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "lookaround/core/parallel.hpp"
#include "lookaround/core/random.hpp"
#include "lookaround/data/dataset.hpp"
#include "lookaround/objects/procedural_objects.hpp"
#include "lookaround/objects/renderer.hpp"
#include "lookaround/objects/voxel_grid.hpp"

namespace lookaround {

/// The light-source task's setup: one light at one of 2 azimuths x 4 elevations relative to the
/// object; the elevation index (0 = from below .. 3 = from above) is the "light" label.
inline constexpr std::array<double, 4> light_elevations_deg{-67.5, -22.5, 22.5, 67.5};
inline constexpr std::array<double, 2> light_azimuths_deg{45.0, 225.0};

/// The light of an object's light class (the pose task's label).
inline Light object_light(int elevation_class, int azimuth_class) {
  if (elevation_class < 0 || elevation_class > 3 || azimuth_class < 0 || azimuth_class > 1)
    throw std::out_of_range("object_light: classes are elevation 0..3 and azimuth 0..1");
  return {light_elevations_deg[static_cast<std::size_t>(elevation_class)],
          light_azimuths_deg[static_cast<std::size_t>(azimuth_class)]};
}

/// One object view's light and pose settings.
struct ObjectRenderSettings {
  RenderOptions render;
  int voxel_resolution = 50;
  /// Called as objects finish (done, total), from worker threads but never concurrently.
  std::function<void(std::size_t, std::size_t)> progress;
};

/// What became of one object: its labels, or the reason it could not be made.
struct ObjectRecord {
  int category = -1;
  int light = -1;           ///< elevation class 0..3
  int light_azimuth = -1;   ///< azimuth class 0..1
  double surface_area = 0;  ///< raw voxel count
  std::string error;        ///< non-empty: the object failed and its viewgrid is blank
  bool ok() const { return error.empty(); }
};

/// Renders `count` objects into `out` (resized to count). source(i, rng) returns object i's mesh
/// and category; rng is derived from (seed, stream_base + i) and is then used to draw the light,
/// so results depend neither on the thread count nor on the order of work. Any exception from
/// the source, normalisation or voxelisation marks only that object as failed.
template <ViewgridGeometry G, class Source>
std::vector<ObjectRecord> render_objects(std::size_t count, Source&& source, std::uint64_t seed,
                                         std::uint64_t stream_base,
                                         const ObjectRenderSettings& settings,
                                         ViewgridBatch<G, std::uint8_t>& out) {
  static_assert(G::channels == 1, "render_objects: object views are grayscale (1 channel)");
  settings.render.validate();
  out = ViewgridBatch<G, std::uint8_t>(count);
  std::vector<ObjectRecord> records(count);
  std::mutex progress_mutex;
  std::size_t done = 0;
  parallel_for(0, static_cast<std::ptrdiff_t>(count),
               [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
                 Renderer renderer(settings.render);
                 for (std::ptrdiff_t k = lo; k < hi; ++k) {
                   const auto i = static_cast<std::size_t>(k);
                   ObjectRecord& rec = records[i];
                   try {
                     Rng rng = derived_rng(seed, stream_base + i);
                     std::pair<Mesh, int> item = source(i, rng);
                     Mesh& mesh = item.first;
                     normalize_to_unit_sphere(mesh);
                     rec.light = uniform_int(rng, 4);
                     rec.light_azimuth = uniform_int(rng, 2);
                     renderer.render_viewgrid<G>(mesh, object_light(rec.light, rec.light_azimuth),
                                                 out.data() + i * G::grid_size);
                     rec.surface_area =
                         static_cast<double>(voxel_surface_area(mesh, settings.voxel_resolution));
                     rec.category = item.second;
                   } catch (const std::exception& e) {
                     rec = ObjectRecord{};
                     rec.error = e.what();
                     std::fill_n(out.data() + i * G::grid_size, G::grid_size, std::uint8_t{0});
                   }
                   if (settings.progress) {
                     std::lock_guard lock(progress_mutex);
                     settings.progress(++done, count);
                   }
                 }
               });
  return records;
}

/// A split of the objects whose records are ok, with "category", "light" and raw
/// "surface_area" labels (normalise with normalize_surface_area once every split is made).
template <ViewgridGeometry G>
DatasetSplit<G> object_split(const ViewgridBatch<G, std::uint8_t>& rendered,
                             const std::vector<ObjectRecord>& records) {
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < records.size(); ++i)
    if (records[i].ok()) keep.push_back(i);
  DatasetSplit<G> split{rendered.select(keep), {}};
  auto& cat = split.labels["category"];
  auto& light = split.labels["light"];
  auto& area = split.labels["surface_area"];
  for (std::size_t i : keep) {
    cat.push_back(static_cast<float>(records[i].category));
    light.push_back(static_cast<float>(records[i].light));
    area.push_back(static_cast<float>(records[i].surface_area));
  }
  return split;
}

/// Divides every split's "surface_area" by the largest over the dataset, so values lie in
/// (0, 1]. Dividing by the maximum (not min-max) keeps every area positive, which the task's
/// relative error ((m_g - m_p) / m_g)^2 needs.
template <ViewgridGeometry G>
void normalize_surface_area(Dataset<G>& data) {
  float largest = 0;
  for (const char* name : {"train", "val", "test"})
    if (data.split(name).has_label("surface_area"))
      for (float v : data.split(name).label("surface_area")) largest = std::max(largest, v);
  if (!(largest > 0)) return;
  for (const char* name : {"train", "val", "test"}) {
    auto& split = data.split(name);
    if (split.has_label("surface_area"))
      for (float& v : split.labels["surface_area"]) v /= largest;
  }
}

/// What make_object_dataset builds: split sizes, seed, rendering.
struct ObjectDatasetOptions {
  std::size_t train = 600, val = 60, test = 120;  ///< objects per split
  std::uint64_t seed = 1;
  ObjectRenderSettings settings;
};

/// A procedural object dataset of one group: categories in turn (object i of a split has
/// category i mod the number of categories), random proportions and light per object, every
/// object rendered at each of G's elevations and azimuths.
template <ViewgridGeometry G>
Dataset<G> make_object_dataset(ObjectGroup group, const ObjectDatasetOptions& options = {}) {
  const auto& cats = object_categories(group);
  Dataset<G> data;
  data.category_names = object_category_names(group);
  const std::array<std::pair<const char*, std::size_t>, 3> sizes{
      {{"train", options.train}, {"val", options.val}, {"test", options.test}}};
  for (std::size_t s = 0; s < sizes.size(); ++s) {
    auto source = [&](std::size_t i, Rng& rng) {
      const int c = static_cast<int>(i % cats.size());
      return std::pair<Mesh, int>(cats[static_cast<std::size_t>(c)].build(rng), c);
    };
    ViewgridBatch<G, std::uint8_t> rendered;
    const auto records =
        render_objects<G>(sizes[s].second, source, options.seed,
                          static_cast<std::uint64_t>(s) << 40, options.settings, rendered);
    for (const auto& r : records)
      if (!r.ok())
        throw std::logic_error("make_object_dataset: a procedural object failed: " + r.error);
    data.split(sizes[s].first) = object_split<G>(rendered, records);
  }
  normalize_surface_area(data);
  return data;
}

}  // namespace lookaround
