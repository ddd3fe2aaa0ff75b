#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <lookaround/adapters/hdf5.hpp>
#include <random>

using namespace lookaround;
namespace fs = std::filesystem;
using G =
    Geometry<4, 8, 8, 8, 3, FirstAzimuthDeg<45>>;  // sun360's angles, 8 x 8 views (the fixture's)

namespace {
const fs::path fixtures = fs::path(LOOKAROUND_FIXTURES_DIR) / "hdf5";

fs::path temp_dir() {
  const fs::path d =
      fs::temp_directory_path() / ("lookaround_hdf5_" + std::to_string(std::random_device{}()));
  fs::create_directories(d);
  return d;
}
// The formula tools/make_hdf5_fixture.py documents.
int fixture_value(int s, int i, int n, int m, int c, int h, int w) {
  return (31 * s + 7 * i + 3 * n + 5 * m + 11 * c + 13 * h + 17 * w) % 256;
}
}  // namespace

TEST_CASE("hdf5: reads the h5py fixture in the published layout", "[hdf5]") {
  const Dataset<G> d = load_hdf5<G>(fixtures / "tiny_sun360_8.h5");
  REQUIRE(d.train.size() == 3);
  REQUIRE(d.val.size() == 2);
  REQUIRE(d.test.size() == 2);
  int mismatches = 0;
  const char* names[3] = {"train", "val", "test"};
  for (int s = 0; s < 3; ++s) {
    const auto& b = d.split(names[s]).viewgrids;
    for (std::size_t i = 0; i < b.size(); ++i)
      for (int n = 0; n < 4; ++n)
        for (int m = 0; m < 8; ++m)
          for (int c = 0; c < 3; ++c)
            for (int h = 0; h < 8; ++h)
              for (int w = 0; w < 8; ++w)
                mismatches +=
                    b(i, n, m, c, h, w) != fixture_value(s, static_cast<int>(i), n, m, c, h, w);
  }
  CHECK(mismatches == 0);
  CHECK(d.train.label("category") == std::vector<float>{0, 1, 2});
  CHECK(d.test.label("category") == std::vector<float>{0, 1});
  CHECK(d.train.label("surface_area")[1] == Approx(0.1));
  CHECK_FALSE(d.val.has_label("surface_area"));
  CHECK(d.category_names == std::vector<std::string>{"beach", "forest", "caf\xc3\xa9"});

  const Dataset<G> t = load_hdf5<G>(fixtures / "only_test.h5");
  CHECK(t.train.size() == 0);
  CHECK(t.test.size() == 2);
  CHECK(t.test.viewgrids(1, 3, 7, 2, 7, 7) == fixture_value(2, 1, 3, 7, 2, 7, 7));
}

TEST_CASE("hdf5: round trip keeps bytes, labels and names", "[hdf5]") {
  const fs::path dir = temp_dir();
  Dataset<G> d;
  d.train.viewgrids = ViewgridBatch<G, std::uint8_t>(4);
  for (std::size_t i = 0; i < 4 * G::grid_size; ++i)
    d.train.viewgrids.data()[i] = static_cast<std::uint8_t>(i * 13 % 251);
  d.train.labels["category"] = {3, 1, 4, 1};
  d.train.labels["light"] = {0.5f, -2, 1e6f, 0};
  d.test.viewgrids = ViewgridBatch<G, std::uint8_t>(1, std::uint8_t{77});
  d.category_names = {"a", "bb", ""};
  for (int level : {0, 6}) {
    save_hdf5(dir / "d.h5", d, level);
    CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}) == 1);
    const Dataset<G> e = load_hdf5<G>(dir / "d.h5");
    CHECK(e.train.viewgrids.storage() == d.train.viewgrids.storage());
    CHECK(e.train.labels == d.train.labels);
    CHECK(e.val.size() == 0);
    CHECK(e.test.viewgrids.storage() == d.test.viewgrids.storage());
    CHECK(e.test.labels.empty());
    CHECK(e.category_names == d.category_names);
  }
  fs::remove_all(dir);
}

TEST_CASE("hdf5: wrong rank, dtype, geometry or labels are named", "[hdf5]") {
  CHECK_THROWS_WITH(load_hdf5<G>(fixtures / "bad_rank.h5"),
                    Catch::Contains("'train' has rank 5 (3, 32, 3, 8, 8), expected rank 6"));
  CHECK_THROWS_WITH(load_hdf5<G>(fixtures / "bad_dtype.h5"),
                    Catch::Contains("'train' has element type float32, expected uint8"));
  CHECK_THROWS_WITH(load_hdf5<G>(fixtures / "bad_geometry.h5"),
                    Catch::Contains("'train' has shape (1, 4, 8, 3, 16, 16), expected "
                                    "(1, 4, 8, 3, 8, 8)"));
  CHECK_THROWS_WITH(load_hdf5<G>(fixtures / "bad_labels.h5"),
                    Catch::Contains("'train_category' has shape (2), expected (3)"));
  // The fixture read with another geometry.
  CHECK_THROWS_WITH(load_hdf5<sun360>(fixtures / "tiny_sun360_8.h5"),
                    Catch::Contains("expected (3, 4, 8, 3, 32, 32)"));
  CHECK_THROWS_WITH(load_hdf5<G>(fixtures / "missing.h5"), Catch::Contains("no such file"));
  const fs::path dir = temp_dir();
  { std::ofstream(dir / "text.h5") << "not hdf5 at all"; }
  CHECK_THROWS_WITH(load_hdf5<G>(dir / "text.h5"), Catch::Contains("not an HDF5 file"));
  // A truncated copy of a valid file.
  std::ifstream in(fixtures / "tiny_sun360_8.h5", std::ios::binary);
  std::vector<char> bytes{std::istreambuf_iterator<char>(in), {}};
  bytes.resize(bytes.size() * 2 / 3);
  {
    std::ofstream out(dir / "cut.h5", std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  CHECK_THROWS_AS(load_hdf5<G>(dir / "cut.h5"), std::runtime_error);
  fs::remove_all(dir);
}

TEST_CASE("hdf5: load_dataset_with_hdf5 reads either format by its extension", "[hdf5]") {
  const fs::path dir = temp_dir();
  Dataset<G> d;
  d.train.viewgrids = ViewgridBatch<G, std::uint8_t>(2, std::uint8_t{5});
  d.test.viewgrids = ViewgridBatch<G, std::uint8_t>(1, std::uint8_t{66});
  save_hdf5(dir / "d.h5", d);
  save_hdf5(dir / "d.hdf5", d);
  save_native(dir / "d.lkd", d);
  for (const char* name : {"d.h5", "d.hdf5", "d.lkd"}) {
    const Dataset<G> e = load_dataset_with_hdf5<G>(dir / name);
    CHECK(e.train.viewgrids.storage() == d.train.viewgrids.storage());
    CHECK(e.test.viewgrids.storage() == d.test.viewgrids.storage());
  }
  // The extension decides: a native file named .h5 goes to the HDF5 reader, which names it.
  fs::copy_file(dir / "d.lkd", dir / "native.h5");
  CHECK_THROWS_WITH(load_dataset_with_hdf5<G>(dir / "native.h5"),
                    Catch::Contains((dir / "native.h5").string()));
  fs::remove_all(dir);
}
