// Object rendering throughput: N procedural objects x 60 views (modelnet geometry, 32 x 32) on
// the worker threads, plus the cost of making and voxelising the objects. Prints its figures.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <lookaround/objects/object_dataset.hpp>
#include <vector>

using namespace lookaround;
using Clock = std::chrono::steady_clock;

static double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

int main(int argc, char** argv) {
  const std::size_t n = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 1000;
  if (n == 0) {
    std::fprintf(stderr, "usage: lookaround_bench_object_rendering [objects (default 1000)]\n");
    return 1;
  }
  std::vector<ObjectCategory> cats = object_categories(ObjectGroup::training);
  for (const auto& c : object_categories(ObjectGroup::heldout)) cats.push_back(c);

  auto t = Clock::now();
  std::vector<Mesh> meshes(n);
  std::vector<Light> lights(n);
  std::size_t triangles = 0;
  for (std::size_t i = 0; i < n; ++i) {
    Rng rng = derived_rng(1, i);
    meshes[i] = make_object(cats[i % cats.size()], rng);
    lights[i] = object_light(uniform_int(rng, 4), uniform_int(rng, 2));
    triangles += meshes[i].triangle_count();
  }
  const double make_s = seconds_since(t);

  // CPU time too: on a shared machine the wall time says more about the neighbours.
  t = Clock::now();
  const std::clock_t cpu0 = std::clock();
  const auto grids = render_viewgrids<modelnet>(meshes, lights);
  const double render_s = seconds_since(t);
  const double render_cpu = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;

  t = Clock::now();
  std::vector<std::size_t> areas(n);
  parallel_for(0, static_cast<std::ptrdiff_t>(n), [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
    for (std::ptrdiff_t i = lo; i < hi; ++i)
      areas[static_cast<std::size_t>(i)] = voxel_surface_area(meshes[static_cast<std::size_t>(i)]);
  });
  const double voxel_s = seconds_since(t);

  const double views = static_cast<double>(n) * modelnet::views;
  std::printf("objects: %zu (%zu categories, %.0f triangles on average), threads: %d\n", n,
              cats.size(), static_cast<double>(triangles) / static_cast<double>(n), thread_count());
  std::printf(
      "render %zu x %d views at %dx%d (supersample %d): %.2f s wall (%.2f s CPU, all threads), "
      "%.0f views/s%s\n",
      n, modelnet::views, modelnet::height, modelnet::width, RenderOptions{}.supersample, render_s,
      render_cpu, views / render_s,
      n == 1000 ? (render_s < 60 ? "  [target < 60 s: met]" : "  [target < 60 s: MISSED]") : "");
  std::printf("make meshes (one thread): %.2f s; 50^3 voxel surface areas: %.2f s\n", make_s,
              voxel_s);
  std::printf("checksum: %zu bytes, first area %zu\n", grids.storage().size(), areas[0]);
  return 0;
}
