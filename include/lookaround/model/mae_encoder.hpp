// MaeEncoder: the masked completion model's encoder, a stack of pre-norm transformer blocks and a
// final LayerNorm over the tokens of every view seen so far (MAE's encoder without its masking).
#pragma once

#include <string>
#include <vector>

#include "lookaround/core/random.hpp"
#include "lookaround/nn/layer_norm.hpp"
#include "lookaround/nn/transformer_block.hpp"

namespace lookaround::model {

/// depth TransformerBlocks of embed_dim features, then a LayerNorm: "encoder.blocks.<i>.*",
/// "encoder.norm.*". A row of x is one sequence of tokens, token-major; the length may change.
template <class S>
class MaeEncoder {
 public:
  using Scalar = S;
  using Tensor = nn::Tensor<S>;
  struct Cache {
    std::vector<typename nn::TransformerBlock<S>::Cache> blocks;
    typename nn::LayerNorm<S>::Cache norm;
  };

  MaeEncoder() = default;
  MaeEncoder(int embed_dim, int depth, int heads, int mlp_ratio,
             const std::string& name = "encoder")
      : embed_(embed_dim), norm_(embed_dim, name + ".norm") {
    for (int i = 0; i < depth; ++i)
      blocks_.emplace_back(embed_dim, heads, mlp_ratio, name + ".blocks." + std::to_string(i));
  }

  int depth() const { return static_cast<int>(blocks_.size()); }

  void reset_parameters(nn::Init init, Rng& rng) {
    for (auto& b : blocks_) b.reset_parameters(init, rng);
    norm_.reset_parameters();
  }

  /// Inference.
  void forward(const Tensor& x, Tensor& z) const {
    Tensor a = x, b;
    for (const auto& block : blocks_) {
      block.forward(a, b);
      a.swap(b);
    }
    normalise(a, z, nullptr);
  }
  /// Training: as above, keeping what backward needs.
  void forward(const Tensor& x, Tensor& z, Cache& c) const {
    c.blocks.resize(blocks_.size());
    Tensor a = x, b;
    for (std::size_t i = 0; i < blocks_.size(); ++i) {
      blocks_[i].forward(a, b, c.blocks[i]);
      a.swap(b);
    }
    normalise(a, z, &c.norm);
  }
  /// Accumulates the parameters' gradients and writes dL/dx into dx.
  void backward(const Tensor& dz, Tensor& dx, const Cache& c) {
    const Eigen::Index batch = dz.rows(), tokens = dz.size() / embed_;
    Tensor g;
    norm_.backward(Eigen::Map<const Tensor>(dz.data(), tokens, embed_), &g, c.norm);
    dx = Eigen::Map<const Tensor>(g.data(), batch, dz.cols());
    for (std::size_t i = blocks_.size(); i-- > 0;) {
      blocks_[i].backward(dx, &g, c.blocks[i]);
      dx.swap(g);
    }
  }

  nn::ParameterList<S> parameters() {
    nn::ParameterList<S> p;
    for (auto& b : blocks_) nn::append_parameters(p, b.parameters());
    nn::append_parameters(p, norm_.parameters());
    return p;
  }

 private:
  void normalise(const Tensor& a, Tensor& z, typename nn::LayerNorm<S>::Cache* cache) const {
    const Eigen::Map<const Tensor> rows(a.data(), a.size() / embed_, embed_);
    Tensor out;
    if (cache)
      norm_.forward(rows, out, *cache);
    else
      norm_.forward(rows, out);
    z = Eigen::Map<const Tensor>(out.data(), a.rows(), a.cols());
  }

  int embed_ = 0;
  std::vector<nn::TransformerBlock<S>> blocks_;
  nn::LayerNorm<S> norm_;
};

}  // namespace lookaround::model
