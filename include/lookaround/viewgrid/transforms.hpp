// Viewgrid transforms: uint8 -> scalar preprocessing with a per-channel mean, the per-channel
// mean itself, and the azimuth roll (the paper's Delta_0) that puts ground truth in the agent's
// frame.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/viewgrid/viewgrid_batch.hpp"

namespace lookaround {

/// Per-channel mean of all pixels of a uint8 batch, in [0, 255].
template <ViewgridGeometry G>
std::array<double, G::channels> channel_mean(const ViewgridBatch<G, std::uint8_t>& batch) {
  std::array<double, G::channels> mean{};
  if (batch.empty()) return mean;
  std::array<std::uint64_t, G::channels> sum{};
  const std::uint8_t* p = batch.data();
  for (std::size_t i = 0; i < batch.size() * G::views; ++i)
    for (int c = 0; c < G::channels; ++c)
      for (int k = 0; k < G::pixels; ++k) sum[static_cast<std::size_t>(c)] += *p++;
  const double n = static_cast<double>(batch.size()) * G::views * G::pixels;
  for (int c = 0; c < G::channels; ++c)
    mean[static_cast<std::size_t>(c)] = static_cast<double>(sum[static_cast<std::size_t>(c)]) / n;
  return mean;
}

namespace detail {
// (v - mean_c) / 255 for every uint8 v, per channel: the scaling in a table, so that the
// conversion is a lookup with the formula's values bit for bit.
template <class Scalar, ViewgridGeometry G>
std::array<std::array<Scalar, 256>, G::channels> preprocess_table(
    const std::array<double, G::channels>& mean) {
  std::array<std::array<Scalar, 256>, G::channels> table;
  for (int c = 0; c < G::channels; ++c)
    for (int v = 0; v < 256; ++v)
      table[static_cast<std::size_t>(c)][static_cast<std::size_t>(v)] =
          static_cast<Scalar>((static_cast<double>(v) - mean[static_cast<std::size_t>(c)]) / 255.0);
  return table;
}
// One viewgrid's N*M*C*H*W values through the table.
template <class Scalar, ViewgridGeometry G>
void preprocess_grid(const std::array<std::array<Scalar, 256>, G::channels>& table,
                     const std::uint8_t* src, Scalar* dst) {
  for (int i = 0; i < G::views; ++i)
    for (int c = 0; c < G::channels; ++c) {
      const auto& t = table[static_cast<std::size_t>(c)];
      for (int k = 0; k < G::pixels; ++k) *dst++ = t[*src++];
    }
}
}  // namespace detail

/// (x - mean_c) / 255, the published input scaling: roughly [-1, 1].
template <class Scalar, ViewgridGeometry G>
ViewgridBatch<G, Scalar> preprocess(const ViewgridBatch<G, std::uint8_t>& batch,
                                    const std::array<double, G::channels>& mean) {
  ViewgridBatch<G, Scalar> out(batch.size());
  const auto table = detail::preprocess_table<Scalar, G>(mean);
  for (std::size_t i = 0; i < batch.size(); ++i)
    detail::preprocess_grid<Scalar, G>(table, batch.data() + i * G::grid_size,
                                       out.data() + i * G::grid_size);
  return out;
}

/// The same for the viewgrids of `batch` at `items`, written into `out` (resized to
/// items.size()), so that a caller going through a split batch by batch reuses one buffer:
/// a fresh 25 MB buffer per batch of 64 sun360 viewgrids cost the evaluator a fifth of its
/// time in page faults.
template <class Scalar, ViewgridGeometry G>
void preprocess_into(const ViewgridBatch<G, std::uint8_t>& batch,
                     const std::vector<std::size_t>& items,
                     const std::array<double, G::channels>& mean, ViewgridBatch<G, Scalar>& out) {
  for (std::size_t item : items)
    if (item >= batch.size())
      throw std::out_of_range("preprocess_into: item " + std::to_string(item) + " of " +
                              std::to_string(batch.size()));
  const auto table = detail::preprocess_table<Scalar, G>(mean);
  out.resize(items.size());
  for (std::size_t k = 0; k < items.size(); ++k)
    detail::preprocess_grid<Scalar, G>(table, batch.data() + items[k] * G::grid_size,
                                       out.data() + k * G::grid_size);
}

/// The inverse of preprocess, clamped and rounded to uint8 (for pictures).
template <ViewgridGeometry G, class Scalar>
ViewgridBatch<G, std::uint8_t> deprocess(const ViewgridBatch<G, Scalar>& batch,
                                         const std::array<double, G::channels>& mean) {
  ViewgridBatch<G, std::uint8_t> out(batch.size());
  const Scalar* src = batch.data();
  std::uint8_t* dst = out.data();
  for (std::size_t i = 0; i < batch.size() * G::views; ++i)
    for (int c = 0; c < G::channels; ++c)
      for (int k = 0; k < G::pixels; ++k) {
        double v = static_cast<double>(*src++) * 255.0 + mean[static_cast<std::size_t>(c)];
        v = v < 0 ? 0 : (v > 255 ? 255 : v);
        *dst++ = static_cast<std::uint8_t>(v + 0.5);
      }
  return out;
}

/// Rolls one viewgrid cyclically in both directions: out[e][a] = in[(e + de) mod N][(a + da) mod
/// M], the published np.roll(np.roll(v, -da, axis=1), -de, axis=0). `in` and `out` must not alias.
template <ViewgridGeometry G, class Scalar>
void roll_viewgrid(const Scalar* in, int de, int da, Scalar* out) {
  if (in == out) throw std::invalid_argument("roll_viewgrid: input and output alias");
  const int se = ((de % G::elevations) + G::elevations) % G::elevations;
  const int sa = ((da % G::azimuths) + G::azimuths) % G::azimuths;
  for (int e = 0; e < G::elevations; ++e)
    for (int a = 0; a < G::azimuths; ++a) {
      const Scalar* src =
          in + G::view_index((e + se) % G::elevations, (a + sa) % G::azimuths) * G::view_size;
      Scalar* dst = out + G::view_index(e, a) * G::view_size;
      for (int k = 0; k < G::view_size; ++k) dst[k] = src[k];
    }
}

/// Rolls one viewgrid by the start azimuth: out[e][a] = in[e][(a + start_azimuth) mod M], so that
/// azimuth 0 of `out` is the first glimpse's azimuth. `in` and `out` must not alias.
template <ViewgridGeometry G, class Scalar>
void roll_azimuth(const Scalar* in, int start_azimuth, Scalar* out) {
  if (in == out) throw std::invalid_argument("roll_azimuth: input and output alias");
  roll_viewgrid<G>(in, 0, start_azimuth, out);
}

/// Azimuth index in the agent's frame of an absolute azimuth, given the start azimuth.
template <ViewgridGeometry G>
constexpr int agent_azimuth(int absolute_azimuth, int start_azimuth) {
  return ((absolute_azimuth - start_azimuth) % G::azimuths + G::azimuths) % G::azimuths;
}
/// Elevation index in the agent's frame while the elevation is unknown (the published
/// knownElev False): cyclic, relative to the start elevation, as the target is rolled.
template <ViewgridGeometry G>
constexpr int agent_elevation(int absolute_elevation, int start_elevation) {
  return ((absolute_elevation - start_elevation) % G::elevations + G::elevations) % G::elevations;
}

}  // namespace lookaround
