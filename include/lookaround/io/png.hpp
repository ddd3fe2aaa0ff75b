// PNG and JPEG out for Images, viewgrids and panoramas through stb_image_write (link
// lookaround::stb; Debian's libstb ships the implementations compiled), PNG and JPEG in through
// libpng and libjpeg-turbo (io/image_decoder.hpp), and a small bitmap font for labels
// (stb_easy_font, header-only).
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include <stb_easy_font.h>
#include <stb_image_write.h>

#include "lookaround/io/image.hpp"
#include "lookaround/io/image_decoder.hpp"

namespace lookaround {

/// Largest file read_image reads into memory (1 GiB; an RGB panorama of max_image_pixels as an
/// uncompressed PNG is 192 MiB).
inline constexpr std::uintmax_t max_image_file_bytes = std::uintmax_t{1} << 30;

/// `img` encoded as PNG bytes.
inline std::vector<std::uint8_t> encode_png(const Image& img) {
  img.validate("encode_png");
  if (img.empty()) throw std::invalid_argument("encode_png: the image is empty");
  std::vector<std::uint8_t> out;
  auto sink = [](void* ctx, void* data, int size) {
    auto* v = static_cast<std::vector<std::uint8_t>*>(ctx);
    const auto* p = static_cast<const std::uint8_t*>(data);
    v->insert(v->end(), p, p + size);
  };
  if (!stbi_write_png_to_func(sink, &out, img.width, img.height, img.channels, img.pixels.data(),
                              img.width * img.channels))
    throw std::runtime_error("encode_png: stb_image_write failed");
  return out;
}

/// `img` encoded as JPEG bytes of the given quality (1 to 100); alpha is dropped by readers.
inline std::vector<std::uint8_t> encode_jpeg(const Image& img, int quality = 90) {
  img.validate("encode_jpeg");
  if (img.empty()) throw std::invalid_argument("encode_jpeg: the image is empty");
  std::vector<std::uint8_t> out;
  auto sink = [](void* ctx, void* data, int size) {
    auto* v = static_cast<std::vector<std::uint8_t>*>(ctx);
    const auto* p = static_cast<const std::uint8_t*>(data);
    v->insert(v->end(), p, p + size);
  };
  if (!stbi_write_jpg_to_func(sink, &out, img.width, img.height, img.channels, img.pixels.data(),
                              std::clamp(quality, 1, 100)))
    throw std::runtime_error("encode_jpeg: stb_image_write failed");
  return out;
}

namespace detail {
inline void write_file_atomically(const std::filesystem::path& path,
                                  const std::vector<std::uint8_t>& bytes, const char* who) {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(std::string(who) + ": cannot create " + tmp.string());
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw std::runtime_error(std::string(who) + ": write error on " + tmp.string());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error(std::string(who) + ": cannot write " + path.string() + ": " +
                             ec.message());
  }
}
}  // namespace detail

/// Writes `img` as a PNG file (through a temporary file renamed into place).
inline void write_png(const std::filesystem::path& path, const Image& img) {
  detail::write_file_atomically(path, encode_png(img), "write_png");
}

/// Writes `img` as a JPEG file of the given quality.
inline void write_jpeg(const std::filesystem::path& path, const Image& img, int quality = 90) {
  detail::write_file_atomically(path, encode_jpeg(img, quality), "write_jpeg");
}

/// Reads a PNG or JPEG file (see decode_image). Throws std::runtime_error naming the
/// file and the reason when it is missing, unreadable, corrupt or too large.
inline Image read_image(const std::filesystem::path& path, int channels = 0) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("read_image: cannot open " + path.string());
  std::error_code ec;
  if (std::filesystem::file_size(path, ec) > max_image_file_bytes && !ec)
    throw std::runtime_error("read_image: " + path.string() + ": file too large");
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), {}};
  if (in.bad()) throw std::runtime_error("read_image: read error on " + path.string());
  return decode_image(bytes.data(), bytes.size(), channels, path.string());
}

/// Writes one viewgrid of `batch` as a picture of N x M views (see viewgrid_image).
template <ViewgridGeometry G>
void write_viewgrid_png(const std::filesystem::path& path,
                        const ViewgridBatch<G, std::uint8_t>& batch, std::size_t item,
                        const ViewgridPictureOptions& options = {}) {
  write_png(path, viewgrid_image(batch, item, options));
}

/// Writes an equirectangular panorama (an Image; column 0 at azimuth 0, row 0 at the zenith).
inline void write_panorama_png(const std::filesystem::path& path, const Image& panorama) {
  write_png(path, panorama);
}

/// Draws ASCII `text` (newlines allowed) with its top-left corner at (x, y); each font pixel is
/// `scale` x `scale` image pixels (glyphs are about 6 x 7 font pixels). Clipped to the image.
inline void draw_text(Image& img, int x, int y, const std::string& text,
                      const std::vector<std::uint8_t>& colour, int scale = 1) {
  std::string copy = text;  // stb_easy_font takes a non-const char*
  std::vector<unsigned char> buffer(300 * (copy.size() + 1));
  const int quads = stb_easy_font_print(0, 0, copy.data(), nullptr, buffer.data(),
                                        static_cast<int>(buffer.size()));
  for (int q = 0; q < quads; ++q) {
    float lo[2] = {1e9f, 1e9f}, hi[2] = {-1e9f, -1e9f};
    for (int v = 0; v < 4; ++v) {
      float p[2];
      std::memcpy(p, buffer.data() + (4 * q + v) * 16, sizeof p);  // x, y, z float, rgba
      for (int k = 0; k < 2; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
    }
    fill_rectangle(img, x + static_cast<int>(lo[0]) * scale, y + static_cast<int>(lo[1]) * scale,
                   x + static_cast<int>(hi[0]) * scale, y + static_cast<int>(hi[1]) * scale,
                   colour);
  }
}

/// Reads an equirectangular panorama as an RGB Image (JPEG or PNG).
inline Image read_panorama(const std::filesystem::path& path) {
  return read_image(path, 3);
}

}  // namespace lookaround
