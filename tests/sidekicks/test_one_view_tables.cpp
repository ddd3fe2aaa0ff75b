// One-view tables: the batched computation agrees with single episodes through the environment
// (frames mapped back to absolute azimuths, pasting as in the evaluation), and the cache beside
// the dataset round-trips and rejects files of another geometry, dataset or checkpoint.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <lookaround/nn/mse_loss.hpp>
#include <lookaround/rollout/model_inputs.hpp>
#include <lookaround/sidekicks/one_view_cache.hpp>

using namespace lookaround;
using namespace lookaround::sidekicks;
namespace fs = std::filesystem;

namespace {
using Toy = Geometry<2, 4, 8, 8, 1>;
using ToyActions = ActionSpace<3, 3>;
using Model = model::LookAroundModel<Toy, ToyActions, float>;

ViewgridBatch<Toy, std::uint8_t> random_grids(std::size_t n, std::uint64_t seed) {
  ViewgridBatch<Toy, std::uint8_t> g(n);
  Rng rng(seed);
  for (std::size_t k = 0; k < n * Toy::grid_size; ++k)
    g.data()[k] = static_cast<std::uint8_t>(uniform_int(rng, 256));
  return g;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("lookaround_sidekicks_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
}  // namespace

TEST_CASE("one-view tables match single-view episodes in absolute coordinates",
          "[sidekicks][tables]") {
  // Known elevation, and unknown (each view is then elevation 0 of its own frame).
  const bool known = GENERATE(true, false);
  model::ModelOptions mo;
  mo.known_elevation = known;
  Model m(mo);
  Rng rng(3);
  m.reset_parameters(rng);
  const auto grids = random_grids(3, 5);
  const std::array<double, 1> mean{120.0};
  OneViewOptions o;
  o.batch_rows = 12;  // a chunk holds one viewgrid and a half: chunks split viewgrids unevenly
  o.progress = false;
  const auto t = compute_one_view_tables(m, grids, mean, o);
  REQUIRE(t.count == 3);

  // Reference: one item at a time through the environment, as the evaluation runs glimpse 0.
  const auto batch = preprocess<float>(grids, mean);
  for (std::size_t k = 0; k < 3; ++k)
    for (int i = 0; i < Toy::views; ++i) {
      const GridPosition start{i / Toy::azimuths, i % Toy::azimuths};
      const auto one = batch.select({k});
      LookAroundEnv<Toy, ToyActions, float> env(one);
      env.set_known_elevation(known);
      env.reset(std::vector<GridPosition>{start});
      nn::Tensor<float> v(1, Toy::view_size), p, target(1, Toy::grid_size);
      env.glimpses(v.data());
      rollout::proprio_tensor(env, p);
      env.targets(target.data());
      Model::StepCache c;
      m.step(v, p, 0, m.zero_state(1), c, {true, false, false});
      INFO("item " << k << " from view " << i << (known ? "" : ", unknown elevation"));
      CHECK(t.grid_error(k, i, false) == Approx(nn::mse_per_row(c.prediction, target)(0, 0)));
      // Per view: absolute view (e, a) is the target's agent-frame view (e, a - a_start), or
      // (e - e_start mod N, a - a_start) while the elevation is unknown.
      for (int e = 0; e < Toy::elevations; ++e)
        for (int a = 0; a < Toy::azimuths; ++a) {
          const int ae = known ? e : (e - start.elevation + Toy::elevations) % Toy::elevations;
          const int agent = Toy::view_index(ae, agent_azimuth<Toy>(a, start.azimuth));
          double sum = 0;
          for (int q = 0; q < Toy::view_size; ++q) {
            const double d = c.prediction(0, agent * Toy::view_size + q) - batch.view(k, e, a)[q];
            sum += d * d;
          }
          CHECK(t.error(k, i, Toy::view_index(e, a)) == Approx(sum / Toy::view_size));
        }
      // With the seen view pasted in, as the evaluation measures.
      rollout::paste_seen_views(env, c.prediction);
      CHECK(t.grid_error(k, i, true) == Approx(nn::mse_per_row(c.prediction, target)(0, 0)));
    }
  // Distinct views give distinct reconstructions: the table is not one row repeated.
  CHECK(t.grid_error(0, 0, false) != t.grid_error(0, 5, false));
}

TEST_CASE(
    "the cache round-trips and rejects files of another geometry, size, dataset or "
    "checkpoint",
    "[sidekicks][cache]") {
  const fs::path dir = fresh_dir("cache");
  OneViewTables<Toy> t(2);
  for (std::size_t k = 0; k < t.view_error.size(); ++k) t.view_error[k] = 0.001f * k;
  const OneViewKey key{2, 0x1234, 0x5678};
  const fs::path f = dir / "tables.lkov";
  save_one_view_tables(f, t, key);
  CHECK(fs::file_size(f) == 8 + 4 + 20 + 8 + 24 + 2 * 64 * 4);
  CHECK(load_one_view_tables<Toy>(f, key).view_error == t.view_error);

  using Colour = Geometry<2, 4, 8, 8, 3>;
  using Wide = Geometry<2, 8, 8, 8, 1>;
  using Turned = Geometry<2, 4, 8, 8, 1, FirstAzimuthDeg<10>>;
  CHECK_THROWS_WITH(load_one_view_tables<Colour>(f, key),
                    Catch::Contains("another geometry") && Catch::Contains("channels"));
  CHECK_THROWS_WITH(load_one_view_tables<Wide>(f, key),
                    Catch::Contains("another geometry") && Catch::Contains("azimuths"));
  CHECK_THROWS_WITH(load_one_view_tables<Turned>(f, key), Catch::Contains("first azimuth"));
  CHECK_THROWS_WITH(load_one_view_tables<Toy>(f, {3, 0x1234, 0x5678}),
                    Catch::Contains("2 viewgrids, the split has 3"));
  CHECK_THROWS_WITH(load_one_view_tables<Toy>(f, {2, 0x1235, 0x5678}),
                    Catch::Contains("another dataset"));
  CHECK_THROWS_WITH(load_one_view_tables<Toy>(f, {2, 0x1234, 0x5679}),
                    Catch::Contains("checkpoint"));

  // Truncated, padded and foreign files.
  std::vector<char> bytes(fs::file_size(f));
  std::ifstream(f, std::ios::binary).read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  auto write = [&](const fs::path& p, std::size_t n, const std::string& extra = "") {
    std::ofstream out(p, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(n));
    out << extra;
  };
  write(dir / "short.lkov", bytes.size() - 3);
  CHECK_THROWS_WITH(load_one_view_tables<Toy>(dir / "short.lkov", key),
                    Catch::Contains("do not hold"));
  write(dir / "long.lkov", bytes.size(), "xyzw");
  CHECK_THROWS_WITH(load_one_view_tables<Toy>(dir / "long.lkov", key),
                    Catch::Contains("do not hold"));
  write(dir / "head.lkov", 20);
  CHECK_THROWS_WITH(load_one_view_tables<Toy>(dir / "head.lkov", key),
                    Catch::Contains("truncated"));
  std::ofstream(dir / "other.lkov") << "LKARDATA and more";
  CHECK_THROWS_WITH(load_one_view_tables<Toy>(dir / "other.lkov", key),
                    Catch::Contains("not a one-view tables file"));
  CHECK_THROWS_WITH(load_one_view_tables<Toy>(dir / "missing.lkov", key),
                    Catch::Contains("missing.lkov"));
  CHECK_THROWS_WITH(save_one_view_tables(f, t, {3, 0, 0}), Catch::Contains("3 viewgrids"));
}

TEST_CASE("tables are computed once and cached beside the dataset", "[sidekicks][cache]") {
  const fs::path dir = fresh_dir("beside");
  const fs::path dataset = dir / "toy.lkds";
  Model m;
  Rng rng(4);
  m.reset_parameters(rng);
  const auto grids = random_grids(2, 9);
  const std::array<double, 1> mean{100.0};
  OneViewOptions o;
  o.progress = false;
  const auto a = load_or_compute_one_view_tables(m, dataset, "train", grids, mean, o);
  const auto path = one_view_cache_path(dataset, "train", fingerprint(m, mean));
  REQUIRE(fs::exists(path));
  CHECK(path.parent_path() == dir);
  CHECK(path.filename().string().rfind("toy.lkds.train.oneview-", 0) == 0);
  const auto b = load_or_compute_one_view_tables(m, dataset, "train", grids, mean, o);
  CHECK(a.view_error == b.view_error);
  // Another dataset under the same name and checkpoint: its file is rejected, not used.
  CHECK_THROWS_WITH(
      load_or_compute_one_view_tables(m, dataset, "train", random_grids(2, 10), mean, o),
      Catch::Contains("another dataset"));
  CHECK_THROWS_WITH(
      load_or_compute_one_view_tables(m, dataset, "train", random_grids(3, 9), mean, o),
      Catch::Contains("viewgrids"));
  // Another checkpoint (or mean) gets a file of its own.
  CHECK(fingerprint(m, std::array<double, 1>{101.0}) != fingerprint(m, mean));
  Model other;
  Rng rng2(5);
  other.reset_parameters(rng2);
  CHECK(fingerprint(other, mean) != fingerprint(m, mean));
  CHECK(fingerprint(grids) != fingerprint(random_grids(2, 10)));
}
