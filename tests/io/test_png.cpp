#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <lookaround/io/png.hpp>
#include <random>

using namespace lookaround;
namespace fs = std::filesystem;
using G = Geometry<2, 3, 8, 8, 3>;

namespace {
fs::path temp_dir() {
  const fs::path d =
      fs::temp_directory_path() / ("lookaround_io_" + std::to_string(std::random_device{}()));
  fs::create_directories(d);
  return d;
}
}  // namespace

TEST_CASE("png: RGB and gray images survive a round trip byte for byte", "[png]") {
  const fs::path dir = temp_dir();
  Image rgb(7, 5, 3);
  for (std::size_t i = 0; i < rgb.pixels.size(); ++i)
    rgb.pixels[i] = static_cast<std::uint8_t>(i * 37 % 256);
  write_png(dir / "rgb.png", rgb);
  const Image back = read_image(dir / "rgb.png");
  CHECK(back.width == 7);
  CHECK(back.height == 5);
  CHECK(back.channels == 3);
  CHECK(back.pixels == rgb.pixels);
  CHECK_FALSE(fs::exists(dir / "rgb.png.tmp"));

  Image gray(3, 4, 1, 9);
  gray.at(2, 3) = 250;
  write_png(dir / "gray.png", gray);
  CHECK(read_image(dir / "gray.png").pixels == gray.pixels);
  // Asking for 3 channels replicates gray.
  const Image as_rgb = read_image(dir / "gray.png", 3);
  CHECK(as_rgb.channels == 3);
  CHECK(as_rgb.at(2, 3, 1) == 250);
  fs::remove_all(dir);
}

TEST_CASE("png: JPEG panoramas load approximately", "[png]") {
  const fs::path dir = temp_dir();
  Image pano(64, 32, 3);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 64; ++x) pano.set(x, y, {static_cast<std::uint8_t>(x * 4), 100, 200});
  write_jpeg(dir / "p.jpg", pano, 95);
  const Image back = read_panorama(dir / "p.jpg");
  REQUIRE(back.width == 64);
  REQUIRE(back.channels == 3);
  int worst = 0;
  for (std::size_t i = 0; i < back.pixels.size(); ++i)
    worst = std::max(worst, std::abs(back.pixels[i] - pano.pixels[i]));
  CHECK(worst < 16);
  fs::remove_all(dir);
}

TEST_CASE("png: missing, corrupt and empty files give errors that name the file", "[png]") {
  const fs::path dir = temp_dir();
  CHECK_THROWS_WITH(read_image(dir / "none.png"),
                    Catch::Contains("cannot open") && Catch::Contains("none.png"));
  { std::ofstream(dir / "bad.png") << "this is not an image"; }
  CHECK_THROWS_WITH(read_image(dir / "bad.png"), Catch::Contains("bad.png: not a readable image"));
  CHECK_THROWS_WITH(read_image(dir / "bad.png"), Catch::Contains("only PNG and JPEG"));
  { std::ofstream(dir / "empty.jpg"); }
  CHECK_THROWS_WITH(read_image(dir / "empty.jpg"), Catch::Contains("empty file"));
  // A truncated PNG: the header is fine, the pixels are missing.
  Image img(40, 40, 3, 7);
  img.at(3, 3, 0) = 1;
  std::vector<std::uint8_t> bytes = encode_png(img);
  bytes.resize(bytes.size() / 2);
  CHECK_THROWS_WITH(decode_image(bytes.data(), bytes.size(), 0, "half.png"),
                    Catch::Contains("half.png"));
  // A header claiming a huge image is refused before decoding.
  std::vector<std::uint8_t> huge = encode_png(Image(1, 1, 1));
  for (int k : {16, 17, 18, 19, 20, 21, 22, 23}) huge[static_cast<std::size_t>(k)] = 0;
  huge[17] = 0x7f, huge[21] = 0x7f;  // width = height = 0x7f0000
  CHECK_THROWS_AS(decode_image(huge.data(), huge.size()), std::runtime_error);
  CHECK_THROWS_AS(write_png(dir / "no" / "dir.png", img), std::runtime_error);
  CHECK_THROWS_AS(encode_png(Image()), std::invalid_argument);
  fs::remove_all(dir);
}

TEST_CASE("image: a viewgrid picture puts the sky on top and azimuths left to right", "[png]") {
  ViewgridBatch<G, std::uint8_t> b(1);
  for (int e = 0; e < 2; ++e)
    for (int a = 0; a < 3; ++a)
      for (int c = 0; c < 3; ++c)
        b.channel(0, e, a, c).setConstant(static_cast<std::uint8_t>(10 * (e * 3 + a) + c));
  b(0, 1, 2, 0, 0, 7) = 255;  // top-right pixel of the top-right view
  const Image img = viewgrid_image(b, 0, {2, 1, {200}});
  // 3 views of 16 pixels and 4 separators across; 2 views and 3 separators down.
  CHECK(img.width == 3 * 16 + 4);
  CHECK(img.height == 2 * 16 + 3);
  CHECK(img.at(0, 0, 0) == 200);           // separator
  CHECK(img.at(1, 1, 0) == 30);            // top-left: elevation 1, azimuth 0
  CHECK(img.at(1, 1, 2) == 32);            // its blue channel
  CHECK(img.at(1, 18, 0) == 0);            // bottom-left: elevation 0, azimuth 0
  CHECK(img.at(18, 18, 0) == 10);          // elevation 0, azimuth 1
  CHECK(img.at(3 * 16 + 2, 1, 0) == 255);  // the marked pixel, scaled 2x: x 49..50
  CHECK(img.at(3 * 16 + 1, 2, 0) == 255);
  CHECK(img.at(3 * 16 + 0, 1, 0) == 50);  // its left neighbour

  Image canvas(10, 10, 3, 0);
  draw_rectangle(canvas, 2, 2, 8, 8, {255, 0, 0});
  CHECK(canvas.at(2, 5, 0) == 255);
  CHECK(canvas.at(7, 7, 0) == 255);
  CHECK(canvas.at(5, 5, 0) == 0);  // outline only
  CHECK(canvas.at(1, 1, 0) == 0);
  draw_line(canvas, 0, 9, 9, 0, {0, 255, 0});
  CHECK(canvas.at(9, 0, 1) == 255);
  CHECK(canvas.at(4, 5, 1) == 255);
  Image text(60, 20, 1, 0);
  draw_text(text, 1, 1, "AB", {255});
  int lit = 0;
  for (auto v : text.pixels) lit += v == 255;
  CHECK(lit > 10);
  CHECK_THROWS_AS(fill_rectangle(canvas, 0, 0, 1, 1, {1, 2}), std::invalid_argument);
  CHECK_THROWS_WITH(canvas.set(0, 0, {1, 2}), Catch::Contains("needs 1 or 3 values, got 2"));
  CHECK_NOTHROW(canvas.set(-1, 0, {1, 2}));  // outside: clipped before anything is read
  CHECK(to_gray(Image(1, 1, 3, 100)).pixels == std::vector<std::uint8_t>{100});
}

namespace {
std::vector<std::uint8_t> bytes_of(const std::string& s) {
  return {s.begin(), s.end()};
}
void put_be16(std::vector<std::uint8_t>& b, std::size_t at, int v) {
  b.at(at) = static_cast<std::uint8_t>(v >> 8), b.at(at + 1) = static_cast<std::uint8_t>(v);
}
// Offset of the first byte after JPEG marker 0xff `code` (its 2-byte length), or npos.
std::size_t after_marker(const std::vector<std::uint8_t>& b, std::uint8_t code) {
  for (std::size_t i = 0; i + 1 < b.size(); ++i)
    if (b[i] == 0xff && b[i + 1] == code) return i + 2;
  return std::string::npos;
}
}  // namespace

TEST_CASE("png: headers of formats the library never meant to read are refused at once", "[png]") {
  // Found by fuzzing the stb decoder: these headers made it allocate and fill gigabytes.
  auto hdr = bytes_of("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 13000 +X 13000\n\n");
  auto psd = bytes_of(std::string("8BPS\0\1\0\0\0\0\0\0\0\3", 14));
  for (int v : {30000, 30000})
    psd.push_back(static_cast<std::uint8_t>(v >> 24)),
        psd.push_back(static_cast<std::uint8_t>(v >> 16)),
        psd.push_back(static_cast<std::uint8_t>(v >> 8)),
        psd.push_back(static_cast<std::uint8_t>(v));
  for (int v : {0, 8, 0, 3}) psd.push_back(static_cast<std::uint8_t>(v));  // depth 8, RGB
  psd.resize(40, 0);  // empty colour data, resources and layers; raw pixels
  auto gif = bytes_of(std::string("GIF89a\x00\x53\x00\x29\x00\x00\x00,", 14));
  gif.push_back(0);  // width 21248, height 10496, then an image descriptor cut short
  REQUIRE(hdr.size() == 54);
  REQUIRE(gif.size() == 15);
  for (const auto* bytes : {&hdr, &psd, &gif}) {
    const auto start = std::chrono::steady_clock::now();
    CHECK_THROWS_WITH(decode_image(bytes->data(), bytes->size(), 0, "hostile"),
                      Catch::Contains("hostile: not a readable image (only PNG and JPEG"));
    CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(1));
  }
}

TEST_CASE("png: a JPEG whose Huffman code counts sum past 256 is a clear error", "[png]") {
  // Debian's stb 2.27 wrote past its Huffman table on this (found by fuzzing with UBSan).
  Image img(16, 16, 3, 90);
  std::vector<std::uint8_t> jpeg = encode_jpeg(img, 90);
  const std::size_t dht = after_marker(jpeg, 0xc4);
  REQUIRE(dht != std::string::npos);
  // Length (2 bytes), class and id (1 byte), then 16 code counts: 17 each sums to 272.
  for (std::size_t k = 0; k < 16; ++k) jpeg.at(dht + 3 + k) = 17;
  CHECK_THROWS_WITH(
      decode_image(jpeg.data(), jpeg.size(), 3, "dht.jpg"),
      Catch::Contains("dht.jpg: not a readable JPEG") && Catch::Contains("Huffman table"));
}

TEST_CASE("png: JPEG and PNG headers claiming huge sizes are refused before decoding", "[png]") {
  Image img(16, 16, 3, 90);
  std::vector<std::uint8_t> jpeg = encode_jpeg(img, 90);
  const std::size_t sof = after_marker(jpeg, 0xc0);
  REQUIRE(sof != std::string::npos);
  put_be16(jpeg, sof + 3, 60000);  // height, then width
  put_be16(jpeg, sof + 5, 60000);
  CHECK_THROWS_WITH(decode_image(jpeg.data(), jpeg.size()),
                    Catch::Contains("60000 x 60000 pixels is too large"));
  // A truncated JPEG is an error, not a picture filled in with grey.
  jpeg = encode_jpeg(img, 90);
  jpeg.resize(jpeg.size() - 20);
  CHECK_THROWS_WITH(decode_image(jpeg.data(), jpeg.size(), 0, "cut.jpg"),
                    Catch::Contains("cut.jpg") && Catch::Contains("Premature end of JPEG"));
  // PNG: a 40000 x 40000 header with no pixels.
  std::vector<std::uint8_t> png = encode_png(Image(1, 1, 1));
  for (std::size_t at : {16, 20}) png[at] = 0, png[at + 1] = 0, put_be16(png, at + 2, 40000);
  CHECK_THROWS_AS(decode_image(png.data(), png.size()), std::runtime_error);
}

TEST_CASE("png: channel conversions follow the file's layout", "[png]") {
  Image rgba(3, 2, 4);
  for (std::size_t i = 0; i < rgba.pixels.size(); ++i)
    rgba.pixels[i] = static_cast<std::uint8_t>(40 * i + 5);
  const std::vector<std::uint8_t> png = encode_png(rgba);
  const Image same = decode_image(png.data(), png.size());
  CHECK(same.channels == 4);
  CHECK(same.pixels == rgba.pixels);
  const Image rgb = decode_image(png.data(), png.size(), 3);
  CHECK(rgb.at(2, 1, 2) == rgba.at(2, 1, 2));
  const Image gray = decode_image(png.data(), png.size(), 1);
  CHECK(gray.at(1, 0) ==
        (77 * rgba.at(1, 0, 0) + 150 * rgba.at(1, 0, 1) + 29 * rgba.at(1, 0, 2)) / 256);
  const Image ga = decode_image(png.data(), png.size(), 2);
  CHECK(ga.at(1, 1, 1) == rgba.at(1, 1, 3));
  // A JPEG (stb writes YCbCr) asked for RGBA is opaque; asked for gray it is gray.
  const std::vector<std::uint8_t> jpeg = encode_jpeg(Image(8, 8, 1, 128), 95);
  CHECK(decode_image(jpeg.data(), jpeg.size(), 1).channels == 1);
  const Image opaque = decode_image(jpeg.data(), jpeg.size(), 4);
  CHECK(opaque.at(3, 3, 3) == 255);
  CHECK(std::abs(opaque.at(3, 3, 0) - 128) <= 2);
}

namespace {
// A 16 x 16 progressive JPEG written with libjpeg: DC first, then each component's AC
// coefficients in `bands` scans of their own (3 * bands + 1 scans in all).
std::vector<std::uint8_t> progressive_jpeg(int bands) {
  jpeg_compress_struct c{};
  jpeg_error_mgr errors{};
  c.err = jpeg_std_error(&errors);
  jpeg_create_compress(&c);
  unsigned char* out = nullptr;
  unsigned long size = 0;
  jpeg_mem_dest(&c, &out, &size);
  c.image_width = 16, c.image_height = 16, c.input_components = 3, c.in_color_space = JCS_RGB;
  jpeg_set_defaults(&c);
  std::vector<jpeg_scan_info> scans{{3, {0, 1, 2, 0}, 0, 0, 0, 0}};
  for (int comp = 0; comp < 3; ++comp)
    for (int b = 0; b < bands; ++b)
      scans.push_back({1, {comp, 0, 0, 0}, 1 + 63 * b / bands, 63 * (b + 1) / bands, 0, 0});
  c.scan_info = scans.data();
  c.num_scans = static_cast<int>(scans.size());
  jpeg_start_compress(&c, TRUE);
  std::vector<unsigned char> row(16 * 3);
  for (int y = 0; y < 16; ++y) {
    for (int x = 0; x < 48; ++x)
      row[static_cast<std::size_t>(x)] = static_cast<unsigned char>(x * 5 + y);
    JSAMPROW p = row.data();
    jpeg_write_scanlines(&c, &p, 1);
  }
  jpeg_finish_compress(&c);
  jpeg_destroy_compress(&c);
  std::vector<std::uint8_t> bytes(out, out + size);
  std::free(out);
  return bytes;
}
}  // namespace

TEST_CASE("png: progressive JPEGs decode, but not with more scans than max_jpeg_scans", "[png]") {
  // Each scan is a pass over the whole image: many tiny scans cost time out of all proportion.
  const std::vector<std::uint8_t> few = progressive_jpeg(3);  // 10 scans
  const Image img = decode_image(few.data(), few.size());
  CHECK(img.width == 16);
  CHECK(img.channels == 3);
  CHECK(std::abs(img.at(4, 2, 0) - (4 * 3 * 5 + 2)) < 24);
  const std::vector<std::uint8_t> many = progressive_jpeg(63);  // 190 scans
  CHECK_THROWS_WITH(decode_image(many.data(), many.size(), 0, "scans.jpg"),
                    Catch::Contains("scans.jpg") &&
                        Catch::Contains("more than " + std::to_string(max_jpeg_scans)));
}
