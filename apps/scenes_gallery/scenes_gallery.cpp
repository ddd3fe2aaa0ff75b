// Draws the gallery of procedural scenes (docs/scenes_gallery.png): for every category, one
// seeded scene as its equirectangular panorama and as the sun360 viewgrid seen by the agent.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <lookaround/io/png.hpp>
#include <lookaround/scenes/scene_dataset.hpp>
#include <stdexcept>
#include <string>

using namespace lookaround;

int main(int argc, char** argv) {
  std::string out = "docs/scenes_gallery.png";
  std::uint64_t seed = 3;
  double glow = 0;
  // A value that is not a number >= 0 is an error naming its flag (add_sun_glow refuses a
  // glow above 1).
  const auto number = [](const std::string& flag, const char* v) {
    char* end = nullptr;
    const double x = std::strtod(v, &end);
    if (*v == '\0' || *end != '\0' || !(x >= 0))
      throw std::invalid_argument(flag + " needs a number >= 0, got '" + v + "'");
    return x;
  };
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--help" || a == "-h") {
        std::printf(
            "usage: %s [--seed S] [--sun-glow G] [OUTPUT.png]\n"
            "  draws one procedural scene per category: its 512 x 256 equirectangular panorama\n"
            "  (azimuth 0 at the left, zenith at the top) and its sun360 viewgrid (4 elevations,\n"
            "  highest at the top, x 8 azimuths of 60-degree views). --sun-glow G lights every\n"
            "  outdoor scene with a sun glow of strength G in [0, 1] (add_sun_glow; default 0).\n"
            "  Default output: %s\n",
            argv[0], out.c_str());
        return 0;
      }
      if (a == "--seed" && i + 1 < argc)
        seed = static_cast<std::uint64_t>(number("--seed", argv[++i]));
      else if (a == "--sun-glow" && i + 1 < argc)
        glow = number("--sun-glow", argv[++i]);
      else if (!a.empty() && a[0] != '-')
        out = a;
      else {
        std::fprintf(stderr, "scenes_gallery: unknown argument '%s' (see --help)\n", a.c_str());
        return 2;
      }
    }
    const int pw = 512, ph = 256, label = 24, gap = 12, scale = 2;
    const EquirectangularProjector<sun360> projector(pw, ph, 60.0);
    const ViewgridPictureOptions opts{scale, 2, {255, 255, 255}};
    const int grid_w = sun360::azimuths * (32 * scale + 2) + 2;
    const int grid_h = sun360::elevations * (32 * scale + 2) + 2;
    const int row_h = label + std::max(ph, grid_h) + gap;
    Image gallery(gap + pw + gap + grid_w + gap, gap + scene_category_count * row_h, 3, 255);
    for (int c = 0; c < scene_category_count; ++c) {
      Rng rng = derived_rng(seed, static_cast<std::uint64_t>(c));
      SceneDescription scene = describe_scene(c, rng);
      add_sun_glow(scene, rng, glow);
      const Image pano = render_panorama(scene, pw, ph);
      const auto grid = projector.project(pano);
      const int y = gap + c * row_h;
      draw_text(gallery, gap, y + 4, std::to_string(c) + "  " + scene_category_names()[c], {0}, 2);
      blit(gallery, pano, gap, y + label);
      draw_rectangle(gallery, gap - 1, y + label - 1, gap + pw + 1, y + label + ph + 1, {0});
      blit(gallery, viewgrid_image(grid, 0, opts), 2 * gap + pw, y + label);
    }
    write_png(out, gallery);
    std::fprintf(stderr, "scenes_gallery: wrote %s (%d x %d)\n", out.c_str(), gallery.width,
                 gallery.height);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "scenes_gallery: %s\n", e.what());
    return 1;
  }
  return 0;
}
