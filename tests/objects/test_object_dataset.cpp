#include <algorithm>
#include <catch2/catch.hpp>
#include <lookaround/objects/object_dataset.hpp>
#include <set>

using namespace lookaround;

TEST_CASE("procedural categories: at least 20, in two disjoint groups", "[procedural]") {
  const auto train = object_category_names(ObjectGroup::training);
  const auto held = object_category_names(ObjectGroup::heldout);
  CHECK(train.size() + held.size() >= 20);
  CHECK(held.size() == 10);  // as ModelNet-10
  std::set<std::string> all(train.begin(), train.end());
  for (const auto& h : held) CHECK(all.insert(h).second);  // no name in both groups
  CHECK(object_category_index(ObjectGroup::heldout, "chair") >= 0);
  CHECK_THROWS_AS(object_category_index(ObjectGroup::training, "chair"), std::out_of_range);
  // Every category builds a valid mesh, inside the unit sphere, and proportions vary per draw.
  for (ObjectGroup g : {ObjectGroup::training, ObjectGroup::heldout})
    for (const auto& c : object_categories(g)) {
      INFO(c.name);
      Rng rng(7);
      const Mesh a = make_object(c, rng), b = make_object(c, rng);
      CHECK_NOTHROW(a.validate());
      float radius = 0;
      for (const auto& v : a.vertices) radius = std::max(radius, v.norm());
      CHECK(radius == Approx(1.0f).epsilon(1e-4));
      CHECK((a.vertices.size() != b.vertices.size() || a.vertices != b.vertices));
    }
}

TEST_CASE("light setup: 2 azimuths x 4 elevations, elevation class from below to above",
          "[procedural]") {
  CHECK(object_light(0, 0).elevation_deg < object_light(1, 0).elevation_deg);
  CHECK(object_light(3, 1).elevation_deg > 45);
  CHECK(object_light(0, 0).elevation_deg < -45);
  CHECK(object_light(2, 0).azimuth_deg != object_light(2, 1).azimuth_deg);
  CHECK_THROWS_AS(object_light(4, 0), std::out_of_range);
}

TEST_CASE("make_object_dataset: splits, labels, determinism", "[procedural][dataset]") {
  using G = modelnet_16;
  ObjectDatasetOptions opt;
  opt.train = 24;
  opt.val = 4;
  opt.test = 12;
  opt.seed = 11;
  opt.settings.voxel_resolution = 32;
  const Dataset<G> d = make_object_dataset<G>(ObjectGroup::heldout, opt);
  CHECK_NOTHROW(d.validate());
  CHECK(d.train.size() == 24);
  CHECK(d.val.size() == 4);
  CHECK(d.test.size() == 12);
  CHECK(d.category_names == object_category_names(ObjectGroup::heldout));
  // Categories in turn, lights in range, areas normalised by the dataset's largest.
  CHECK(d.test.label("category")[3] == 3.0f);
  CHECK(d.test.label("category")[11] == 1.0f);
  float largest = 0;
  std::set<float> lights;
  for (const char* s : {"train", "val", "test"})
    for (std::size_t i = 0; i < d.split(s).size(); ++i) {
      const float a = d.split(s).label("surface_area")[i], l = d.split(s).label("light")[i];
      CHECK(a > 0.0f);
      CHECK(a <= 1.0f);
      largest = std::max(largest, a);
      lights.insert(l);
    }
  CHECK(largest == 1.0f);
  CHECK(lights == std::set<float>{0, 1, 2, 3});
  // The light label is visible: lit from above (class 3), the top views outshine the bottom
  // views; lit from below (class 0), the reverse.
  for (std::size_t i = 0; i < d.train.size(); ++i) {
    const int light = static_cast<int>(d.train.label("light")[i]);
    if (light != 0 && light != 3) continue;
    double top = 0, bottom = 0;
    for (int j = 0; j < G::azimuths; ++j)
      for (int k = 0; k < G::view_size; ++k) {
        top += d.train.viewgrids.data()[d.train.viewgrids.offset(i, G::elevations - 1, j) + k];
        bottom += d.train.viewgrids.data()[d.train.viewgrids.offset(i, 0, j) + k];
      }
    INFO("object " << i << " light " << light);
    CHECK((light == 3 ? top > bottom : bottom > top));
  }
  // The same seed gives identical bytes, whatever the thread count; another seed does not.
  // Made again serially (a parallel_for nested in another runs as one chunk).
  Dataset<G> again;
  parallel_for(0, 2, [&](std::ptrdiff_t lo, std::ptrdiff_t, int) {
    if (lo == 0) again = make_object_dataset<G>(ObjectGroup::heldout, opt);
  });
  CHECK(again.train.viewgrids.storage() == d.train.viewgrids.storage());
  CHECK(again.test.viewgrids.storage() == d.test.viewgrids.storage());
  CHECK(again.train.labels == d.train.labels);
  opt.seed = 12;
  const Dataset<G> other = make_object_dataset<G>(ObjectGroup::heldout, opt);
  CHECK(other.train.viewgrids.storage() != d.train.viewgrids.storage());
}

TEST_CASE("render_objects reports a failing object and keeps the others", "[procedural]") {
  using G = modelnet_16;
  auto source = [](std::size_t i, Rng& rng) -> std::pair<Mesh, int> {
    if (i == 1) throw std::runtime_error("broken mesh");
    return {shapes::cup(rng), 5};
  };
  ViewgridBatch<G, std::uint8_t> out;
  ObjectRenderSettings settings;
  std::size_t calls = 0;
  settings.progress = [&](std::size_t done, std::size_t total) {
    ++calls;
    CHECK(done <= total);
  };
  const auto records = render_objects<G>(3, source, 1, 0, settings, out);
  CHECK(calls == 3);
  CHECK(records[0].ok());
  CHECK(records[1].error == "broken mesh");
  CHECK(records[2].category == 5);
  const DatasetSplit<G> split = object_split<G>(out, records);
  CHECK(split.size() == 2);
  CHECK(split.label("category") == std::vector<float>{5, 5});
}
