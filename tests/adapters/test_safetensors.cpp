// The safetensors parser and writer: values of a file PyTorch wrote in every dtype read, and every
// malformation (truncation at each length, bad JSON, offsets, dtype/shape, absurd header length)
// failing with a named error and no allocation larger than the buffer.
#include <catch2/catch.hpp>
#include <fstream>
#include <lookaround/adapters/safetensors.hpp>

using namespace lookaround::adapters;
using Catch::Matchers::Contains;

// tests/adapters/allocation_probe.cpp: the largest single allocation between start and stop.
void allocation_probe_start();
std::size_t allocation_probe_stop();

namespace {
std::vector<std::byte> st_read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in);
  std::vector<char> c((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> out(c.size());
  std::memcpy(out.data(), c.data(), c.size());
  return out;
}

// A buffer with the given JSON header and `data` bytes of zeros after it.
std::vector<std::byte> st_buffer(const std::string& header, std::size_t data) {
  std::vector<std::byte> b(8 + header.size() + data, std::byte{0});
  const std::uint64_t n = header.size();
  std::memcpy(b.data(), &n, 8);
  std::memcpy(b.data() + 8, header.data(), header.size());
  return b;
}

// Parses under allocation tracking; returns the error message ("" if it parsed).
std::string st_error_of(const std::vector<std::byte>& b, std::size_t* largest = nullptr) {
  allocation_probe_start();
  std::string what;
  try {
    (void)parse_safetensors(b.data(), b.size());
  } catch (const SafetensorsError& e) {
    what = e.what();
  }
  const std::size_t most = allocation_probe_stop();
  if (largest) *largest = most;
  return what;
}

// The error message itself is allocated (it names the problem, ~100 characters).
constexpr std::size_t st_message_room = 512;
const std::string st_tiny = std::string(LOOKAROUND_FIXTURES_DIR) + "/weights/tiny.safetensors";
}  // namespace

TEST_CASE("safetensors: a file PyTorch wrote reads back in every dtype", "[safetensors]") {
  const SafetensorsFile f(st_tiny);
  const auto& v = f.view();
  CHECK(v.metadata.at("k") == "v");
  REQUIRE(v.tensors.size() == 4);
  std::vector<float> x(8);
  const auto* a = v.find("a");
  REQUIRE(a);
  CHECK(a->dtype == "F32");
  CHECK(a->shape == std::vector<std::uint64_t>{2, 3});
  safetensors_to_float(*a, x.data());
  for (int k = 0; k < 6; ++k) CHECK(x[static_cast<std::size_t>(k)] == 0.5f * static_cast<float>(k));
  const auto* b = v.find("b");
  REQUIRE((b && b->dtype == "F16"));
  safetensors_to_float(*b, x.data());
  CHECK(x[0] == 1.0f);
  CHECK(x[1] == -2.0f);
  CHECK(x[2] == 65504.0f);
  CHECK(x[3] == std::ldexp(1.0f, -24));  // the smallest subnormal half
  const auto* c = v.find("c");
  REQUIRE((c && c->dtype == "BF16"));
  safetensors_to_float(*c, x.data());
  CHECK(x[0] == 1.0f);
  CHECK(x[1] == -0.5f);
  CHECK(std::abs(x[2] / 3.0e38f - 1.0f) < 0.01f);
  const auto* n = v.find("n");
  REQUIRE((n && n->dtype == "I64" && n->shape.empty()));
  safetensors_to_float(*n, x.data());
  CHECK(x[0] == 7.0f);
  CHECK(v.find("absent") == nullptr);
}

TEST_CASE("safetensors: written bytes parse back to the same tensors", "[safetensors]") {
  const std::vector<float> w = {1.5f, -2.25f, 3.0f, 0.0f, 1e-7f, -1e7f}, s = {12.0f};
  const auto bytes = safetensors_bytes(
      {{"layer.weight", {2, 3}, w.data()}, {"steps", {}, s.data(), "I64"}}, {{"producer", "test"}});
  std::uint64_t header = 0;
  std::memcpy(&header, bytes.data(), 8);
  CHECK(header % 8 == 0);  // data aligned as the reference writer aligns it
  const auto v = parse_safetensors(bytes.data(), bytes.size());
  CHECK(v.metadata.at("producer") == "test");
  std::vector<float> x(6);
  safetensors_to_float(*v.find("layer.weight"), x.data());
  CHECK(x == w);
  CHECK(v.find("steps")->dtype == "I64");
  safetensors_to_float(*v.find("steps"), x.data());
  CHECK(x[0] == 12.0f);
}

TEST_CASE("safetensors: truncated at every length fails, never allocating more than the buffer",
          "[safetensors][malformed]") {
  const auto whole = st_read_file(st_tiny);
  REQUIRE(st_error_of(whole).empty());
  for (std::size_t len = 0; len < whole.size(); ++len) {
    CAPTURE(len);
    const std::vector<std::byte> cut(whole.begin(), whole.begin() + static_cast<long>(len));
    std::size_t largest = 0;
    const std::string what = st_error_of(cut, &largest);
    CHECK_THAT(what, Contains("safetensors:"));
    CHECK(largest <= std::max<std::size_t>(len, st_message_room));
  }
}

TEST_CASE("safetensors: each malformation is named", "[safetensors][malformed]") {
  const std::string ok = R"({"t":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})";
  REQUIRE(st_error_of(st_buffer(ok, 8)).empty());
  struct Case {
    std::string header;
    std::size_t data;
    const char* message;
  };
  const std::vector<Case> cases = {
      {R"({"t":{"dtype":"F32","shape":[2],"data_offsets":[0,8]})", 8, "bad JSON"},
      {R"(["t"])", 0, "not a JSON object"},
      {R"({"t":{"dtype":"F32","shape":[2],"data_offsets":[0,16]}})", 8, "out of the data"},
      {R"({"t":{"dtype":"F32","shape":[2],"data_offsets":[8,0]}})", 8, "out of the data"},
      {R"({"t":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},"u":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})",
       8, "overlaps"},
      {R"({"t":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})", 8,
       "unused bytes before tensor 't'"},
      {ok, 12, "bytes after the last tensor"},
      {R"({"t":{"dtype":"F32","shape":[3],"data_offsets":[0,8]}})", 8, "needs 12 bytes"},
      {R"({"t":{"dtype":"F16","shape":[2],"data_offsets":[0,8]}})", 8, "needs 4 bytes"},
      {R"({"t":{"dtype":"Q7","shape":[2],"data_offsets":[0,8]}})", 8, "unknown dtype Q7"},
      {R"({"t":{"dtype":"F32","shape":[-2],"data_offsets":[0,8]}})", 8, "non-negative integer"},
      {R"({"t":{"dtype":"F32","shape":[2.5],"data_offsets":[0,8]}})", 8, "non-negative integer"},
      {R"({"t":{"dtype":"F32","shape":[4294967296,4294967296,4294967296],"data_offsets":[0,8]}})",
       8, "more elements than the file has bytes"},
      {R"({"t":{"dtype":"F32","shape":[2],"data_offsets":[0]}})", 8, "[begin, end]"},
      {R"({"t":{"dtype":"F32","shape":[2]}})", 8, "exactly dtype, shape and data_offsets"},
      {R"({"t":{"dtype":"F32","shape":[[[2]]],"data_offsets":[0,8]}})", 8, "nests deeper"},
      {R"({"t":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},"t":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})",
       8, "names 't' twice"},
      {R"({"__metadata__":{"k":3},"t":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})", 8,
       "is not a string"},
      {R"({"t":{"dtype":7,"shape":[2],"data_offsets":[0,8]}})", 8, "dtype is not a string"},
  };
  for (const auto& c : cases) {
    CAPTURE(c.header);
    const auto b = st_buffer(c.header, c.data);
    std::size_t largest = 0;
    CHECK_THAT(st_error_of(b, &largest), Contains(c.message));
    CHECK(largest <= std::max<std::size_t>(b.size(), st_message_room));
  }
}

TEST_CASE("safetensors: an absurd header length is refused before any allocation",
          "[safetensors][malformed]") {
  for (std::uint64_t n :
       {std::uint64_t{0}, std::uint64_t{1}, std::uint64_t{1} << 40, ~std::uint64_t{0}}) {
    CAPTURE(n);
    std::vector<std::byte> b(64, std::byte{' '});
    std::memcpy(b.data(), &n, 8);
    std::size_t largest = 0;
    const std::string what = st_error_of(b, &largest);
    CHECK_THAT(what, Contains(n < 2 ? "cannot hold a JSON object" : "exceeds the 56 bytes"));
    CHECK(largest <= st_message_room);
  }
  // A float tensor in a dtype the library does not convert is named when read.
  const auto b = st_buffer(R"({"t":{"dtype":"I32","shape":[2],"data_offsets":[0,8]}})", 8);
  const auto v = parse_safetensors(b.data(), b.size());
  float x[2];
  CHECK_THROWS_WITH(safetensors_to_float(v.tensors.at(0), x), Contains("dtype I32"));
  CHECK_THROWS_WITH(SafetensorsFile("/nonexistent/x.safetensors"), Contains("cannot read"));
}
