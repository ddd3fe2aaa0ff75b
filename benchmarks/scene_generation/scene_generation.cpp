// Times procedural scene generation: 10,000 sun360 viewgrids (the budget: under a minute
// on two cores), and the panorama and projection stages on their own; then how much one view
// tells about the category (nearest-mean accuracy). Prints its figures.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <lookaround/scenes/scene_dataset.hpp>
#include <string>

using namespace lookaround;
using Clock = std::chrono::steady_clock;

// Nearest-mean accuracy on raw pixels, over whole viewgrids (elevation < 0) or one view.
static double nearest_mean(const Dataset<sun360>& d, int elevation, int azimuth) {
  const bool full = elevation < 0;
  const int n = full ? sun360::grid_size : sun360::view_size, k = scene_category_count;
  auto pixels = [&](const DatasetSplit<sun360>& s, std::size_t i) {
    return full ? s.viewgrids.data() + i * sun360::grid_size
                : s.viewgrids.data() + s.viewgrids.offset(i, elevation, azimuth);
  };
  std::vector<std::vector<double>> means(k, std::vector<double>(n, 0.0));
  std::vector<int> count(k, 0);
  for (std::size_t i = 0; i < d.train.size(); ++i) {
    const auto c = static_cast<std::size_t>(d.train.label("category")[i]);
    ++count[c];
    const std::uint8_t* p = pixels(d.train, i);
    for (int j = 0; j < n; ++j) means[c][static_cast<std::size_t>(j)] += p[j];
  }
  for (int c = 0; c < k; ++c)
    for (auto& v : means[static_cast<std::size_t>(c)]) v /= count[static_cast<std::size_t>(c)];
  int correct = 0;
  for (std::size_t i = 0; i < d.test.size(); ++i) {
    const std::uint8_t* p = pixels(d.test, i);
    int best = 0;
    double best_d = 1e300;
    for (int c = 0; c < k; ++c) {
      double dist = 0;
      for (int j = 0; j < n; ++j) {
        const double q = p[j] - means[static_cast<std::size_t>(c)][static_cast<std::size_t>(j)];
        dist += q * q;
      }
      if (dist < best_d) best_d = dist, best = c;
    }
    correct += best == static_cast<int>(d.test.label("category")[i]);
  }
  return static_cast<double>(correct) / static_cast<double>(d.test.size());
}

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

  const auto d = make_scene_dataset<sun360>({1000, 0, 500, 5, scene_category_count});
  std::printf("nearest-mean accuracy (1000 train, 500 test, chance %.2f): whole viewgrid %.3f;",
              1.0 / scene_category_count, nearest_mean(d, -1, 0));
  std::printf(" one view at elevation");
  for (int e = 0; e < sun360::elevations; ++e)
    std::printf(" %+.1f: %.3f", sun360::elevation_deg(e), nearest_mean(d, e, 0));
  std::printf("\n");
  return 0;
}
