// lookaround_weights and lookaround_inspect run as a user runs them: import a safetensors file
// of the published network for sun360_16, export it back, inspect files, and name every error.
#include <sys/wait.h>
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <lookaround/adapters/model_weights.hpp>
#include <lookaround/data/native_format.hpp>
#include <lookaround/sidekicks/one_view_cache.hpp>
#include <random>
#include <sstream>

using namespace lookaround;
namespace fs = std::filesystem;
using Catch::Matchers::Contains;

namespace {
struct WpRun {
  int status;
  std::string out, err;
};
std::string wp_slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
WpRun wp_run(const char* program, const std::string& args, const fs::path& dir) {
  const std::string cmd = std::string("\"") + program + "\" " + args + " > \"" +
                          (dir / "out.txt").string() + "\" 2> \"" + (dir / "err.txt").string() +
                          "\"";
  const int rc = std::system(cmd.c_str());
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, wp_slurp(dir / "out.txt"),
          wp_slurp(dir / "err.txt")};
}
fs::path wp_dir() {
  const fs::path d =
      fs::temp_directory_path() / ("lookaround_weights_" + std::to_string(std::random_device{}()));
  fs::create_directories(d);
  return d;
}
std::string q(const fs::path& p) {
  std::string s(1, '"');  // (built by appends: GCC 12 misreads "\"" + s + "\"" as overlapping)
  s += p.string();
  s += '"';
  return s;
}
}  // namespace

TEST_CASE("lookaround_weights imports, exports and inspects", "[apps][weights]") {
  const fs::path dir = wp_dir();
  model::LookAroundModel<sun360_16> a;
  Rng rng(3);
  a.reset_parameters(rng);
  adapters::save_safetensors(a, dir / "a.safetensors", {{"mean", "119.16,107.68,95.12"}});

  auto r = wp_run(LOOKAROUND_WEIGHTS,
                  "import " + q(dir / "a.safetensors") + " " + q(dir / "a.ckpt"), dir);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Contains("LSTM named 'aggregate.*' (published)") && Contains("wrote"));
  CHECK(adapters::peek_checkpoint_shape(dir / "a.ckpt") ==
        model::checkpoint_shape<sun360_16, paper_actions, float>());
  model::LookAroundModel<sun360_16> b;
  CHECK(adapters::load_model_weights(b, dir / "a.ckpt").metadata.at("mean") ==
        "119.16,107.68,95.12");
  CHECK(b.parameters()[0]->value == a.parameters()[0]->value);

  r = wp_run(LOOKAROUND_WEIGHTS, "export " + q(dir / "a.ckpt") + " " + q(dir / "b.safetensors"),
             dir);
  REQUIRE(r.status == 0);
  const adapters::SafetensorsFile fa(dir / "a.safetensors"), fb(dir / "b.safetensors");
  REQUIRE(fa.view().tensors.size() == fb.view().tensors.size());
  for (std::size_t k = 0; k < fa.view().tensors.size(); ++k) {
    const auto &x = fa.view().tensors[k], &y = fb.view().tensors[k];
    CHECK((x.name == y.name && x.shape == y.shape && x.dtype == y.dtype));
    CHECK(std::memcmp(x.data, y.data, x.end - x.begin) == 0);
  }

  r = wp_run(LOOKAROUND_WEIGHTS, "inspect " + q(dir / "b.safetensors"), dir);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Contains("fits sun360_16 (paper_actions, 5x5)") &&
                        Contains("sense_im.0.weight") && Contains("[32, 3, 5, 5]"));
  r = wp_run(LOOKAROUND_WEIGHTS, "inspect " + q(dir / "a.ckpt"), dir);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Contains("lookaround checkpoint for 4x8 views of 3x16x16") &&
                        Contains("fits sun360_16"));
  fs::remove_all(dir);
}

TEST_CASE("lookaround_weights names what is wrong", "[apps][weights]") {
  const fs::path dir = wp_dir();
  // A prefixed state_dict: DataParallel's "module." is stripped unasked; another prefix gets
  // the error suggesting it, and --strip-prefix takes it.
  model::LookAroundModel<modelnet_16> m;
  const auto bytes = adapters::safetensors_from_model(m);
  const auto view = adapters::parse_safetensors(bytes.data(), bytes.size());
  auto wrap = [&](const std::string& prefix, const fs::path& path) {
    std::vector<std::vector<float>> values;
    std::vector<adapters::SafetensorsOut> out;
    values.reserve(view.tensors.size());
    for (const auto& t : view.tensors) {
      values.emplace_back(t.elements);
      adapters::safetensors_to_float(t, values.back().data());
      out.push_back({prefix + t.name, t.shape, values.back().data(), t.dtype});
    }
    adapters::write_safetensors(path, out);
  };
  wrap("module.", dir / "parallel.safetensors");
  auto r = wp_run(LOOKAROUND_WEIGHTS,
                  "import " + q(dir / "parallel.safetensors") + " " + q(dir / "p.ckpt"), dir);
  CHECK(r.status == 0);
  CHECK_THAT(r.out, Contains("names carry the prefix 'module.'") && Contains("stripped"));
  wrap("net.", dir / "wrapped.safetensors");
  r = wp_run(LOOKAROUND_WEIGHTS,
             "import " + q(dir / "wrapped.safetensors") + " " + q(dir / "w.ckpt"), dir);
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("did you mean to strip the prefix 'net.'"));
  r = wp_run(
      LOOKAROUND_WEIGHTS,
      "import " + q(dir / "wrapped.safetensors") + " " + q(dir / "w.ckpt") + " --strip-prefix net.",
      dir);
  CHECK(r.status == 0);
  // Truncated: named by the parser, no checkpoint written.
  {
    std::ofstream cut(dir / "cut.safetensors", std::ios::binary);
    cut.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size() / 2));
  }
  r = wp_run(LOOKAROUND_WEIGHTS, "import " + q(dir / "cut.safetensors") + " " + q(dir / "cut.ckpt"),
             dir);
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("cut.safetensors: safetensors:"));
  CHECK_FALSE(fs::exists(dir / "cut.ckpt"));
  // A small network no installed geometry fits.
  r = wp_run(LOOKAROUND_WEIGHTS,
             "import " +
                 q(std::string(LOOKAROUND_FIXTURES_DIR) + "/weights/published_small.safetensors") +
                 " " + q(dir / "s.ckpt"),
             dir);
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("3-channel 8x8 views, 24 decoder maps"));
  r = wp_run(LOOKAROUND_WEIGHTS,
             "export " + q(dir / "wrapped.safetensors") + " " + q(dir / "x.safetensors"), dir);
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("not a lookaround checkpoint"));
  r = wp_run(LOOKAROUND_WEIGHTS, "frobnicate", dir);
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("usage"));
  fs::remove_all(dir);
}

TEST_CASE("lookaround_inspect says what a file holds", "[apps][inspect]") {
  const fs::path dir = wp_dir();
  using G8 = Geometry<4, 8, 8, 8, 3>;
  Dataset<G8> d;
  d.category_names = {"indoor", "outdoor"};
  d.train.viewgrids = ViewgridBatch<G8, std::uint8_t>(3, 100);
  d.train.labels["category"] = {0, 1, 1};
  d.test.viewgrids = ViewgridBatch<G8, std::uint8_t>(2, 50);
  d.test.labels["category"] = {1, 0};
  save_native(dir / "d.lkd", d);
  auto r = wp_run(LOOKAROUND_INSPECT, q(dir / "d.lkd") + " --png " + q(dir / "first.png"), dir);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Contains("native dataset") && Contains("2 categories: indoor outdoor") &&
                        Contains("train 3 viewgrids, label category in [0, 1]") &&
                        Contains("val   0 viewgrids") &&
                        Contains("channel mean of train: 100.0000"));
#ifdef LOOKAROUND_TEST_PNG
  CHECK(fs::file_size(dir / "first_train.png") > 0);
  CHECK(fs::file_size(dir / "first_test.png") > 0);
  CHECK_FALSE(fs::exists(dir / "first_val.png"));
#endif
#ifdef LOOKAROUND_TEST_HDF5
  r = wp_run(LOOKAROUND_INSPECT, q(std::string(LOOKAROUND_FIXTURES_DIR) + "/hdf5/tiny_sun360_8.h5"),
             dir);
  CHECK(r.status == 0);
  CHECK_THAT(r.out, Contains("HDF5 dataset, sun360_8"));
#endif
  sidekicks::OneViewTables<G8> t(2);
  for (std::size_t k = 0; k < t.view_error.size(); ++k) t.view_error[k] = 0.002f;
  sidekicks::save_one_view_tables(dir / "t.cache", t, {2, 0xabc, 0xdef});
  r = wp_run(LOOKAROUND_INSPECT, q(dir / "t.cache"), dir);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Contains("one-view tables cache") && Contains("2 viewgrids") &&
                        Contains("mean one-view error x1000: 2.000"));
  model::LookAroundModel<modelnet_16> m;
  adapters::save_safetensors(m, dir / "m.safetensors");
  r = wp_run(LOOKAROUND_INSPECT, q(dir / "m.safetensors"), dir);
  CHECK(r.status == 0);
  CHECK_THAT(r.out, Contains("fits modelnet_16 (paper_actions, 5x5)"));
  {
    std::ofstream junk(dir / "junk.bin");
    junk << "hello, this is not a lookaround file at all";
  }
  r = wp_run(LOOKAROUND_INSPECT, q(dir / "junk.bin"), dir);
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("not a file lookaround reads"));
  // A run's trajectories.json: the behaviour tables, and with --write the run's behaviour files.
  {
    std::ofstream t(dir / "trajectories.json");
    t << "{\"elevations\": 4, \"azimuths\": 8, \"error_scale\": 1000, \"methods\": {\n"
         "\"one-view\": {\"glimpses\": 1, \"episodes\": [\n{\"viewgrid\": 0, \"start\": [0, 0], "
         "\"motions\": [], \"views\": [[0, 0]], \"error\": [9]}]}, \n"
         "\"walker\": {\"glimpses\": 3, \"episodes\": [\n{\"viewgrid\": 0, \"start\": [1, 7], "
         "\"motions\": [[0, 1], [0, -1]], \"views\": [[1, 7], [1, 0], [1, 7]], \"error\": [9, 8, "
         "7]}]}}}\n";
  }
  r = wp_run(LOOKAROUND_INSPECT, q(dir / "trajectories.json"), dir);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Contains("# Behaviour") &&
                        Contains("| walker | 1 | 100.0 % | 1.00 | 0.00 | 2.00 | 2.00 | 0.0 % | "
                                 "50.0 % |"));
  CHECK_FALSE(fs::exists(dir / "behaviour.md"));
  r = wp_run(LOOKAROUND_INSPECT, q(dir / "trajectories.json") + " --write", dir);
  REQUIRE(r.status == 0);
  CHECK(wp_slurp(dir / "behaviour.md") == r.out.substr(0, r.out.find("\nwrote ")));
  CHECK_THAT(wp_slurp(dir / "behaviour.json"), Contains("\"walker\": {\"glimpses\": 3"));
#ifdef LOOKAROUND_TEST_PNG
  CHECK(fs::file_size(dir / "behaviour.png") > 0);
#endif
  r = wp_run(LOOKAROUND_INSPECT, q(dir / "t.cache") + " --write", dir);
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("--write is for a trajectories.json"));
  {
    std::ofstream t(dir / "bad_trajectories.json");
    t << "{\"elevations\": 4, \"azimuths\": 8, \"methods\": {\"m\": {\"glimpses\": 2, "
         "\"episodes\": [{\"viewgrid\": 0, \"start\": [0, 0], \"motions\": [[0, 1]], "
         "\"views\": [[0, 0], [0, 2]], \"error\": [1, 2]}]}}}";
  }
  r = wp_run(LOOKAROUND_INSPECT, q(dir / "bad_trajectories.json"), dir);
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("bad_trajectories.json: m, episode 0: view 1 does not follow"));
  fs::resize_file(dir / "d.lkd", 100);
  r = wp_run(LOOKAROUND_INSPECT, q(dir / "d.lkd"), dir);
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("d.lkd"));
  fs::remove_all(dir);
}
