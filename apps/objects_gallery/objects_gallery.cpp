// Draws the gallery of procedural objects (docs/objects_gallery.png): one modelnet viewgrid per
// category, training group first, then the held-out group, the light class cycling 0..3.
#include <cstdio>
#include <exception>
#include <lookaround/io/png.hpp>
#include <lookaround/objects/object_dataset.hpp>
#include <string>

using namespace lookaround;

int main(int argc, char** argv) {
  std::string out = "docs/objects_gallery.png";
  std::uint64_t seed = 2;
  int scale = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf(
          "usage: %s [--seed S] [--scale K] [OUTPUT.png]\n"
          "  draws one procedural object per category as its modelnet viewgrid: 6 elevations\n"
          "  (the highest, looking down from above, at the top) x 10 azimuths (counter-clockwise\n"
          "  seen from above, left to right) of 32 x 32 grayscale views. Category k is lit by\n"
          "  light class k mod 4 (0 = from below .. 3 = from above). Default output: %s\n",
          argv[0], out.c_str());
      return 0;
    }
    if (a == "--seed" && i + 1 < argc)
      seed = std::stoull(argv[++i]);
    else if (a == "--scale" && i + 1 < argc)
      scale = std::max(1, std::min(4, std::stoi(argv[++i])));
    else if (!a.empty() && a[0] != '-')
      out = a;
    else {
      std::fprintf(stderr, "objects_gallery: unknown argument '%s' (see --help)\n", a.c_str());
      return 2;
    }
  }
  try {
    using G = modelnet;
    std::vector<std::pair<ObjectCategory, const char*>> cats;
    for (const auto& c : object_categories(ObjectGroup::training)) cats.emplace_back(c, "train");
    for (const auto& c : object_categories(ObjectGroup::heldout)) cats.emplace_back(c, "held-out");
    const int columns = 4, label = 18, gap = 12;
    const ViewgridPictureOptions opts{scale, 1, {255}};
    const int grid_w = G::azimuths * (G::width * scale + 1) + 1;
    const int grid_h = G::elevations * (G::height * scale + 1) + 1;
    const int rows = (static_cast<int>(cats.size()) + columns - 1) / columns;
    Image gallery(gap + columns * (grid_w + gap), gap + rows * (label + grid_h + gap), 1, 255);
    std::vector<Mesh> meshes;
    std::vector<Light> lights;
    for (std::size_t k = 0; k < cats.size(); ++k) {
      Rng rng = derived_rng(seed, k);
      meshes.push_back(make_object(cats[k].first, rng));
      lights.push_back(object_light(static_cast<int>(k % 4), static_cast<int>(k / 4 % 2)));
    }
    const auto grids = render_viewgrids<G>(meshes, lights);
    for (std::size_t k = 0; k < cats.size(); ++k) {
      const int x = gap + static_cast<int>(k) % columns * (grid_w + gap);
      const int y = gap + static_cast<int>(k) / columns * (label + grid_h + gap);
      const std::string text = std::string(cats[k].first.name) + "  " + cats[k].second +
                               "  light " + std::to_string(k % 4);
      draw_text(gallery, x, y + 2, text, {0}, 2);
      blit(gallery, viewgrid_image(grids, k, opts), x, y + label);
    }
    write_png(out, gallery);
    std::fprintf(stderr, "objects_gallery: wrote %s (%d x %d)\n", out.c_str(), gallery.width,
                 gallery.height);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "objects_gallery: %s\n", e.what());
    return 1;
  }
  return 0;
}
