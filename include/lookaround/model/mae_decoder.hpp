// MaeDecoder: the masked completion model's light decoder. The encoded tokens, projected and
// placed at their views' positions, and one learned mask token per patch of EVERY view of the
// viewgrid go through a few transformer blocks; each mask token's output becomes its patch's
// pixels, so the decoder reconstructs the whole viewgrid, seen views included.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/core/random.hpp"
#include "lookaround/geometry/geometry.hpp"
#include "lookaround/nn/layer_norm.hpp"
#include "lookaround/nn/linear.hpp"
#include "lookaround/nn/position_embedding.hpp"
#include "lookaround/nn/transformer_block.hpp"

namespace lookaround::model {

/// Parameters: "decoder.embed" Linear(E, Ed), "decoder.mask_token" (1, Ed),
/// "decoder.blocks.<i>.*", "decoder.norm" LayerNorm(Ed), "decoder.pred" Linear(Ed, C*p*p). The
/// decoder's sequence for one item is [its L encoded tokens, then the N*M*P mask tokens in
/// viewgrid order (view-major, patches row-major)], each plus the fixed sin-cos embedding of its
/// (view elevation, view azimuth, patch row, patch column) (nn::viewgrid_position_embedding).
/// A mask token's prediction lists its patch's pixels in (channel, row, column) order.
template <ViewgridGeometry G, class S>
class MaeDecoder {
 public:
  using Scalar = S;
  using Tensor = nn::Tensor<S>;
  struct Cache {
    typename nn::Linear<S>::Cache embed, pred;
    std::vector<typename nn::TransformerBlock<S>::Cache> blocks;
    typename nn::LayerNorm<S>::Cache norm;
    Eigen::Index memory = 0;  ///< L, the encoded tokens of the sequence
  };

  MaeDecoder() = default;
  MaeDecoder(int embed, int patch, int decoder_embed, int depth, int heads, int mlp_ratio)
      : patch_(patch),
        tokens_per_view_((G::height / patch) * (G::width / patch)),
        embed_dim_(decoder_embed),
        embed_(embed, decoder_embed, "decoder.embed"),
        mask_("decoder.mask_token", 1, decoder_embed),
        norm_(decoder_embed, "decoder.norm"),
        pred_(decoder_embed, G::channels * patch * patch, "decoder.pred"),
        position_(nn::viewgrid_position_embedding<S>(decoder_embed, G::elevations, G::azimuths,
                                                     G::height / patch, G::width / patch)) {
    for (int i = 0; i < depth; ++i)
      blocks_.emplace_back(decoder_embed, heads, mlp_ratio, "decoder.blocks." + std::to_string(i));
  }

  int queries() const { return G::views * tokens_per_view_; }  ///< N*M*P mask tokens

  /// MAE's initialize_weights: Linears by `init`, the mask token N(0, 0.02^2).
  void reset_parameters(nn::Init init, Rng& rng) {
    embed_.reset_parameters(init, rng);
    for (auto& b : blocks_) b.reset_parameters(init, rng);
    norm_.reset_parameters();
    pred_.reset_parameters(init, rng);
    for (Eigen::Index k = 0; k < mask_.value.size(); ++k)
      mask_.value.data()[k] = static_cast<S>(0.02 * normal01(rng));
  }

  /// z: (B, L*E) encoded tokens; views: (B, L/P) the agent-frame view index of each glimpse's
  /// tokens; prediction: (B, N*M*C*H*W). Fills c (always: the view scores need the last
  /// block's map) and, when scores is not null, the view scores (B, N*M): per view, the mean
  /// over its mask tokens (as queries) of the entropy of their rows of the last block's
  /// head-averaged attention map (AME's signal).
  void forward(const Tensor& z, const Tensor& views, Tensor& prediction, Cache& c,
               Tensor* scores = nullptr) const {
    const Eigen::Index B = z.rows(), E = embed_.in_features(), Ed = embed_dim_;
    const Eigen::Index L = z.cols() / E, P = tokens_per_view_, Q = queries(), n = L + Q;
    c.memory = L;
    Tensor ze;
    embed_.forward(Eigen::Map<const Tensor>(z.data(), B * L, E), ze, c.embed);
    Tensor seq(B, n * Ed), next;
    for (Eigen::Index b = 0; b < B; ++b) {
      S* row = seq.row(b).data();
      for (Eigen::Index j = 0; j < L; ++j) {
        const auto v = static_cast<Eigen::Index>(views(b, j / P));
        Eigen::Map<nn::Tensor<S>>(row + j * Ed, 1, Ed) =
            ze.row(b * L + j) + position_.row(v * P + j % P);
      }
      Eigen::Map<Tensor>(row + L * Ed, Q, Ed) = position_.rowwise() + mask_.value.row(0);
    }
    c.blocks.resize(blocks_.size());
    for (std::size_t i = 0; i < blocks_.size(); ++i) {
      blocks_[i].forward(seq, next, c.blocks[i]);
      seq.swap(next);
    }
    Tensor q(B * Q, Ed), normed, pixels;
    for (Eigen::Index b = 0; b < B; ++b)
      q.middleRows(b * Q, Q) = Eigen::Map<const Tensor>(seq.row(b).data() + L * Ed, Q, Ed);
    norm_.forward(q, normed, c.norm);
    pred_.forward(normed, pixels, c.pred);
    prediction.resize(B, G::grid_size);
    for (Eigen::Index b = 0; b < B; ++b)
      for (Eigen::Index t = 0; t < Q; ++t)
        scatter(pixels.row(b * Q + t).data(), t, prediction.row(b).data());
    if (scores) view_scores(c, B, *scores);
  }

  /// Accumulates the decoder's parameter gradients and writes dL/dz (B, L*E) into dz.
  void backward(const Tensor& d_prediction, Tensor& dz, const Cache& c) {
    const Eigen::Index Q = queries(), B = Q > 0 ? c.norm.xhat.rows() / Q : 0, L = c.memory;
    const Eigen::Index E = embed_.in_features(), Ed = embed_dim_, n = L + Q;
    if (d_prediction.rows() != B || d_prediction.cols() != G::grid_size)
      throw std::invalid_argument("MaeDecoder: prediction gradient is " +
                                  std::to_string(d_prediction.rows()) + "x" +
                                  std::to_string(d_prediction.cols()) + ", expected " +
                                  std::to_string(B) + "x" + std::to_string(G::grid_size));
    Tensor dpix(B * Q, pred_.out_features()), g, h;
    for (Eigen::Index b = 0; b < B; ++b)
      for (Eigen::Index t = 0; t < Q; ++t)
        gather(d_prediction.row(b).data(), t, dpix.row(b * Q + t).data());
    pred_.backward(dpix, &g, c.pred);
    norm_.backward(g, &h, c.norm);
    Tensor dseq = Tensor::Zero(B, n * Ed);
    for (Eigen::Index b = 0; b < B; ++b)
      Eigen::Map<Tensor>(dseq.row(b).data() + L * Ed, Q, Ed) = h.middleRows(b * Q, Q);
    for (std::size_t i = blocks_.size(); i-- > 0;) {
      blocks_[i].backward(dseq, &g, c.blocks[i]);
      dseq.swap(g);
    }
    Tensor dze(B * L, Ed);
    for (Eigen::Index b = 0; b < B; ++b) {
      const Eigen::Map<const Tensor> row(dseq.row(b).data(), n, Ed);
      if (!mask_.frozen) mask_.grad.row(0) += row.bottomRows(Q).colwise().sum();
      dze.middleRows(b * L, L) = row.topRows(L);
    }
    embed_.backward(dze, &g, c.embed);
    dz = Eigen::Map<const Tensor>(g.data(), B, L * E);
  }

  nn::ParameterList<S> parameters() {
    nn::ParameterList<S> p = embed_.parameters();
    p.push_back(&mask_);
    for (auto& b : blocks_) nn::append_parameters(p, b.parameters());
    nn::append_parameters(p, norm_.parameters());
    nn::append_parameters(p, pred_.parameters());
    return p;
  }

 private:
  // The entropies of the mask tokens' rows of the last block's map, averaged per view.
  void view_scores(const Cache& c, Eigen::Index B, Tensor& scores) const {
    const Eigen::Index L = c.memory, P = tokens_per_view_, n = L + queries();
    scores.setZero(B, G::views);
    if (c.blocks.empty()) return;
    const Tensor& map = c.blocks.back().attention();
    for (Eigen::Index b = 0; b < B; ++b)
      for (Eigen::Index v = 0; v < G::views; ++v) {
        double sum = 0;
        for (Eigen::Index k = 0; k < P; ++k) {
          const S* row = map.row(b).data() + (L + v * P + k) * n;
          double entropy = 0;
          for (Eigen::Index j = 0; j < n; ++j)
            if (row[j] > 0) entropy -= static_cast<double>(row[j]) * std::log(row[j]);
          sum += entropy;
        }
        scores(b, v) = static_cast<S>(sum / static_cast<double>(P));
      }
  }
  // Where mask token t's patch pixel k lands in a viewgrid row.
  Eigen::Index pixel(Eigen::Index t, int k) const {
    const Eigen::Index view = t / tokens_per_view_, patch = t % tokens_per_view_;
    const int cols = G::width / patch_, pp = patch_ * patch_;
    const int ch = k / pp, i = (k % pp) / patch_, j = k % patch_;
    const Eigen::Index r = (patch / cols) * patch_ + i, col = (patch % cols) * patch_ + j;
    return view * G::view_size + (ch * G::height + r) * G::width + col;
  }
  void scatter(const S* patch, Eigen::Index t, S* grid) const {
    for (int k = 0, n = pred_.out_features(); k < n; ++k) grid[pixel(t, k)] = patch[k];
  }
  void gather(const S* grid, Eigen::Index t, S* patch) const {
    for (int k = 0, n = pred_.out_features(); k < n; ++k) patch[k] = grid[pixel(t, k)];
  }

  int patch_ = 1, tokens_per_view_ = 1, embed_dim_ = 0;
  nn::Linear<S> embed_;
  nn::Parameter<S> mask_;
  std::vector<nn::TransformerBlock<S>> blocks_;
  nn::LayerNorm<S> norm_;
  nn::Linear<S> pred_;
  Tensor position_;  ///< (N*M*P, Ed), fixed
};

}  // namespace lookaround::model
