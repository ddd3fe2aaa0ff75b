// OpenCV adapter (LOOKAROUND_WITH_OPENCV, link lookaround::opencv): cv::Mat <-> Image
// (panoramas) and cv::Mat <-> one view of a viewgrid, both ways, converting BGR <-> RGB.
#pragma once

#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>

#include "lookaround/io/image.hpp"
#include "lookaround/viewgrid/viewgrid_batch.hpp"

namespace lookaround {

// OpenCV orders colour channels B, G, R (and A); lookaround's Images and views are R, G, B (and
// A). Every function here swaps red and blue for 3- and 4-channel data; gray is unchanged.

namespace detail {
inline void check_mat(const cv::Mat& m, const char* who) {
  if (m.empty()) throw std::invalid_argument(std::string(who) + ": the cv::Mat is empty");
  if (m.depth() != CV_8U)
    throw std::invalid_argument(std::string(who) +
                                ": expected an 8-bit cv::Mat (CV_8U), got depth " +
                                std::to_string(m.depth()));
  if (m.dims != 2 || m.channels() < 1 || m.channels() > 4)
    throw std::invalid_argument(std::string(who) +
                                ": expected a 2-D cv::Mat of 1 to 4 channels, got " +
                                std::to_string(m.channels()) + " channels");
}
// Channel c of an RGB(A) pixel lives at OpenCV channel swap_rb(c) of a BGR(A) one.
inline int swap_rb(int c, int channels) {
  return channels >= 3 && c < 3 ? 2 - c : c;
}
}  // namespace detail

/// An Image (RGB/RGBA/gray) as a new cv::Mat (BGR/BGRA/gray, CV_8UC(channels)).
inline cv::Mat image_to_mat(const Image& img) {
  img.validate("image_to_mat");
  cv::Mat m(img.height, img.width, CV_8UC(img.channels));
  for (int y = 0; y < img.height; ++y) {
    std::uint8_t* row = m.ptr<std::uint8_t>(y);
    for (int x = 0; x < img.width; ++x)
      for (int c = 0; c < img.channels; ++c)
        row[x * img.channels + detail::swap_rb(c, img.channels)] = img.at(x, y, c);
  }
  return m;
}

/// A cv::Mat (CV_8UC1/3/4, BGR order, any stride or ROI) as an Image (gray/RGB/RGBA).
inline Image mat_to_image(const cv::Mat& m) {
  detail::check_mat(m, "mat_to_image");
  const int ch = m.channels();
  Image img(m.cols, m.rows, ch);
  for (int y = 0; y < m.rows; ++y) {
    const std::uint8_t* row = m.ptr<std::uint8_t>(y);
    for (int x = 0; x < m.cols; ++x)
      for (int c = 0; c < ch; ++c) img.at(x, y, c) = row[x * ch + detail::swap_rb(c, ch)];
  }
  return img;
}

/// An equirectangular panorama from a cv::Mat as an RGB Image (what EquirectangularProjector of
/// a 3-channel geometry expects): gray is replicated, alpha dropped.
inline Image mat_to_panorama(const cv::Mat& m) {
  const Image img = mat_to_image(m);
  if (img.channels == 3) return img;
  Image rgb(img.width, img.height, 3);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      for (int c = 0; c < 3; ++c) rgb.at(x, y, c) = img.at(x, y, img.channels >= 3 ? c : 0);
  return rgb;
}

/// A panorama (Image) as a BGR cv::Mat.
inline cv::Mat panorama_to_mat(const Image& panorama) {
  return image_to_mat(panorama);
}

/// View (elevation, azimuth) of item `item` as a new H x W cv::Mat of C channels (BGR for C = 3).
template <ViewgridGeometry G>
cv::Mat view_to_mat(const ViewgridBatch<G, std::uint8_t>& batch, std::size_t item, int elevation,
                    int azimuth) {
  static_assert(G::channels >= 1 && G::channels <= 4,
                "view_to_mat: cv::Mat views hold 1 to 4 channels");
  const auto v = batch.view(item, elevation, azimuth);
  cv::Mat m(G::height, G::width, CV_8UC(G::channels));
  for (int y = 0; y < G::height; ++y) {
    std::uint8_t* row = m.ptr<std::uint8_t>(y);
    for (int x = 0; x < G::width; ++x)
      for (int c = 0; c < G::channels; ++c)
        row[x * G::channels + detail::swap_rb(c, G::channels)] =
            v((c * G::height + y) * G::width + x);
  }
  return m;
}

/// Writes an H x W cv::Mat of C channels (BGR for C = 3) into view (elevation, azimuth) of item
/// `item`. Throws std::invalid_argument naming the expected and found size, channels or depth.
template <ViewgridGeometry G>
void mat_to_view(const cv::Mat& m, ViewgridBatch<G, std::uint8_t>& batch, std::size_t item,
                 int elevation, int azimuth) {
  detail::check_mat(m, "mat_to_view");
  if (m.rows != G::height || m.cols != G::width || m.channels() != G::channels)
    throw std::invalid_argument(
        "mat_to_view: expected a " + std::to_string(G::height) + " x " + std::to_string(G::width) +
        " cv::Mat of " + std::to_string(G::channels) + " channels, got " + std::to_string(m.rows) +
        " x " + std::to_string(m.cols) + " of " + std::to_string(m.channels()));
  if (elevation < 0 || elevation >= G::elevations || azimuth < 0 || azimuth >= G::azimuths)
    throw std::out_of_range("mat_to_view: no view (" + std::to_string(elevation) + ", " +
                            std::to_string(azimuth) + ")");
  auto v = batch.view(item, elevation, azimuth);
  for (int y = 0; y < G::height; ++y) {
    const std::uint8_t* row = m.ptr<std::uint8_t>(y);
    for (int x = 0; x < G::width; ++x)
      for (int c = 0; c < G::channels; ++c)
        v((c * G::height + y) * G::width + x) =
            row[x * G::channels + detail::swap_rb(c, G::channels)];
  }
}

}  // namespace lookaround
