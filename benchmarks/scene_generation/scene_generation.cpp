// Times procedural scene generation: 10,000 sun360 viewgrids (the budget: under a minute
// on two cores), and the panorama and projection stages on their own. Prints its figures.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <lookaround/scenes/scene_dataset.hpp>
#include <string>

using namespace lookaround;
using Clock = std::chrono::steady_clock;

static double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "--help") {
    std::printf(
        "usage: %s [COUNT [THREADS]]\n  generates COUNT (default 10000) sun360 viewgrids "
        "on THREADS (default 2) threads and prints the time taken\n",
        argv[0]);
    return 0;
  }
  const int count = argc > 1 ? std::atoi(argv[1]) : 10000;
  const int threads = argc > 2 ? std::atoi(argv[2]) : 2;
  if (count < 1 || threads < 1) {
    std::fprintf(stderr, "scene_generation: COUNT and THREADS must be positive\n");
    return 2;
  }
  set_thread_count(threads);
  std::vector<int> cats(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) cats[static_cast<std::size_t>(k)] = k % scene_category_count;

  auto t0 = Clock::now();
  const auto grids = generate_scene_viewgrids<sun360>(cats, 1);
  const double total = seconds_since(t0);
  std::printf("sun360 viewgrids: %d in %.2f s on %d threads (%.0f per second, %.1f MB)\n", count,
              total, thread_count(), count / total, grids.size() * sun360::grid_size / 1e6);

  // The two stages, single-threaded, on a few hundred scenes.
  const int n = 500, w = recommended_panorama_width<sun360>();
  Rng rng(7);
  t0 = Clock::now();
  std::vector<Image> panos;
  for (int k = 0; k < n; ++k) panos.push_back(generate_scene_panorama(k % 10, rng, w, w / 2));
  const double render = seconds_since(t0) / n;
  const EquirectangularProjector<sun360> projector(w, w / 2, 60.0);
  ViewgridBatch<sun360, std::uint8_t> out(1);
  t0 = Clock::now();
  for (const auto& p : panos) projector.project(p, out, 0);
  const double project = seconds_since(t0) / n;
  std::printf("one thread: render a %d x %d panorama %.0f us, project it to 4 x 8 views %.0f us\n",
              w, w / 2, render * 1e6, project * 1e6);
  return 0;
}
