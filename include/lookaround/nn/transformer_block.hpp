// TransformerBlock: timm's / MAE's pre-norm ViT block over token-major rows,
// x + attn(norm1(x)), then x + mlp(norm2(x)), mlp = fc1 (E -> r E), GELU, fc2 (r E -> E).
#pragma once

#include <stdexcept>
#include <string>

#include "lookaround/core/random.hpp"
#include "lookaround/nn/gelu.hpp"
#include "lookaround/nn/init.hpp"
#include "lookaround/nn/layer_norm.hpp"
#include "lookaround/nn/linear.hpp"
#include "lookaround/nn/multi_head_attention.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

/// A pre-norm transformer encoder block (Dosovitskiy et al. 2021, as timm's Block with
/// qkv_bias, no dropout, no drop-path, no layer scale). A row of x is one sequence of L tokens of
/// E features, token-major, so L = x.cols() / E may change between calls. Its attention is
/// PyTorch's nn.MultiheadAttention (multi_head_attention.hpp: parameters "<name>.attn.in_proj_
/// weight", ... where timm names them attn.qkv and attn.proj); the norms and the MLP are named
/// as timm's: "<name>.norm1", "<name>.norm2", "<name>.mlp.fc1", "<name>.mlp.fc2".
template <class S>
class TransformerBlock {
 public:
  using Scalar = S;
  /// What backward needs. attention() is the block's head-averaged attention map, row b the
  /// sequence's L x L map query-major (MultiHeadAttention::Cache::attention).
  struct Cache {
    typename LayerNorm<S>::Cache norm1, norm2;
    typename MultiHeadAttention<S>::Cache attn;
    typename Linear<S>::Cache fc1, fc2;
    typename Gelu<S>::Cache gelu;
    Tensor<S> n1, a, x1, n2, h1, h2, m;
    const Tensor<S>& attention() const { return attn.attention; }
  };

  TransformerBlock() = default;
  TransformerBlock(int embed_dim, int num_heads, int mlp_ratio = 4,
                   const std::string& name = "block")
      : embed_(embed_dim),
        name_(name),
        norm1_(embed_dim, name + ".norm1"),
        attn_(embed_dim, num_heads, name + ".attn"),
        norm2_(embed_dim, name + ".norm2"),
        fc1_(embed_dim, mlp_ratio * embed_dim, name + ".mlp.fc1"),
        gelu_(name + ".mlp.act"),
        fc2_(mlp_ratio * embed_dim, embed_dim, name + ".mlp.fc2") {
    if (mlp_ratio <= 0) throw std::invalid_argument(name + ": mlp_ratio must be positive");
  }

  int embed_dim() const { return embed_; }
  const std::string& name() const { return name_; }
  LayerNorm<S>& norm1() { return norm1_; }
  LayerNorm<S>& norm2() { return norm2_; }
  MultiHeadAttention<S>& attn() { return attn_; }
  Linear<S>& fc1() { return fc1_; }
  Linear<S>& fc2() { return fc2_; }

  /// The attention as PyTorch initialises it, the MLP's Linears by `init` (MAE's
  /// initialize_weights: Xavier-uniform weights, zero biases), the norms to 1 and 0.
  void reset_parameters(Init init, Rng& rng) {
    norm1_.reset_parameters();
    attn_.reset_parameters(rng);
    norm2_.reset_parameters();
    fc1_.reset_parameters(init, rng);
    fc2_.reset_parameters(init, rng);
  }

  /// Inference.
  void forward(const Tensor<S>& x, Tensor<S>& y) const {
    Cache scratch;
    forward(x, y, scratch);
  }
  /// Training: as above, keeping what backward needs and the attention map.
  void forward(const Tensor<S>& x, Tensor<S>& y, Cache& c) const {
    const Eigen::Index length = check(x), batch = x.rows(), tokens = batch * length;
    norm1_.forward(Eigen::Map<const Tensor<S>>(x.data(), tokens, embed_), c.n1, c.norm1);
    attn_.forward(Eigen::Map<const Tensor<S>>(c.n1.data(), batch, length * embed_), c.a, c.attn);
    c.x1 = x + c.a;
    norm2_.forward(Eigen::Map<const Tensor<S>>(c.x1.data(), tokens, embed_), c.n2, c.norm2);
    fc1_.forward(c.n2, c.h1, c.fc1);
    gelu_.forward(c.h1, c.h2, c.gelu);
    fc2_.forward(c.h2, c.m, c.fc2);
    y = c.x1 + Eigen::Map<const Tensor<S>>(c.m.data(), batch, length * embed_);
  }

  /// Accumulates every parameter's gradient (unless frozen) and writes dL/dx when dx is not
  /// null (the attention map has no gradient).
  void backward(const Tensor<S>& dy, Tensor<S>* dx, const Cache& c) {
    const Eigen::Index tokens = c.n1.rows(), batch = c.x1.rows();
    const Eigen::Index length = batch > 0 ? tokens / batch : 0;
    if (dy.rows() != batch || dy.cols() != length * embed_)
      throw std::invalid_argument(name_ + ": output gradient is " + std::to_string(dy.rows()) +
                                  "x" + std::to_string(dy.cols()) + ", expected " +
                                  std::to_string(batch) + "x" + std::to_string(length * embed_) +
                                  " (" + std::to_string(length) + " tokens of " +
                                  std::to_string(embed_) + ")");
    Tensor<S> g, h, dx1;
    fc2_.backward(Eigen::Map<const Tensor<S>>(dy.data(), tokens, embed_), &g, c.fc2);
    gelu_.backward(g, &h, c.gelu);
    fc1_.backward(h, &g, c.fc1);
    norm2_.backward(g, &h, c.norm2);
    dx1 = dy + Eigen::Map<const Tensor<S>>(h.data(), batch, length * embed_);
    attn_.backward(dx1, &g, c.attn);
    norm1_.backward(Eigen::Map<const Tensor<S>>(g.data(), tokens, embed_), dx ? &h : nullptr,
                    c.norm1);
    if (dx) *dx = dx1 + Eigen::Map<const Tensor<S>>(h.data(), batch, length * embed_);
  }

  ParameterList<S> parameters() {
    ParameterList<S> p = norm1_.parameters();
    append_parameters(p, attn_.parameters());
    append_parameters(p, norm2_.parameters());
    append_parameters(p, fc1_.parameters());
    append_parameters(p, fc2_.parameters());
    return p;
  }

 private:
  Eigen::Index check(const Tensor<S>& x) const {
    if (embed_ <= 0 || x.rows() == 0 || x.cols() == 0 || x.cols() % embed_ != 0)
      throw std::invalid_argument(name_ + ": input is " + std::to_string(x.rows()) + "x" +
                                  std::to_string(x.cols()) + ", expected rows of L tokens of " +
                                  std::to_string(embed_) + " features");
    return x.cols() / embed_;
  }

  int embed_ = 0;
  std::string name_;
  LayerNorm<S> norm1_;
  MultiHeadAttention<S> attn_;
  LayerNorm<S> norm2_;
  Linear<S> fc1_;
  Gelu<S> gelu_;
  Linear<S> fc2_;
};

}  // namespace lookaround::nn
