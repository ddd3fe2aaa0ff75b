// MultiHeadAttention: PyTorch's nn.MultiheadAttention(embed_dim, num_heads, batch_first=True) as
// self-attention (query = key = value = x), with the attention map averaged over heads.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include "lookaround/core/random.hpp"
#include "lookaround/nn/init.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

/// Multi-head scaled dot-product self-attention. A row of x is one sequence of L tokens of
/// embed_dim features, flattened token-major (PyTorch's contiguous (B, L, E) with batch_first),
/// so L = x.cols() / embed_dim may change from call to call. Per head h of d = E / H features:
/// [Q K V] = X in_proj_weight^T + in_proj_bias, P_h = softmax(Q_h K_h^T / sqrt(d)) by rows,
/// C_h = P_h V_h, y = [C_1 .. C_H] out_proj.weight^T + out_proj.bias. No masks, no dropout.
/// Parameters are named as in PyTorch's state_dict (in_proj_weight, out_proj.weight, ...).
template <class S>
class MultiHeadAttention {
 public:
  using Scalar = S;
  /// What backward needs, plus the attention map (need_weights = True,
  /// average_attn_weights = True): `attention` row b is sequence b's L x L map averaged over
  /// heads, query-major (attention(b, i * L + j) = how much token i attends to token j).
  struct Cache {
    Tensor<S> x;          ///< (B*L) x E, the input tokens
    Tensor<S> qkv;        ///< (B*L) x 3E
    Tensor<S> probs;      ///< (B*H*L) x L, softmax rows, sequence-major then head-major
    Tensor<S> context;    ///< (B*L) x E, the heads' outputs before out_proj
    Tensor<S> attention;  ///< B x (L*L), probs averaged over heads
    Eigen::Index length = 0;
  };

  MultiHeadAttention() = default;
  MultiHeadAttention(int embed_dim, int num_heads, const std::string& name = "attn")
      : embed_(embed_dim),
        heads_(num_heads),
        name_(name),
        in_weight_(name + ".in_proj_weight", 3 * embed_dim, embed_dim),
        in_bias_(name + ".in_proj_bias", 1, 3 * embed_dim),
        out_weight_(name + ".out_proj.weight", embed_dim, embed_dim),
        out_bias_(name + ".out_proj.bias", 1, embed_dim) {
    if (embed_dim <= 0 || num_heads <= 0 || embed_dim % num_heads != 0)
      throw std::invalid_argument(name + ": embed_dim " + std::to_string(embed_dim) +
                                  " must be a positive multiple of num_heads " +
                                  std::to_string(num_heads));
  }

  int embed_dim() const { return embed_; }
  int num_heads() const { return heads_; }
  int head_dim() const { return embed_ / heads_; }
  const std::string& name() const { return name_; }
  Parameter<S>& in_proj_weight() { return in_weight_; }
  Parameter<S>& in_proj_bias() { return in_bias_; }
  Parameter<S>& out_proj_weight() { return out_weight_; }
  Parameter<S>& out_proj_bias() { return out_bias_; }

  /// PyTorch's _reset_parameters: in_proj_weight Xavier-uniform over its 3E x E, biases zero,
  /// out_proj.weight nn.Linear's default U(-1/sqrt(E), 1/sqrt(E)).
  void reset_parameters(Rng& rng) {
    initialise(in_weight_, &in_bias_, embed_, 3.0 * embed_, Init::xavier, rng);
    initialise<S>(out_weight_, nullptr, embed_, embed_, Init::pytorch, rng);
    out_bias_.value.setZero();
  }
  void reset_parameters(Init, Rng& rng) { reset_parameters(rng); }

  /// Inference.
  void forward(const Tensor<S>& x, Tensor<S>& y) const {
    Cache scratch;
    forward(x, y, scratch);
  }
  /// Training: as above, keeping what backward needs and the head-averaged attention map.
  void forward(const Tensor<S>& x, Tensor<S>& y, Cache& c) const {
    const Eigen::Index length = check(x);
    const Eigen::Index batch = x.rows(), tokens = batch * length, E = embed_, d = head_dim();
    c.length = length;
    c.x = Eigen::Map<const Tensor<S>>(x.data(), tokens, E);
    c.qkv.noalias() = c.x * in_weight_.value.transpose();
    c.qkv.rowwise() += in_bias_.value.row(0);
    c.probs.resize(batch * heads_ * length, length);
    c.context.resize(tokens, E);
    c.attention.setZero(batch, length * length);
    const S scale = static_cast<S>(1.0 / std::sqrt(static_cast<double>(d)));
    for (Eigen::Index b = 0; b < batch; ++b) {
      Eigen::Map<Tensor<S>> avg(c.attention.row(b).data(), length, length);
      for (Eigen::Index h = 0; h < heads_; ++h) {
        const auto q = c.qkv.block(b * length, h * d, length, d);
        const auto k = c.qkv.block(b * length, E + h * d, length, d);
        const auto v = c.qkv.block(b * length, 2 * E + h * d, length, d);
        auto p = c.probs.block((b * heads_ + h) * length, 0, length, length);
        p.noalias() = (q * scale) * k.transpose();  // PyTorch scales q before the product
        for (Eigen::Index i = 0; i < length; ++i) {
          auto row = p.row(i);
          row.array() = (row.array() - row.maxCoeff()).exp();
          row /= row.sum();
        }
        c.context.block(b * length, h * d, length, d).noalias() = p * v;
        avg += p;
      }
    }
    c.attention /= static_cast<S>(heads_);
    Tensor<S> out;
    out.noalias() = c.context * out_weight_.value.transpose();
    out.rowwise() += out_bias_.value.row(0);
    y = Eigen::Map<const Tensor<S>>(out.data(), batch, length * E);
  }

  /// Accumulates the four parameters' gradients (unless frozen) and writes dL/dx when dx is not
  /// null. The attention map is an output without a gradient (as a detached need_weights map).
  void backward(const Tensor<S>& dy, Tensor<S>* dx, const Cache& c) {
    const Eigen::Index length = c.length, E = embed_, d = head_dim();
    const Eigen::Index tokens = c.x.rows(), batch = length > 0 ? tokens / length : 0;
    if (dy.rows() != batch || dy.cols() != length * E)
      throw std::invalid_argument(name_ + ": output gradient is " + std::to_string(dy.rows()) +
                                  "x" + std::to_string(dy.cols()) + ", expected " +
                                  std::to_string(batch) + "x" + std::to_string(length * E) + " (" +
                                  std::to_string(length) + " tokens of " + std::to_string(E) + ")");
    const Eigen::Map<const Tensor<S>> g(dy.data(), tokens, E);
    if (!out_weight_.frozen) out_weight_.grad.noalias() += g.transpose() * c.context;
    if (!out_bias_.frozen) out_bias_.grad.row(0) += g.colwise().sum();
    Tensor<S> dcontext;
    dcontext.noalias() = g * out_weight_.value;
    Tensor<S> dqkv(tokens, 3 * E), dp(length, length);
    const S scale = static_cast<S>(1.0 / std::sqrt(static_cast<double>(d)));
    for (Eigen::Index b = 0; b < batch; ++b)
      for (Eigen::Index h = 0; h < heads_; ++h) {
        const auto q = c.qkv.block(b * length, h * d, length, d);
        const auto k = c.qkv.block(b * length, E + h * d, length, d);
        const auto v = c.qkv.block(b * length, 2 * E + h * d, length, d);
        const auto p = c.probs.block((b * heads_ + h) * length, 0, length, length);
        const auto dc = dcontext.block(b * length, h * d, length, d);
        dqkv.block(b * length, 2 * E + h * d, length, d).noalias() = p.transpose() * dc;
        dp.noalias() = dc * v.transpose();
        // Softmax backward: dS = P .* (dP - rowsum(dP .* P)), then the 1/sqrt(d) scale.
        const auto rowdot = (dp.array() * p.array()).rowwise().sum().eval();
        dp = (p.array() * (dp.array().colwise() - rowdot)).matrix() * scale;
        dqkv.block(b * length, h * d, length, d).noalias() = dp * k;
        dqkv.block(b * length, E + h * d, length, d).noalias() = dp.transpose() * q;
      }
    if (!in_weight_.frozen) in_weight_.grad.noalias() += dqkv.transpose() * c.x;
    if (!in_bias_.frozen) in_bias_.grad.row(0) += dqkv.colwise().sum();
    if (dx) {
      Tensor<S> din;
      din.noalias() = dqkv * in_weight_.value;
      *dx = Eigen::Map<const Tensor<S>>(din.data(), batch, length * E);
    }
  }

  ParameterList<S> parameters() { return {&in_weight_, &in_bias_, &out_weight_, &out_bias_}; }

 private:
  /// The sequence length of x, or an error naming the layer.
  Eigen::Index check(const Tensor<S>& x) const {
    if (embed_ <= 0 || x.rows() == 0 || x.cols() == 0 || x.cols() % embed_ != 0)
      throw std::invalid_argument(
          name_ + ": input is " + std::to_string(x.rows()) + "x" + std::to_string(x.cols()) +
          ", expected rows of L tokens of embed_dim " + std::to_string(embed_) +
          " features (a multiple of " + std::to_string(embed_) + " columns)");
    return x.cols() / embed_;
  }
  int embed_ = 0, heads_ = 1;
  std::string name_;
  Parameter<S> in_weight_, in_bias_, out_weight_, out_bias_;
};

}  // namespace lookaround::nn
