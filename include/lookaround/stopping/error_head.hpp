// ErrorHead: the completion model's estimate of its own reconstruction error after a glimpse, a
// small MLP on what ACT sees ([h, proprio, t]) regressing the log error. The stopping rule
// (stopping_rule.hpp) ends an episode once this estimate falls under a threshold.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include "lookaround/core/random.hpp"
#include "lookaround/nn/chain.hpp"
#include "lookaround/nn/init.hpp"
#include "lookaround/nn/linear.hpp"
#include "lookaround/nn/relu.hpp"

namespace lookaround::stopping {

template <class S>
using ErrorStack = nn::Chain<nn::Linear<S>, nn::ReLU<S>, nn::Linear<S>, nn::ReLU<S>, nn::Linear<S>>;

/// Linear(in -> width) -> ReLU -> Linear(width -> width) -> ReLU -> Linear(width -> 1): the log
/// of the reconstruction error (MSE, the evaluation's, seen views pasted) after the glimpse whose
/// features it reads. A Chain (nn/chain.hpp): forward, backward, parameters are the chain's. No
/// BatchNorm, so one forward serves training and inference alike.
template <class S>
class ErrorHead : public ErrorStack<S> {
 public:
  static constexpr int default_width = 64;

  ErrorHead() = default;
  /// in_features: the feature width (error_features' columns), width: the hidden layers'.
  explicit ErrorHead(int in_features, int width = default_width,
                     const std::string& prefix = "error_head")
      : ErrorStack<S>(nn::Linear<S>(checked(in_features, width), width, prefix + ".0"),
                      nn::ReLU<S>(), nn::Linear<S>(width, width, prefix + ".2"), nn::ReLU<S>(),
                      nn::Linear<S>(width, 1, prefix + ".4")),
        in_(in_features) {}

  int in_features() const { return in_; }

  /// Draws the Linear layers' weights in order; the output bias starts at `log_error`, the
  /// log error the head would predict knowing nothing (e.g. the training targets' mean), so that
  /// fitting starts from the right scale.
  void reset_parameters(Rng& rng, double log_error = 0.0) {
    if (!std::isfinite(log_error))
      throw std::invalid_argument("ErrorHead::reset_parameters: the initial log error is " +
                                  std::to_string(log_error));
    this->template layer<0>().reset_parameters(nn::Init::xavier, rng);
    this->template layer<2>().reset_parameters(nn::Init::xavier, rng);
    this->template layer<4>().reset_parameters(nn::Init::xavier, rng);
    this->template layer<4>().bias().value.setConstant(static_cast<S>(log_error));
  }

 private:
  static int checked(int in, int width) {
    if (in < 1 || width < 1)
      throw std::invalid_argument("ErrorHead: in_features and width must be >= 1, got " +
                                  std::to_string(in) + " and " + std::to_string(width));
    return in;
  }
  int in_ = 0;
};

}  // namespace lookaround::stopping
