// LSTM: PyTorch's one-layer nn.LSTM (gate order i, f, g, o; input and hidden biases), run one
// time step at a time; backpropagation through time is the caller looping backward over steps.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include "lookaround/core/random.hpp"
#include "lookaround/nn/init.hpp"
#include "lookaround/nn/kernels/row_product.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

/// A one-layer LSTM run one step at a time, as PyTorch's nn.LSTM.
template <class S>
class LSTM {
 public:
  using Scalar = S;
  /// Hidden and cell state, each batch x hidden.
  struct State {
    Tensor<S> h, c;
  };
  /// What backward_step needs from one forward_step.
  struct StepCache {
    Tensor<S> x, h_prev, c_prev;
    Tensor<S> gates;   ///< activated gates [i f g o], batch x 4H
    Tensor<S> tanh_c;  ///< tanh of the new cell state, batch x H
  };

  LSTM() = default;
  LSTM(int input_size, int hidden_size, const std::string& name = "lstm")
      : in_(input_size),
        hidden_(hidden_size),
        name_(name),
        weight_ih_(name + ".weight_ih_l0", 4 * hidden_size, input_size),
        weight_hh_(name + ".weight_hh_l0", 4 * hidden_size, hidden_size),
        bias_ih_(name + ".bias_ih_l0", 1, 4 * hidden_size),
        bias_hh_(name + ".bias_hh_l0", 1, 4 * hidden_size) {
    if (input_size <= 0 || hidden_size <= 0)
      throw std::invalid_argument(name + ": input and hidden sizes must be positive");
  }

  int input_size() const { return in_; }
  int hidden_size() const { return hidden_; }
  const std::string& name() const { return name_; }
  Parameter<S>& weight_ih() { return weight_ih_; }
  Parameter<S>& weight_hh() { return weight_hh_; }
  Parameter<S>& bias_ih() { return bias_ih_; }
  Parameter<S>& bias_hh() { return bias_hh_; }

  /// Init::pytorch: every tensor U(-1/sqrt(H), 1/sqrt(H)), as nn.LSTM. Init::xavier: each weight
  /// matrix Xavier-uniform over its PyTorch fans (fan_in = columns, fan_out = 4H, as the
  /// published code's xavier_normal_ sees them), biases zero — see Init.
  void reset_parameters(Init init, Rng& rng) {
    if (init == Init::xavier) {
      initialise(weight_ih_, &bias_ih_, in_, 4.0 * hidden_, init, rng);
      initialise(weight_hh_, &bias_hh_, hidden_, 4.0 * hidden_, init, rng);
    } else {
      const double bound = 1.0 / std::sqrt(static_cast<double>(hidden_));
      for (Parameter<S>* p : parameters()) fill_uniform(p->value, bound, rng);
    }
  }

  /// Re-draws what training on single steps cannot reach — the recurrent weights and the forget
  /// gate's input weights, as reset_parameters(init) draws them — and sets the forget gate's
  /// bias to `forget_bias` (in bias_ih; bias_hh's forget part becomes 0). From a zero state one
  /// step gives them no gradient, so one-glimpse training leaves them as initialised (under
  /// weight decay, at zero): every unit would then keep half its cell per step. A positive
  /// forget bias (1 is the usual choice, Gers et al. 2000) makes the cell keep what it saw.
  void reset_memory(Init init, double forget_bias, Rng& rng) {
    if (!std::isfinite(forget_bias))
      throw std::invalid_argument(name_ + ": the forget-gate bias must be finite");
    const Eigen::Index H = hidden_;
    const double hh = init == Init::xavier ? std::sqrt(6.0 / (5.0 * hidden_))
                                           : 1.0 / std::sqrt(static_cast<double>(hidden_));
    const double ih = init == Init::xavier ? std::sqrt(6.0 / (in_ + 4.0 * hidden_))
                                           : 1.0 / std::sqrt(static_cast<double>(hidden_));
    fill_uniform(weight_hh_.value, hh, rng);
    Tensor<S> forget_rows(H, in_);
    fill_uniform(forget_rows, ih, rng);
    weight_ih_.value.middleRows(H, H) = forget_rows;
    bias_ih_.value.middleCols(H, H).setConstant(static_cast<S>(forget_bias));
    bias_hh_.value.middleCols(H, H).setZero();
  }

  /// The zero state PyTorch starts from when no state is given.
  State zero_state(Eigen::Index batch) const {
    return {Tensor<S>::Zero(batch, hidden_), Tensor<S>::Zero(batch, hidden_)};
  }

  /// Inference: one step from `prev` to `next` (next may be prev itself).
  void forward_step(const Tensor<S>& x, const State& prev, State& next) const {
    static thread_local StepCache scratch;
    forward_step(x, prev, next, scratch);
  }
  /// Training: one step, keeping what backward_step needs (next may be prev itself).
  void forward_step(const Tensor<S>& x, const State& prev, State& next, StepCache& cache) const {
    check(x, prev);
    const Eigen::Index H = hidden_;
    cache.x = x;
    cache.h_prev = prev.h;
    cache.c_prev = prev.c;
    Tensor<S>& g = cache.gates;
    kernels::times_transposed(cache.x, weight_ih_.value, g);
    kernels::times_transposed(cache.h_prev, weight_hh_.value, g, true);
    g.rowwise() += bias_ih_.value.row(0) + bias_hh_.value.row(0);
    // Scalar std::exp/std::tanh: GCC 12 rejects Eigen's AVX-512 exp/tanh packets with a false
    // -Wuninitialized at -O3, and the scalar functions give the same bits on every ISA.
    const auto sigmoid = [](S a) { return S(1) / (S(1) + std::exp(-a)); };
    const auto tanh = [](S a) { return std::tanh(a); };
    g.leftCols(2 * H) = g.leftCols(2 * H).unaryExpr(sigmoid);
    g.middleCols(2 * H, H) = g.middleCols(2 * H, H).unaryExpr(tanh);
    g.rightCols(H) = g.rightCols(H).unaryExpr(sigmoid);
    next.c = (g.middleCols(H, H).array() * cache.c_prev.array() +
              g.leftCols(H).array() * g.middleCols(2 * H, H).array())
                 .matrix();
    cache.tanh_c = next.c.unaryExpr(tanh);
    next.h = (g.rightCols(H).array() * cache.tanh_c.array()).matrix();
  }

  /// One step of backpropagation through time. `dh` and `dc` are the loss's gradients with
  /// respect to this step's new h and c (the step's own loss term plus what the later step
  /// passed down; an empty tensor means zero). Accumulates the parameter gradients (unless
  /// frozen), writes dL/dx when dx is not null, and dL/dh_prev, dL/dc_prev for the step before.
  /// The outputs may alias the inputs (dh_prev may be dh, dc_prev may be dc).
  void backward_step(const Tensor<S>& dh, const Tensor<S>& dc, const StepCache& cache,
                     Tensor<S>* dx, Tensor<S>& dh_prev, Tensor<S>& dc_prev) {
    const Eigen::Index B = cache.x.rows(), H = hidden_;
    check_grad(dh, B, "dh");
    check_grad(dc, B, "dc");
    if (cache.gates.rows() != B || cache.gates.cols() != 4 * H)
      throw std::invalid_argument(name_ + ": step cache was not filled by forward_step");
    static thread_local Tensor<S> dgates, dc_total;
    const auto& g = cache.gates;
    const auto i = g.leftCols(H).array(), f = g.middleCols(H, H).array(),
               gg = g.middleCols(2 * H, H).array(), o = g.rightCols(H).array();
    const auto tc = cache.tanh_c.array();
    dgates.resize(B, 4 * H);
    dc_total.resize(B, H);
    if (dh.size() != 0) {
      dc_total = (dh.array() * o * (S(1) - tc * tc)).matrix();
      dgates.rightCols(H) = (dh.array() * tc * o * (S(1) - o)).matrix();
    } else {
      dc_total.setZero();
      dgates.rightCols(H).setZero();
    }
    if (dc.size() != 0) dc_total += dc;
    const auto dct = dc_total.array();
    dgates.leftCols(H) = (dct * gg * i * (S(1) - i)).matrix();
    dgates.middleCols(H, H) = (dct * cache.c_prev.array() * f * (S(1) - f)).matrix();
    dgates.middleCols(2 * H, H) = (dct * i * (S(1) - gg * gg)).matrix();
    // dh and dc are not read past this point, so the outputs may alias them.
    dc_prev = (dct * f).matrix();
    dh_prev.noalias() = dgates * weight_hh_.value;
    if (dx) dx->noalias() = dgates * weight_ih_.value;
    if (!weight_ih_.frozen) weight_ih_.grad.noalias() += dgates.transpose() * cache.x;
    if (!weight_hh_.frozen) weight_hh_.grad.noalias() += dgates.transpose() * cache.h_prev;
    if (!bias_ih_.frozen || !bias_hh_.frozen) {
      const Tensor<S> db = dgates.colwise().sum();
      if (!bias_ih_.frozen) bias_ih_.grad += db;
      if (!bias_hh_.frozen) bias_hh_.grad += db;
    }
  }

  /// In PyTorch's state_dict order.
  ParameterList<S> parameters() { return {&weight_ih_, &weight_hh_, &bias_ih_, &bias_hh_}; }

 private:
  void check(const Tensor<S>& x, const State& prev) const {
    if (x.cols() != in_)
      throw std::invalid_argument(name_ + ": input has " + std::to_string(x.cols()) +
                                  " features, expected " + std::to_string(in_));
    for (const Tensor<S>* t : {&prev.h, &prev.c})
      if (t->rows() != x.rows() || t->cols() != hidden_)
        throw std::invalid_argument(name_ + ": state is " + std::to_string(t->rows()) + "x" +
                                    std::to_string(t->cols()) + ", expected " +
                                    std::to_string(x.rows()) + "x" + std::to_string(hidden_) +
                                    " (use zero_state(batch) to start)");
  }
  void check_grad(const Tensor<S>& d, Eigen::Index batch, const char* what) const {
    if (d.size() != 0 && (d.rows() != batch || d.cols() != hidden_))
      throw std::invalid_argument(name_ + ": " + what + " is " + std::to_string(d.rows()) + "x" +
                                  std::to_string(d.cols()) + ", expected " + std::to_string(batch) +
                                  "x" + std::to_string(hidden_));
  }
  int in_ = 0, hidden_ = 0;
  std::string name_;
  Parameter<S> weight_ih_, weight_hh_, bias_ih_, bias_hh_;
};

}  // namespace lookaround::nn
