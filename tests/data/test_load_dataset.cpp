// load_dataset: the file's extension picks its reader; a file it cannot read is refused by name.
#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <lookaround/data/load_dataset.hpp>
#include <random>
#include <string>

using namespace lookaround;
namespace fs = std::filesystem;

namespace {

using LoadGrid = Geometry<1, 2, 8, 8, 1>;
using OtherGrid = Geometry<1, 2, 8, 8, 3>;  // the same views in colour

fs::path load_dataset_dir() {
  const fs::path d =
      fs::temp_directory_path() / ("lookaround_load_" + std::to_string(std::random_device{}()));
  fs::create_directories(d);
  return d;
}

Dataset<LoadGrid> load_dataset_sample() {
  Dataset<LoadGrid> d;
  d.category_names = {"a", "b"};
  d.train.viewgrids = ViewgridBatch<LoadGrid, std::uint8_t>(2);
  for (std::size_t i = 0; i < 2 * LoadGrid::grid_size; ++i)
    d.train.viewgrids.data()[i] = static_cast<std::uint8_t>(i % 251);
  d.train.labels["category"] = {1.0f, 0.0f};
  d.test.viewgrids = ViewgridBatch<LoadGrid, std::uint8_t>(1, std::uint8_t{9});
  return d;
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

}  // namespace

TEST_CASE("load_dataset reads a native file the library wrote", "[load_dataset]") {
  const fs::path dir = load_dataset_dir();
  const Dataset<LoadGrid> d = load_dataset_sample();
  save_native(dir / "d.lkd", d);
  const Dataset<LoadGrid> back = load_dataset<LoadGrid>(dir / "d.lkd");
  CHECK(back.category_names == d.category_names);
  REQUIRE(back.train.size() == 2);
  CHECK(std::equal(d.train.viewgrids.data(), d.train.viewgrids.data() + 2 * LoadGrid::grid_size,
                   back.train.viewgrids.data()));
  CHECK(back.train.labels.at("category") == d.train.labels.at("category"));
  CHECK(back.val.size() == 0);
  CHECK(back.test.size() == 1);
  CHECK(back.test.viewgrids.data()[0] == 9);
  fs::remove_all(dir);
}

TEST_CASE("load_dataset refuses a garbled, foreign, cut or missing file by name",
          "[load_dataset]") {
  const fs::path dir = load_dataset_dir();
  // Garbage under the native extension, and a file of another kind under an unknown one: both
  // go to the native reader, whose magic bytes refuse them (never a misread dataset).
  write_text(dir / "garbled.lkd", "LKARDATX and then anything at all");
  CHECK_THROWS_WITH(load_dataset<LoadGrid>(dir / "garbled.lkd"),
                    Catch::Contains((dir / "garbled.lkd").string()) &&
                        Catch::Contains("not a lookaround native dataset"));
  write_text(dir / "scenes.csv", "category,file\n0,a.png\n");
  CHECK_THROWS_WITH(load_dataset<LoadGrid>(dir / "scenes.csv"),
                    Catch::Contains((dir / "scenes.csv").string()) &&
                        Catch::Contains("not a lookaround native dataset"));
  // A native file cut short.
  save_native(dir / "whole.lkd", load_dataset_sample());
  {
    std::ifstream in(dir / "whole.lkd", std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(in), {}};
    std::ofstream(dir / "cut.lkd", std::ios::binary) << bytes.substr(0, bytes.size() - 5);
  }
  CHECK_THROWS_WITH(load_dataset<LoadGrid>(dir / "cut.lkd"),
                    Catch::Contains((dir / "cut.lkd").string()));
  CHECK_THROWS_WITH(
      load_dataset<LoadGrid>(dir / "absent.lkd"),
      Catch::Contains((dir / "absent.lkd").string()) && Catch::Contains("cannot open"));
  // Another geometry's file: expected and found named.
  CHECK_THROWS_WITH(load_dataset<OtherGrid>(dir / "whole.lkd"),
                    Catch::Contains("geometry mismatch"));
  fs::remove_all(dir);
}

TEST_CASE("load_dataset refuses HDF5 files without the adapter, naming the CMake option",
          "[load_dataset]") {
  const fs::path dir = load_dataset_dir();
  // Even a valid native file under an HDF5 name: the extension decides, as it would with the
  // adapter, so one program does not read a file another build would read differently.
  save_native(dir / "d.h5", load_dataset_sample());
  CHECK_THROWS_WITH(
      load_dataset<LoadGrid>(dir / "d.h5"),
      (dir / "d.h5").string() + ": HDF5 files need a build with -DLOOKAROUND_WITH_HDF5=ON");
  CHECK_THROWS_WITH(load_dataset<LoadGrid>(dir / "d.hdf5"),
                    Catch::Contains("-DLOOKAROUND_WITH_HDF5=ON"));
  CHECK(is_hdf5_path("x/y.h5"));
  CHECK(is_hdf5_path("y.hdf5"));
  CHECK_FALSE(is_hdf5_path("y.lkd"));
  CHECK_FALSE(is_hdf5_path("h5"));
  fs::remove_all(dir);
}
