// A downstream program built against the installed package: one short episode on random data,
// and the headers' version is the package's (and their commit is known, or "unknown").
#include <array>
#include <cstdio>
#include <cstring>
#include <lookaround/experiment/build_info.hpp>
#include <lookaround/lookaround.hpp>

int main() {
  using namespace lookaround;
  using G = sun360;
  ViewgridBatch<G, std::uint8_t> raw(2);
  Rng rng(7);
  for (std::size_t k = 0; k < raw.size() * G::grid_size; ++k)
    raw.data()[k] = static_cast<std::uint8_t>(uniform_int(rng, 256));
  const auto grids = preprocess<float>(raw, channel_mean(raw));
  LookAroundEnv<G> env(grids);
  env.reset(rng);
  const std::array<int, 2> right{paper_actions::index({0, 1}), paper_actions::index({0, 1})};
  env.step(right);
  if (env.time() != 2 || env.proprioception(0).delta_azimuth != 1) return 1;
  if (std::strcmp(version(), FOUND_VERSION) != 0) return 2;
  // The commit comes from the generated header installed beside the others.
  std::printf("consumer ok (lookaround %s at %s)\n", version(), experiment::git_commit().c_str());
  return 0;
}
