// Fixed sin-cos position embeddings (no parameters): MAE's get_2d_sincos_pos_embed over a grid of
// patches (He et al., "Masked Autoencoders Are Scalable Vision Learners", CVPR 2022), and its
// extension to a viewgrid's tokens over (view elevation, view azimuth, patch row, patch column).
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

/// One coordinate's embedding into `dim` values (dim even), MAE's
/// get_1d_sincos_pos_embed_from_grid: with w_i = 1 / 10000^(2i / dim) for i < dim / 2,
/// out[i] = sin(pos w_i) and out[dim / 2 + i] = cos(pos w_i) (all sines, then all cosines).
/// Computed in double, as MAE's numpy code, then rounded to S.
template <class S>
void sincos_embed_1d(double pos, int dim, S* out) {
  const int half = dim / 2;
  for (int i = 0; i < half; ++i) {
    const double omega = 1.0 / std::pow(10000.0, static_cast<double>(i) / half);
    out[i] = static_cast<S>(std::sin(pos * omega));
    out[half + i] = static_cast<S>(std::cos(pos * omega));
  }
}

/// The embedding of positions with k coordinates each (`coords`, one position per row): each
/// coordinate takes dim / k consecutive values, in the order of the columns, each its own
/// sincos_embed_1d. dim must be a positive multiple of 2k. Returns positions x dim.
template <class S>
Tensor<S> sincos_position_embedding(int dim, const Tensor<double>& coords) {
  const Eigen::Index k = coords.cols();
  const std::string who = "sincos_position_embedding: ";
  if (k <= 0) throw std::invalid_argument(who + "positions have no coordinates");
  if (dim <= 0 || dim % (2 * k) != 0)
    throw std::invalid_argument(who + "dimension " + std::to_string(dim) +
                                " is not a positive multiple of 2 x " + std::to_string(k) +
                                " coordinates");
  if (!coords.allFinite()) throw std::invalid_argument(who + "a coordinate is not finite");
  const int part = dim / static_cast<int>(k);
  Tensor<S> out(coords.rows(), dim);
  for (Eigen::Index p = 0; p < coords.rows(); ++p)
    for (Eigen::Index c = 0; c < k; ++c)
      sincos_embed_1d(coords(p, c), part, out.row(p).data() + c * part);
  return out;
}

/// MAE's get_2d_sincos_pos_embed (without a class token) over a rows x cols grid of patches:
/// (rows * cols) x dim, token r * cols + c for patch row r, column c (row-major, as a ViT
/// flattens patches). As in MAE, whose np.meshgrid(grid_w, grid_h) puts the column coordinate
/// first: values [0, dim/2) encode the COLUMN c and [dim/2, dim) the ROW r (MAE's code names
/// these halves emb_h and emb_w). dim must be a positive multiple of 4.
template <class S>
Tensor<S> sincos_position_embedding_2d(int dim, int rows, int cols) {
  if (rows <= 0 || cols <= 0)
    throw std::invalid_argument("sincos_position_embedding_2d: grid " + std::to_string(rows) + "x" +
                                std::to_string(cols) + " is empty");
  Tensor<double> coords(static_cast<Eigen::Index>(rows) * cols, 2);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) coords.row(r * cols + c) << c, r;
  return sincos_position_embedding<S>(dim, coords);
}

/// The four-coordinate variant for a viewgrid's tokens: `elevations` x `azimuths` views, each
/// cut into patch_rows x patch_cols patches. Token ((e * azimuths + a) * patch_rows + r) *
/// patch_cols + c (view-major, then patches row-major) gets values [0, dim/4) for the view
/// elevation e, [dim/4, dim/2) for the view azimuth a, [dim/2, 3dim/4) for the patch row r and
/// [3dim/4, dim) for the patch column c, each MAE's 1-D sin-cos embedding of its integer index.
/// dim must be a positive multiple of 8. (Azimuth wraps around on a viewgrid; the embedding does
/// not, as MAE's does not for its patches; the encoder learns the wrap if it needs it.)
template <class S>
Tensor<S> viewgrid_position_embedding(int dim, int elevations, int azimuths, int patch_rows,
                                      int patch_cols) {
  if (elevations <= 0 || azimuths <= 0 || patch_rows <= 0 || patch_cols <= 0)
    throw std::invalid_argument("viewgrid_position_embedding: " + std::to_string(elevations) + "x" +
                                std::to_string(azimuths) + " views of " +
                                std::to_string(patch_rows) + "x" + std::to_string(patch_cols) +
                                " patches is empty");
  Tensor<double> coords(static_cast<Eigen::Index>(elevations) * azimuths * patch_rows * patch_cols,
                        4);
  Eigen::Index t = 0;
  for (int e = 0; e < elevations; ++e)
    for (int a = 0; a < azimuths; ++a)
      for (int r = 0; r < patch_rows; ++r)
        for (int c = 0; c < patch_cols; ++c) coords.row(t++) << e, a, r, c;
  return sincos_position_embedding<S>(dim, coords);
}

}  // namespace lookaround::nn
