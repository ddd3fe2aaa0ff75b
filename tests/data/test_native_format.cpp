#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <lookaround/data/native_format.hpp>
#include <string>
#include <vector>

using namespace lookaround;
namespace fs = std::filesystem;
using G = Geometry<1, 2, 8, 8, 1>;  // 128 bytes a viewgrid

namespace {

fs::path temp_dir() {
  const fs::path d =
      fs::temp_directory_path() / ("lookaround_native_" + std::to_string(std::random_device{}()));
  fs::create_directories(d);
  return d;
}

Dataset<G> sample() {
  Dataset<G> d;
  d.category_names = {"beach", "forest", ""};
  d.train.viewgrids = ViewgridBatch<G, std::uint8_t>(3);
  for (std::size_t i = 0; i < 3 * G::grid_size; ++i)
    d.train.viewgrids.data()[i] = static_cast<std::uint8_t>((i * 7 + 3) % 256);
  d.train.labels["category"] = {0.0f, 2.0f, 1.0f};
  d.train.labels["surface_area"] = {0.25f, -1.5f, 1e-30f};
  d.val.viewgrids = ViewgridBatch<G, std::uint8_t>(1, std::uint8_t{200});
  d.val.labels["category"] = {1.0f};
  // test: empty, no labels
  return d;
}

std::vector<char> read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
void write_all(const fs::path& p, const std::vector<char>& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}
void put_u64(std::vector<char>& b, std::size_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b.at(at + i) = static_cast<char>((v >> (8 * i)) & 0xff);
}

// Offsets in the file written for sample(), computed by hand from the documented layout.
constexpr std::size_t geometry_at = 8 + 4;                      // after magic, version
constexpr std::size_t categories_at = geometry_at + 5 * 4 + 8;  // after N..W, first azimuth
constexpr std::size_t first_name_at = categories_at + 8;
constexpr std::size_t train_count_at = first_name_at + (8 + 5) + (8 + 6) + (8 + 0);

}  // namespace

TEST_CASE("native format: round trip keeps every byte, label and name", "[native]") {
  const fs::path dir = temp_dir();
  const Dataset<G> d = sample();
  save_native(dir / "d.lkd", d);
  // Only the final file remains: the temporary one was renamed.
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}) == 1);
  const std::size_t expected_size = train_count_at + 8 + 4 + (8 + 8) + (8 + 12) + 3 * 128 +
                                    3 * 4 * 2                    // train
                                    + 8 + 4 + (8 + 8) + 128 + 4  // val
                                    + 8 + 4;                     // test
  CHECK(fs::file_size(dir / "d.lkd") == expected_size);

  const Dataset<G> e = load_native<G>(dir / "d.lkd");
  CHECK(e.category_names == d.category_names);
  CHECK(e.train.viewgrids.storage() == d.train.viewgrids.storage());
  CHECK(e.val.viewgrids.storage() == d.val.viewgrids.storage());
  CHECK(e.test.size() == 0);
  CHECK(e.train.labels == d.train.labels);
  CHECK(e.val.labels == d.val.labels);
  CHECK(e.test.labels.empty());

  // Saving again over an existing file replaces it.
  Dataset<G> small;
  small.test.viewgrids = ViewgridBatch<G, std::uint8_t>(1, std::uint8_t{9});
  save_native(dir / "d.lkd", small);
  CHECK(load_native<G>(dir / "d.lkd").test.viewgrids(0, 0, 1, 0, 7, 7) == 9);
  fs::remove_all(dir);
}

TEST_CASE("native format: every truncation is a clear error", "[native]") {
  const fs::path dir = temp_dir();
  save_native(dir / "d.lkd", sample());
  const std::vector<char> full = read_all(dir / "d.lkd");
  for (std::size_t n = 0; n < full.size(); ++n) {
    write_all(dir / "cut.lkd", std::vector<char>(full.begin(), full.begin() + n));
    INFO("truncated to " << n << " bytes");
    CHECK_THROWS_WITH(load_native<G>(dir / "cut.lkd"),
                      Catch::Contains("truncated") || Catch::Contains("wrong magic"));
  }
  // Extra bytes at the end are reported too.
  std::vector<char> longer = full;
  longer.push_back('x');
  write_all(dir / "long.lkd", longer);
  CHECK_THROWS_WITH(load_native<G>(dir / "long.lkd"), Catch::Contains("1 unexpected trailing"));
  fs::remove_all(dir);
}

TEST_CASE("native format: wrong magic, version and geometry are named", "[native]") {
  const fs::path dir = temp_dir();
  save_native(dir / "d.lkd", sample());
  std::vector<char> bytes = read_all(dir / "d.lkd");

  auto bad = bytes;
  bad[0] = 'X';
  write_all(dir / "bad.lkd", bad);
  CHECK_THROWS_WITH(load_native<G>(dir / "bad.lkd"), Catch::Contains("wrong magic"));

  bad = bytes;
  bad[8] = 2;
  write_all(dir / "bad.lkd", bad);
  CHECK_THROWS_WITH(load_native<G>(dir / "bad.lkd"), Catch::Contains("version 2"));

  using Other = Geometry<1, 2, 16, 16, 1>;
  CHECK_THROWS_WITH(load_native<Other>(dir / "d.lkd"),
                    Catch::Contains("expected (N, M, C, H, W) = (1, 2, 1, 16, 16), found "
                                    "(N, M, C, H, W) = (1, 2, 1, 8, 8)"));
  using Rotated = Geometry<1, 2, 8, 8, 1, FirstAzimuthDeg<0>>;  // same shape, other angles
  CHECK_THROWS_WITH(load_native<Rotated>(dir / "d.lkd"), Catch::Contains("first azimuth"));

  CHECK_THROWS_WITH(load_native<G>(dir / "missing.lkd"), Catch::Contains("cannot open"));
  fs::remove_all(dir);
}

TEST_CASE("native format: absurd counts fail before any allocation", "[native]") {
  const fs::path dir = temp_dir();
  save_native(dir / "d.lkd", sample());
  const std::vector<char> bytes = read_all(dir / "d.lkd");
  const std::uint64_t huge = std::uint64_t{1} << 62;

  auto bad = bytes;
  put_u64(bad, categories_at, huge);
  write_all(dir / "bad.lkd", bad);
  CHECK_THROWS_WITH(load_native<G>(dir / "bad.lkd"), Catch::Contains("corrupt category count"));

  bad = bytes;
  put_u64(bad, first_name_at, huge);
  write_all(dir / "bad.lkd", bad);
  CHECK_THROWS_WITH(load_native<G>(dir / "bad.lkd"), Catch::Contains("category name claims"));

  bad = bytes;
  put_u64(bad, train_count_at, huge);
  write_all(dir / "bad.lkd", bad);
  CHECK_THROWS_WITH(load_native<G>(dir / "bad.lkd"),
                    Catch::Contains("split 'train' claims 4611686018427387904 viewgrids"));

  bad = bytes;
  put_u64(bad, train_count_at, 4);  // one more than stored: the file ends too early
  write_all(dir / "bad.lkd", bad);
  CHECK_THROWS_WITH(load_native<G>(dir / "bad.lkd"), Catch::Contains("truncated"));

  bad = bytes;
  for (int i = 0; i < 4; ++i) bad[train_count_at + 8 + i] = static_cast<char>(0xff);
  write_all(dir / "bad.lkd", bad);
  CHECK_THROWS_WITH(load_native<G>(dir / "bad.lkd"), Catch::Contains("label column count"));
  fs::remove_all(dir);
}

TEST_CASE("native format: inconsistent datasets and unwritable paths are refused", "[native]") {
  const fs::path dir = temp_dir();
  Dataset<G> d = sample();
  d.val.labels["category"] = {1.0f, 2.0f};
  CHECK_THROWS_WITH(save_native(dir / "d.lkd", d), Catch::Contains("label 'category' has 2"));
  CHECK_FALSE(fs::exists(dir / "d.lkd"));
  CHECK_THROWS_WITH(save_native(dir / "no" / "such" / "folder.lkd", sample()),
                    Catch::Contains("cannot create"));
  fs::remove_all(dir);
}

TEST_CASE("native format: many label columns load in near-linear time", "[native]") {
  // Only the file size bounds the column count: a quadratic duplicate check took 6 s on a
  // 640 KB file (found by fuzzing). 200000 columns are 3 MB here: about a second, minutes
  // when quadratic.
  const fs::path dir = temp_dir();
  Dataset<G> d;
  constexpr int columns = 200000;
  for (int k = 0; k < columns; ++k) d.train.labels[std::to_string(1000000 + k)] = {};
  save_native(dir / "wide.lkd", d);
  const auto start = std::chrono::steady_clock::now();
  const Dataset<G> loaded = load_native<G>(dir / "wide.lkd");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(loaded.train.labels.size() == static_cast<std::size_t>(columns));
  CHECK(seconds < 10.0);

  // The last name made equal to the first is still found.
  auto bytes = read_all(dir / "wide.lkd");
  const std::string first = "1000000", last = std::to_string(1000000 + columns - 1);
  const auto at = std::search(bytes.begin(), bytes.end(), last.begin(), last.end());
  REQUIRE(at != bytes.end());
  std::copy(first.begin(), first.end(), at);
  write_all(dir / "wide.lkd", bytes);
  CHECK_THROWS_WITH(load_native<G>(dir / "wide.lkd"),
                    Catch::Contains("duplicate label '1000000' in split 'train'"));
  fs::remove_all(dir);
}
