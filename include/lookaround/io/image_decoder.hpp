// decode_image: PNG and JPEG bytes from untrusted sources to an Image, through libpng's
// simplified API and libjpeg-turbo (maintained and fuzzed for hostile input; link lookaround::stb,
// which carries PNG::PNG and JPEG::JPEG). Other formats are refused; the header's size is checked
// before any pixel buffer is made.
#pragma once

#include <algorithm>
#include <csetjmp>
#include <cstdint>
#include <cstdio>  // jpeglib.h needs FILE and size_t declared first
#include <stdexcept>
#include <string>

#include <jpeglib.h>
#include <png.h>

#include "lookaround/io/image.hpp"

namespace lookaround {

/// Largest image decode_image makes, in pixels: 2^26, room for SUN360's full panoramas
/// (9104 x 4552) and at most 256 MiB of RGBA.
inline constexpr std::uint64_t max_image_pixels = std::uint64_t{1} << 26;
/// Most scans a progressive JPEG may have: each scan is a pass over the whole image, so a
/// hostile file of many tiny scans costs time out of proportion to its size.
inline constexpr int max_jpeg_scans = 100;

namespace detail {

inline bool is_png(const std::uint8_t* p, std::size_t n) {
  static constexpr std::uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return n >= 8 && std::equal(sig, sig + 8, p);
}
inline bool is_jpeg(const std::uint8_t* p, std::size_t n) {
  return n >= 3 && p[0] == 0xff && p[1] == 0xd8 && p[2] == 0xff;
}

inline void check_image_size(std::uint64_t w, std::uint64_t h, const std::string& what) {
  if (w == 0 || h == 0 || w * h > max_image_pixels)
    throw std::runtime_error("read_image: " + what + ": image of " + std::to_string(w) + " x " +
                             std::to_string(h) + " pixels is " + (w && h ? "too large" : "empty") +
                             " (limit " + std::to_string(max_image_pixels) + " pixels)");
}

/// `img` with `channels` channels, converting as stb_image did (gray = (77 R + 150 G + 29 B) /
/// 256, alpha dropped or added opaque, gray replicated).
inline Image convert_channels(Image img, int channels) {
  if (channels == 0 || channels == img.channels) return img;
  Image out(img.width, img.height, channels);
  const int from = img.channels;
  for (std::size_t i = 0, n = static_cast<std::size_t>(img.width) * img.height; i < n; ++i) {
    const std::uint8_t* p = &img.pixels[i * static_cast<std::size_t>(from)];
    std::uint8_t* q = &out.pixels[i * static_cast<std::size_t>(channels)];
    const bool colour = from >= 3;
    const std::uint8_t gray =
        colour ? static_cast<std::uint8_t>((77 * p[0] + 150 * p[1] + 29 * p[2]) >> 8) : p[0];
    const std::uint8_t alpha = from == 2 ? p[1] : from == 4 ? p[3] : 255;
    if (channels <= 2) {
      q[0] = gray;
    } else {
      for (int c = 0; c < 3; ++c) q[c] = colour ? p[c] : p[0];
    }
    if (channels == 2 || channels == 4) q[channels - 1] = alpha;
  }
  return out;
}

inline Image decode_png(const std::uint8_t* data, std::size_t size, const std::string& what) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  // libpng's simplified API catches its own errors (it frees `image` and returns 0).
  if (!png_image_begin_read_from_memory(&image, data, size))
    throw std::runtime_error("read_image: " + what + ": not a readable PNG (" + image.message +
                             ")");
  try {
    check_image_size(image.width, image.height, what);
  } catch (...) {
    png_image_free(&image);
    throw;
  }
  const bool colour = (image.format & PNG_FORMAT_FLAG_COLOR) != 0;
  const bool alpha = (image.format & PNG_FORMAT_FLAG_ALPHA) != 0;
  const int channels = (colour ? 3 : 1) + (alpha ? 1 : 0);
  // 8-bit sRGB out, palettes expanded: the file's own channel layout, no colour map.
  image.format = colour ? (alpha ? PNG_FORMAT_RGBA : PNG_FORMAT_RGB)
                        : (alpha ? PNG_FORMAT_GA : PNG_FORMAT_GRAY);
  Image img;
  try {
    img = Image(static_cast<int>(image.width), static_cast<int>(image.height), channels);
  } catch (...) {
    png_image_free(&image);
    throw;
  }
  if (!png_image_finish_read(&image, nullptr, img.pixels.data(),
                             static_cast<png_int_32>(image.width) * channels, nullptr))
    throw std::runtime_error("read_image: " + what + ": cannot decode the PNG (" + image.message +
                             ")");
  return img;
}

// libjpeg reports errors through a callback that must not return; it longjmps back into the
// jpeg_* functions below, which hold no object with a destructor (a longjmp would skip it).
struct JpegErrors {
  jpeg_error_mgr mgr;  // first, so that cinfo->err points to the whole struct
  jpeg_progress_mgr progress;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};

inline JpegErrors& jpeg_errors(j_common_ptr cinfo) {
  return *reinterpret_cast<JpegErrors*>(cinfo->err);
}
inline void jpeg_fail(j_common_ptr cinfo) {
  (*cinfo->err->format_message)(cinfo, jpeg_errors(cinfo).message);
  std::longjmp(jpeg_errors(cinfo).jump, 1);
}
// A warning is corrupt or missing data, which libjpeg would fill in and go on decoding: refused
// like a truncated file (libjpeg's TurboJPEG calls this "stop on warning").
inline void jpeg_message(j_common_ptr cinfo, int level) {
  if (level < 0) jpeg_fail(cinfo);
}
inline void jpeg_count_scans(j_common_ptr cinfo) {
  const auto* d = reinterpret_cast<j_decompress_ptr>(cinfo);
  if (d->is_decompressor && d->input_scan_number > max_jpeg_scans) {
    std::snprintf(jpeg_errors(cinfo).message, JMSG_LENGTH_MAX, "more than %d progressive scans",
                  max_jpeg_scans);
    std::longjmp(jpeg_errors(cinfo).jump, 1);
  }
}

inline bool jpeg_begin(jpeg_decompress_struct* cinfo, JpegErrors* errors, const std::uint8_t* data,
                       std::size_t size) {
  if (setjmp(errors->jump)) return false;
  jpeg_create_decompress(cinfo);
  cinfo->mem->max_memory_to_use = 1L << 30;
  cinfo->progress = &errors->progress;
  jpeg_mem_src(cinfo, data, static_cast<unsigned long>(size));
  jpeg_read_header(cinfo, TRUE);
  return true;
}
inline bool jpeg_decode(jpeg_decompress_struct* cinfo, JpegErrors* errors, std::uint8_t* out,
                        std::size_t row_bytes) {
  if (setjmp(errors->jump)) return false;
  jpeg_start_decompress(cinfo);
  while (cinfo->output_scanline < cinfo->output_height) {
    JSAMPROW row = out + row_bytes * cinfo->output_scanline;
    jpeg_read_scanlines(cinfo, &row, 1);
  }
  jpeg_finish_decompress(cinfo);
  return true;
}

inline Image decode_jpeg(const std::uint8_t* data, std::size_t size, const std::string& what) {
  struct Decompressor {
    jpeg_decompress_struct cinfo{};
    JpegErrors errors{};
    bool created = false;
    ~Decompressor() {
      if (created) jpeg_destroy_decompress(&cinfo);
    }
  } d;
  d.cinfo.err = jpeg_std_error(&d.errors.mgr);
  d.errors.mgr.error_exit = jpeg_fail;
  d.errors.mgr.emit_message = jpeg_message;
  d.errors.progress.progress_monitor = jpeg_count_scans;
  d.created = true;  // jpeg_destroy_decompress is safe on a half-created struct
  auto fail = [&](const char* stage) {
    return std::runtime_error("read_image: " + what + ": " + stage + " (" + d.errors.message + ")");
  };
  if (!jpeg_begin(&d.cinfo, &d.errors, data, size)) throw fail("not a readable JPEG");
  check_image_size(d.cinfo.image_width, d.cinfo.image_height, what);
  int channels = 0;
  switch (d.cinfo.jpeg_color_space) {
    case JCS_GRAYSCALE:
      d.cinfo.out_color_space = JCS_GRAYSCALE, channels = 1;
      break;
    case JCS_YCbCr:
    case JCS_RGB:
      d.cinfo.out_color_space = JCS_RGB, channels = 3;
      break;
    default:
      throw std::runtime_error("read_image: " + what +
                               ": a CMYK or unknown-colour JPEG (only gray and RGB are read)");
  }
  Image img(static_cast<int>(d.cinfo.image_width), static_cast<int>(d.cinfo.image_height),
            channels);
  if (!jpeg_decode(&d.cinfo, &d.errors, img.pixels.data(),
                   static_cast<std::size_t>(img.width) * channels))
    throw fail("cannot decode the JPEG");
  if (static_cast<int>(d.cinfo.output_width) != img.width ||
      static_cast<int>(d.cinfo.output_components) != channels)
    throw std::runtime_error("read_image: " + what + ": the JPEG decoded to an unexpected shape");
  return img;
}

}  // namespace detail

/// Decodes PNG or JPEG (baseline and progressive) bytes; any other format is refused.
/// `channels` 0 keeps the file's channel count (1 to 4 for PNG, 1 or 3 for JPEG); 1 to 4
/// converts. `what` names the source in errors. Throws std::runtime_error naming the problem
/// for a corrupt, truncated, unsupported or too large (max_image_pixels) image.
inline Image decode_image(const std::uint8_t* data, std::size_t size, int channels = 0,
                          const std::string& what = "image") {
  if (channels < 0 || channels > 4)
    throw std::invalid_argument("decode_image: channels must be 0 to 4, got " +
                                std::to_string(channels));
  if (size == 0) throw std::runtime_error("read_image: " + what + ": empty file");
  if (detail::is_png(data, size))
    return detail::convert_channels(detail::decode_png(data, size, what), channels);
  if (detail::is_jpeg(data, size))
    return detail::convert_channels(detail::decode_jpeg(data, size, what), channels);
  throw std::runtime_error("read_image: " + what +
                           ": not a readable image (only PNG and JPEG files are read)");
}

}  // namespace lookaround
