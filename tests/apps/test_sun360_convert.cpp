#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <lookaround/data/native_format.hpp>
#include <lookaround/io/png.hpp>
#include <lookaround/scenes/equirectangular.hpp>
#include <lookaround/scenes/scene_generator.hpp>
#include <random>
#include <sstream>
#ifdef LOOKAROUND_TEST_HDF5
#include <lookaround/adapters/hdf5.hpp>
#endif

using namespace lookaround;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() {
  const fs::path d =
      fs::temp_directory_path() / ("lookaround_convert_" + std::to_string(std::random_device{}()));
  fs::create_directories(d);
  return d;
}
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
// Runs the converter with `args`, stderr to `log`; returns its exit status.
int convert(const std::string& args, const fs::path& log) {
  const std::string cmd = std::string("\"") + LOOKAROUND_SUN360_CONVERT + "\" " + args + " > \"" +
                          (log.string() + ".out") + "\" 2> \"" + log.string() + "\"";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// A folder of panoramas: indoor/ holds 5 PNG rooms, outdoor/ 5 PNG beaches and forests (one
// of them large, so it is shrunk first, and one small), a corrupt JPEG and a text file.
struct Folder {
  fs::path root;
  std::vector<std::pair<Image, int>> exact;  // 384 x 192 PNGs and their category index
};
Folder make_folder(const fs::path& dir) {
  Folder f{dir / "panoramas", {}};
  fs::create_directories(f.root / "indoor");
  fs::create_directories(f.root / "outdoor");
  Rng rng(11);
  for (int k = 0; k < 5; ++k) {
    const Image room = generate_scene_panorama(9, rng, 384, 192);
    write_png(f.root / "indoor" / ("room" + std::to_string(k) + ".png"), room);
    f.exact.emplace_back(room, 0);
  }
  for (int k = 0; k < 3; ++k) {
    const Image out = generate_scene_panorama(k % 2, rng, 384, 192);
    write_png(f.root / "outdoor" / ("scene" + std::to_string(k) + ".PNG"), out);
    f.exact.emplace_back(out, 1);
  }
  write_png(f.root / "outdoor" / "large.png", generate_scene_panorama(0, rng, 768, 384));
  write_jpeg(f.root / "outdoor" / "small.jpg", generate_scene_panorama(1, rng, 200, 100));
  { std::ofstream(f.root / "outdoor" / "broken.jpg") << "\xff\xd8 not really a jpeg"; }
  { std::ofstream(f.root / "outdoor" / "readme.txt") << "ignored"; }
  return f;
}

}  // namespace

TEST_CASE("sun360_convert: a folder of panoramas becomes a dataset", "[apps]") {
  const fs::path dir = temp_dir();
  const Folder f = make_folder(dir);
  REQUIRE(convert("--seed 3 --split 0.6,0.2,0.2 \"" + f.root.string() + "\" \"" +
                      (dir / "out.lkd").string() + "\"",
                  dir / "log.txt") == 0);
  const std::string log = slurp(dir / "log.txt");
  INFO(log);
  CHECK_THAT(log, Catch::Contains("skipping unreadable") && Catch::Contains("broken.jpg"));
  CHECK_THAT(log, Catch::Contains("11 / 11 panoramas"));
  CHECK_THAT(log, Catch::Contains("1 unreadable file skipped"));
  CHECK_THAT(log, Catch::Contains("1 other entries ignored"));

  const Dataset<sun360> d = load_native<sun360>(dir / "out.lkd");
  CHECK(d.category_names == std::vector<std::string>{"indoor", "outdoor"});
  CHECK(d.train.size() + d.val.size() + d.test.size() == 10);
  // Per category, 5 (indoor) and 6 (outdoor, with the broken file) images split 0.6 / 0.2 / 0.2:
  // one each to val and test, the rest to train, less the broken one wherever it fell.
  CHECK(d.train.size() >= 6);
  CHECK(d.val.size() + d.test.size() >= 3);
  std::vector<int> per_category(2, 0);
  for (const char* s : {"train", "val", "test"})
    for (float c : d.split(s).label("category")) ++per_category.at(static_cast<std::size_t>(c));
  CHECK(per_category == std::vector<int>{5, 5});

  // Every lossless 384 x 192 panorama is in the dataset exactly once, with its label.
  const EquirectangularProjector<sun360> projector(384, 192, 60.0);
  for (const auto& [pano, category] : f.exact) {
    const auto expected = projector.project(pano);
    int found = 0;
    for (const char* s : {"train", "val", "test"}) {
      const auto& split = d.split(s);
      for (std::size_t i = 0; i < split.size(); ++i)
        if ((split.viewgrids.grid(i) == expected.grid(0)).all()) {
          ++found;
          CHECK(split.label("category")[i] == category);
        }
    }
    CHECK(found == 1);
  }

  // The same seed gives the same file.
  REQUIRE(convert("--quiet --seed 3 --split 0.6,0.2,0.2 \"" + f.root.string() + "\" \"" +
                      (dir / "again.lkd").string() + "\"",
                  dir / "log2.txt") == 0);
  CHECK(slurp(dir / "again.lkd") == slurp(dir / "out.lkd"));
  CHECK_THAT(slurp(dir / "log2.txt"), !Catch::Contains(" / 11 panoramas"));

#ifdef LOOKAROUND_TEST_HDF5
  REQUIRE(convert("--quiet --seed 3 --split 0.6,0.2,0.2 \"" + f.root.string() + "\" \"" +
                      (dir / "out.h5").string() + "\"",
                  dir / "log3.txt") == 0);
  const Dataset<sun360> h = load_hdf5<sun360>(dir / "out.h5");
  CHECK(h.train.viewgrids.storage() == d.train.viewgrids.storage());
  CHECK(h.test.label("category") == d.test.label("category"));
  CHECK(h.category_names == d.category_names);
#endif
  fs::remove_all(dir);
}

TEST_CASE("sun360_convert: help and bad command lines", "[apps]") {
  const fs::path dir = temp_dir();
  CHECK(convert("--help", dir / "log.txt") == 0);
  CHECK_THAT(slurp(dir / "log.txt.out"), Catch::Contains("usage: lookaround_sun360_convert"));
  CHECK(convert("\"" + (dir / "nowhere").string() + "\" out.lkd", dir / "log.txt") == 1);
  CHECK_THAT(slurp(dir / "log.txt"), Catch::Contains("is not a folder"));
  CHECK(convert("--split 1,2 a b", dir / "log.txt") == 2);
  CHECK_THAT(slurp(dir / "log.txt"), Catch::Contains("--split needs three"));
  CHECK(convert("--frobnicate a b", dir / "log.txt") == 2);
  CHECK_THAT(slurp(dir / "log.txt"), Catch::Contains("unknown option '--frobnicate'"));
  CHECK(convert("only_one_argument", dir / "log.txt") == 2);
  fs::create_directories(dir / "empty" / "cat");
  CHECK(convert("\"" + (dir / "empty").string() + "\" \"" + (dir / "o.lkd").string() + "\"",
                dir / "log.txt") == 1);
  CHECK_THAT(slurp(dir / "log.txt"), Catch::Contains("no .jpg, .jpeg or .png files"));
  CHECK_FALSE(fs::exists(dir / "o.lkd"));
  fs::remove_all(dir);
}
