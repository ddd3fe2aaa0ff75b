#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <lookaround/data/native_format.hpp>
#include <lookaround/objects/modelnet_folder.hpp>
#include <sstream>
#ifdef LOOKAROUND_TEST_HDF5
#include <lookaround/adapters/hdf5.hpp>
#endif

using namespace lookaround;
namespace fs = std::filesystem;

namespace {
const char* cube_off =
    "OFF\n8 6 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
    "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 2 3 7 6\n4 0 4 7 3\n4 1 2 6 5\n";
const char* box_off =  // 2 x 1 x 1, COFF with counts on the header line and colours
    "COFF 8 6 0\n0 0 0 1 1 1 1\n2 0 0 1 1 1 1\n2 1 0 1 1 1 1\n0 1 0 1 1 1 1\n"
    "0 0 1 1 1 1 1\n2 0 1 1 1 1 1\n2 1 1 1 1 1 1\n0 1 1 1 1 1 1\n"
    "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 2 3 7 6\n4 0 4 7 3\n4 1 2 6 5\n";
const char* tetra_off =
    "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
const char* bad_off = "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 9\n";

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// The layout: chair/{train: a b bad readme, test: d}, lamp/{train: e f, test: g}, notes/ (no
// train or test: not a category).
fs::path make_folder(const std::string& tag) {
  const fs::path root =
      fs::temp_directory_path() / ("lookaround_modelnet_" + tag + "_" + std::to_string(getpid()));
  fs::remove_all(root);
  write(root / "chair/train/a.off", tetra_off);
  write(root / "chair/train/b.off", cube_off);
  write(root / "chair/train/bad.off", bad_off);
  write(root / "chair/train/readme.txt", "not a mesh");
  write(root / "chair/test/d.off", cube_off);
  write(root / "lamp/train/e.off", tetra_off);
  write(root / "lamp/train/f.OFF", box_off);
  write(root / "lamp/test/g.off", box_off);
  write(root / "notes/todo.off", cube_off);
  return root;
}

ModelNetFolderOptions test_options() {
  ModelNetFolderOptions opt;
  opt.val_share = 0.34;  // chair: round(0.34 * 3) = 1 to val; lamp: round(0.34 * 2) = 1
  opt.seed = 5;
  return opt;
}
}  // namespace

TEST_CASE("convert_modelnet_folder on a hand-made folder with one bad file", "[modelnet]") {
  using G = modelnet_16;
  const fs::path root = make_folder("lib");
  const auto result = convert_modelnet_folder<G>(root, test_options());
  const auto& d = result.dataset;
  CHECK(d.category_names == std::vector<std::string>{"chair", "lamp"});
  CHECK(result.files_found == 8);
  REQUIRE(result.skipped.size() == 2);
  CHECK(result.skipped[0].path.filename() == "readme.txt");
  CHECK(result.skipped[0].reason == "not an .off file");
  CHECK(result.skipped[1].path.filename() == "bad.off");
  CHECK(result.skipped[1].reason == "line 7: face 0 uses vertex 9, out of range [0, 4)");
  // Test from test/, in category then name order; train + val hold the other good files.
  REQUIRE(d.test.size() == 2);
  CHECK(d.test.label("category") == std::vector<float>{0, 1});
  CHECK(d.train.size() + d.val.size() == 4);
  CHECK(d.val.size() >= 1);  // lamp's val file is good whichever the shuffle picks
  CHECK_NOTHROW(d.validate());
  // Surface areas by hand: the unit cube fills 48^3 voxels -> 6 * 48^2 = 13824 empty neighbours,
  // the 2 x 1 x 1 box 48 x 24 x 24 -> 2 (1152 + 576 + 1152) = 5760; the cube is the largest.
  CHECK(d.test.label("surface_area")[0] == Approx(1.0));
  CHECK(d.test.label("surface_area")[1] == Approx(5760.0 / 13824.0));
  // The views are the renderer's, under the light the label names (at one of its 2 azimuths).
  Mesh cube = parse_off(cube_off);
  normalize_to_unit_sphere(cube);
  const int light = static_cast<int>(d.test.label("light")[0]);
  bool matches = false;
  for (int az = 0; az < 2; ++az) {
    std::vector<std::uint8_t> grid(G::grid_size);
    Renderer().render_viewgrid<G>(cube, object_light(light, az), grid.data());
    matches = matches || std::equal(grid.begin(), grid.end(), d.test.viewgrids.data());
  }
  CHECK(matches);
  // Same seed, same bytes.
  const auto again = convert_modelnet_folder<G>(root, test_options());
  CHECK(again.dataset.train.viewgrids.storage() == d.train.viewgrids.storage());
  CHECK(again.dataset.val.labels == d.val.labels);
  fs::remove_all(root);
  CHECK_THROWS_WITH(convert_modelnet_folder<G>(root), Catch::Contains("is not a folder"));
}

#ifdef LOOKAROUND_MODELNET_CONVERT
TEST_CASE("the lookaround_modelnet_convert program", "[modelnet][program]") {
  const fs::path root = make_folder("prog");
  const fs::path out = root / "objects.lkd", log = root / "log.txt";
  const std::string cmd = std::string(LOOKAROUND_MODELNET_CONVERT) + " " + root.string() + " " +
                          out.string() + " --val-share 0.34 --seed 5 --view-size 16 2> " +
                          log.string();
  CHECK(std::system(cmd.c_str()) == 0);
  std::stringstream text;
  text << std::ifstream(log).rdbuf();
  INFO(text.str());
  CHECK_THAT(text.str(), Catch::Contains("converted 6 of 8 files in 2 categories"));
  CHECK_THAT(text.str(), Catch::Contains("skipped 2 files:"));
  CHECK_THAT(text.str(), Catch::Contains("bad.off: line 7: face 0 uses vertex 9, out of range"));
  CHECK_THAT(text.str(), Catch::Contains("rendering 7 / 7 meshes"));
  const Dataset<modelnet_16> loaded = load_native<modelnet_16>(out);
  const auto direct = convert_modelnet_folder<modelnet_16>(root, test_options());
  CHECK(loaded.category_names == direct.dataset.category_names);
  CHECK(loaded.test.viewgrids.storage() == direct.dataset.test.viewgrids.storage());
  CHECK(loaded.train.labels == direct.dataset.train.labels);
#ifdef LOOKAROUND_TEST_HDF5
  const fs::path h5 = root / "objects.h5";
  CHECK(std::system((std::string(LOOKAROUND_MODELNET_CONVERT) + " " + root.string() + " " +
                     h5.string() + " --val-share 0.34 --seed 5 --view-size 16 --quiet 2> /dev/null")
                        .c_str()) == 0);
  const Dataset<modelnet_16> from_h5 = load_hdf5<modelnet_16>(h5);
  CHECK(from_h5.test.viewgrids.storage() == direct.dataset.test.viewgrids.storage());
  CHECK(from_h5.test.labels == direct.dataset.test.labels);
  CHECK(from_h5.category_names == direct.dataset.category_names);
#endif
  // Help, bad usage and an empty folder.
  CHECK(std::system((std::string(LOOKAROUND_MODELNET_CONVERT) + " --help > /dev/null").c_str()) ==
        0);
  CHECK(
      std::system((std::string(LOOKAROUND_MODELNET_CONVERT) + " " + root.string() + " 2> /dev/null")
                      .c_str()) != 0);
  fs::create_directories(root / "empty/empty_cat/train");
  CHECK(WEXITSTATUS(std::system((std::string(LOOKAROUND_MODELNET_CONVERT) + " " +
                                 (root / "empty").string() + " " + (root / "x.lkd").string() +
                                 " --quiet 2> /dev/null")
                                    .c_str())) == 2);
  fs::remove_all(root);
}
#endif
