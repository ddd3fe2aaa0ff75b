// A tour of the look-around environment on a synthetic viewgrid: the camera starts at a random
// view, takes a few glimpses, and prints where it is, what it senses, and what it has seen.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <lookaround/lookaround.hpp>
#include <string>
#include <vector>

using namespace lookaround;
using G = sun360;
using A = paper_actions;

namespace {
void usage() {
  std::puts(
      "usage: lookaround_env_demo [--seed N] [--steps T]\n"
      "  Walks a camera over a synthetic sun360 viewgrid (4 x 8 views of 3x32x32) with random\n"
      "  5x5 motions and prints the proprioception and the visited map after every glimpse.\n"
      "  --seed N   random seed (default 1)\n"
      "  --steps T  glimpses per episode (default 4)");
}
}  // namespace

int main(int argc, char** argv) {
  unsigned long seed = 1;
  int steps = 4;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") return usage(), 0;
    if ((arg == "--seed" || arg == "--steps") && i + 1 < argc) {
      char* end = nullptr;
      const long v = std::strtol(argv[++i], &end, 10);
      if (*end != '\0' || v < 1) {
        std::fprintf(stderr, "error: %s needs a positive integer, got '%s'\n", arg.c_str(),
                     argv[i]);
        return 2;
      }
      (arg == "--seed" ? seed = static_cast<unsigned long>(v) : steps = static_cast<int>(v));
    } else {
      std::fprintf(stderr, "error: unknown argument '%s' (try --help)\n", arg.c_str());
      return 2;
    }
  }
  Rng rng(seed);
  // A synthetic viewgrid: brightness rises with elevation, hue turns with azimuth.
  ViewgridBatch<G, std::uint8_t> raw(1);
  for (int e = 0; e < G::elevations; ++e)
    for (int a = 0; a < G::azimuths; ++a)
      for (int c = 0; c < G::channels; ++c)
        raw.channel(0, e, a, c)
            .setConstant(static_cast<std::uint8_t>(40 + 50 * e + 20 * ((a + c) % 3)));
  const auto grids = preprocess<float>(raw, channel_mean(raw));
  LookAroundEnv<G, A> env(grids);
  env.reset(rng);
  for (int t = 1; t <= steps; ++t) {
    const Proprioception p = env.proprioception(0);
    const GridPosition pos = env.position(0);
    std::printf(
        "glimpse %d: view (elev %+.1f deg, azim %.0f deg)  proprioception d_elev=%+d "
        "d_azim=%+d elev=%d\n",
        t, G::elevation_deg(pos.elevation), G::azimuth_deg(pos.azimuth), p.delta_elevation,
        p.delta_azimuth, p.elevation);
    for (int e = G::elevations - 1; e >= 0; --e) {
      std::printf("  ");
      for (int a = 0; a < G::azimuths; ++a)
        std::printf("%c", pos.elevation == e && pos.azimuth == a ? '@'
                          : env.visited(0, e, a)                 ? 'x'
                                                                 : '.');
      std::printf("\n");
    }
    if (t < steps) {
      const std::vector<int> action{uniform_int(rng, A::size)};
      env.step(action);
    }
  }
  std::vector<float> target(G::grid_size);
  env.target(0, target.data());
  std::printf("target viewgrid rolled by the start azimuth %d: %d values\n", env.start(0).azimuth,
              G::grid_size);
  return 0;
}
