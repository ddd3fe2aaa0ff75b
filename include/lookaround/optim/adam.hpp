// Adam: torch.optim.Adam of PyTorch 1.13 (weight decay added to the gradient, bias correction as
// PyTorch computes it), with per-parameter learning rates and state a checkpoint can restore.
#pragma once

#include <cmath>
#include <cstdint>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/nn/tensor.hpp"

namespace lookaround::optim {

/// Adam's state for one parameter, as torch.optim.Adam keeps it (state["step"], "exp_avg",
/// "exp_avg_sq"), plus the parameter's name so a restore can check it.
template <class S>
struct AdamState {
  std::string name;
  std::int64_t step = 0;
  nn::Tensor<S> exp_avg, exp_avg_sq;
};

/// Adam over a list of parameters, as torch.optim.Adam (PyTorch 1.13).
template <class S>
class Adam {
 public:
  using Scalar = S;

  Adam(nn::ParameterList<S> params, double lr = 1e-3, double beta1 = 0.9, double beta2 = 0.999,
       double eps = 1e-8, double weight_decay = 0.0)
      : params_(std::move(params)), beta1_(beta1), beta2_(beta2), eps_(eps), wd_(weight_decay) {
    check_lr(lr);
    if (!(beta1 >= 0 && beta1 < 1)) throw std::invalid_argument("Adam: invalid beta1");
    if (!(beta2 >= 0 && beta2 < 1)) throw std::invalid_argument("Adam: invalid beta2");
    if (!(eps >= 0)) throw std::invalid_argument("Adam: invalid eps");
    if (!(weight_decay >= 0)) throw std::invalid_argument("Adam: invalid weight decay");
    std::set<const nn::Parameter<S>*> seen;
    for (const nn::Parameter<S>* p : params_) {
      if (!p) throw std::invalid_argument("Adam: null parameter");
      if (!seen.insert(p).second)
        throw std::invalid_argument("Adam: parameter " + p->name + " is listed twice");
      state_.push_back({p->name, 0, nn::Tensor<S>::Zero(p->value.rows(), p->value.cols()),
                        nn::Tensor<S>::Zero(p->value.rows(), p->value.cols())});
    }
    lr_.assign(params_.size(), lr);
  }

  /// One update of every parameter that is not frozen (frozen ones keep their value and state,
  /// as PyTorch skips parameters without a gradient).
  void step() {
    for (std::size_t k = 0; k < params_.size(); ++k) {
      nn::Parameter<S>& p = *params_[k];
      if (p.frozen) continue;
      AdamState<S>& s = state_[k];
      if (p.grad.rows() != p.value.rows() || p.grad.cols() != p.value.cols() ||
          s.exp_avg.rows() != p.value.rows() || s.exp_avg.cols() != p.value.cols())
        throw std::invalid_argument("Adam: parameter " + p.name + " changed shape");
      ++s.step;
      const auto b1 = static_cast<S>(beta1_), b2 = static_cast<S>(beta2_);
      // grad + wd * param: a temporary, p.grad itself is left as it is (as in PyTorch).
      if (wd_ != 0) {
        const auto g = (p.grad.array() + static_cast<S>(wd_) * p.value.array());
        s.exp_avg = (s.exp_avg.array() * b1 + g * static_cast<S>(1 - beta1_)).matrix();
        s.exp_avg_sq = (s.exp_avg_sq.array() * b2 + g * g * static_cast<S>(1 - beta2_)).matrix();
      } else {
        const auto g = p.grad.array();
        s.exp_avg = (s.exp_avg.array() * b1 + g * static_cast<S>(1 - beta1_)).matrix();
        s.exp_avg_sq = (s.exp_avg_sq.array() * b2 + g * g * static_cast<S>(1 - beta2_)).matrix();
      }
      // Bias corrections in double from the step count, as PyTorch's Python code does them.
      const double t = static_cast<double>(s.step);
      const double bias_correction1 = 1 - std::pow(beta1_, t);
      const double bias_correction2 = 1 - std::pow(beta2_, t);
      const double step_size = lr_[k] / bias_correction1;
      const auto bc2_sqrt = static_cast<S>(std::sqrt(bias_correction2));
      p.value.array() -= static_cast<S>(step_size) * s.exp_avg.array() /
                         (s.exp_avg_sq.array().sqrt() / bc2_sqrt + static_cast<S>(eps_));
    }
  }

  /// Zeroes every parameter's gradient.
  void zero_grad() {
    for (nn::Parameter<S>* p : params_) p->zero_grad();
  }

  /// Sets the learning rate of every parameter.
  void set_lr(double lr) {
    check_lr(lr);
    lr_.assign(params_.size(), lr);
  }
  /// Sets the learning rate of the parameters whose name starts with `prefix` ("act." for the
  /// policy head); returns how many matched, and throws when none does (a typo, most likely).
  std::size_t set_lr(const std::string& prefix, double lr) {
    check_lr(lr);
    std::size_t n = 0;
    for (std::size_t k = 0; k < params_.size(); ++k)
      if (params_[k]->name.compare(0, prefix.size(), prefix) == 0) {
        lr_[k] = lr;
        ++n;
      }
    if (n == 0) throw std::invalid_argument("Adam: no parameter name starts with '" + prefix + "'");
    return n;
  }
  double lr(std::size_t k) const { return lr_.at(k); }

  double beta1() const { return beta1_; }
  double beta2() const { return beta2_; }
  double eps() const { return eps_; }
  double weight_decay() const { return wd_; }
  const nn::ParameterList<S>& parameters() const { return params_; }

  /// Per-parameter state, in the order of the parameter list (for checkpoints).
  const std::vector<AdamState<S>>& state() const { return state_; }
  /// Restores state saved from an Adam over the same parameters: names, count and shapes must
  /// match, and step counts must not be negative.
  void load_state(std::vector<AdamState<S>> saved) {
    if (saved.size() != params_.size())
      throw std::invalid_argument("Adam: state for " + std::to_string(saved.size()) +
                                  " parameters, optimiser has " + std::to_string(params_.size()));
    for (std::size_t k = 0; k < saved.size(); ++k) {
      const nn::Parameter<S>& p = *params_[k];
      const AdamState<S>& s = saved[k];
      if (s.name != p.name)
        throw std::invalid_argument("Adam: state " + std::to_string(k) + " is for " + s.name +
                                    ", parameter is " + p.name);
      if (s.step < 0) throw std::invalid_argument("Adam: negative step count for " + p.name);
      for (const nn::Tensor<S>* t : {&s.exp_avg, &s.exp_avg_sq})
        if (t->rows() != p.value.rows() || t->cols() != p.value.cols())
          throw std::invalid_argument("Adam: state of " + p.name + " is " +
                                      std::to_string(t->rows()) + "x" + std::to_string(t->cols()) +
                                      ", parameter is " + std::to_string(p.value.rows()) + "x" +
                                      std::to_string(p.value.cols()));
    }
    state_ = std::move(saved);
  }

 private:
  static void check_lr(double lr) {
    if (!(lr >= 0) || !std::isfinite(lr))
      throw std::invalid_argument("Adam: invalid learning rate " + std::to_string(lr));
  }
  nn::ParameterList<S> params_;
  std::vector<AdamState<S>> state_;
  std::vector<double> lr_;
  double beta1_, beta2_, eps_, wd_;
};

}  // namespace lookaround::optim
