// Fitting the error head: Adam on the MSE between its output and the log reconstruction error of
// samples collected from the frozen agent's episodes (stopping_episodes.hpp); the agent's own
// parameters never see a gradient.
#pragma once

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/core/shuffle.hpp"
#include "lookaround/optim/adam.hpp"
#include "lookaround/stopping/error_head.hpp"
#include "lookaround/stopping/stopping_episodes.hpp"

namespace lookaround::stopping {

/// How the error head is fitted.
struct FitOptions {
  int epochs = 30;
  std::size_t batch_size = 256;
  double lr = 1e-3;
  /// Re-draw the head first, its output bias at the samples' mean log error.
  bool reset = true;
};

/// The loss (mean squared error of the log error) before and after fitting.
struct FitReport {
  double initial_loss = 0, final_loss = 0;
  std::size_t samples = 0;
};

/// The head's loss on `samples`: mean over rows of (output - log error)^2.
template <class S>
double error_head_loss(const ErrorHead<S>& head, const ErrorSamples<S>& samples) {
  nn::Tensor<S> y;
  head.forward(samples.features, y);
  return (y.template cast<double>() - samples.log_errors.template cast<double>())
      .array()
      .square()
      .mean();
}

/// The loss of a batch and its gradient into the head's parameters (accumulated): L = mean (y -
/// target)^2 over the batch, dL/dy = 2 (y - target) / batch.
template <class S>
double error_head_step(ErrorHead<S>& head, const nn::Tensor<S>& x, const nn::Tensor<S>& target) {
  if (target.rows() != x.rows() || target.cols() != 1)
    throw std::invalid_argument("error_head_step: targets must be (batch, 1) beside the features");
  typename ErrorHead<S>::Cache cache;
  nn::Tensor<S> y;
  head.forward(x, y, cache);
  const nn::Tensor<S> diff = y - target;
  const nn::Tensor<S> dy = diff * static_cast<S>(2.0 / static_cast<double>(x.rows()));
  head.backward(dy, nullptr, cache);
  return diff.template cast<double>().array().square().mean();
}

/// Fits `head` to `samples` with Adam (shuffled mini-batches drawn from `rng`). Throws on an
/// empty, mis-shaped or non-finite sample set.
template <class S>
FitReport fit_error_head(ErrorHead<S>& head, const ErrorSamples<S>& samples, Rng& rng,
                         const FitOptions& o = {}) {
  const auto n = static_cast<std::size_t>(samples.features.rows());
  if (n == 0) throw std::invalid_argument("fit_error_head: no samples");
  if (samples.features.cols() != head.in_features() ||
      samples.log_errors.rows() != samples.features.rows() || samples.log_errors.cols() != 1)
    throw std::invalid_argument("fit_error_head: samples must be (n, " +
                                std::to_string(head.in_features()) +
                                ") features and (n, 1) "
                                "log errors, got (" +
                                std::to_string(samples.features.rows()) + ", " +
                                std::to_string(samples.features.cols()) + ")");
  if (!samples.features.allFinite() || !samples.log_errors.allFinite())
    throw std::invalid_argument("fit_error_head: a sample is not finite");
  if (o.epochs < 0 || o.batch_size < 1 || !(o.lr > 0))
    throw std::invalid_argument("fit_error_head: epochs >= 0, batch_size >= 1 and lr > 0");
  if (o.reset) head.reset_parameters(rng, static_cast<double>(samples.log_errors.mean()));
  FitReport report;
  report.samples = n;
  report.initial_loss = error_head_loss(head, samples);
  const auto params = head.parameters();
  optim::Adam<S> adam(params, o.lr);
  nn::Tensor<S> x, target;
  for (int epoch = 0; epoch < o.epochs; ++epoch) {
    const std::vector<std::size_t> order = shuffled_order(n, rng);
    for (std::size_t lo = 0; lo < n; lo += o.batch_size) {
      const std::size_t hi = std::min(n, lo + o.batch_size);
      const auto rows = static_cast<Eigen::Index>(hi - lo);
      x.resize(rows, samples.features.cols());
      target.resize(rows, 1);
      for (std::size_t k = lo; k < hi; ++k) {
        const auto r = static_cast<Eigen::Index>(k - lo);
        x.row(r) = samples.features.row(static_cast<Eigen::Index>(order[k]));
        target(r, 0) = samples.log_errors(static_cast<Eigen::Index>(order[k]), 0);
      }
      adam.zero_grad();
      error_head_step(head, x, target);
      adam.step();
    }
  }
  report.final_loss = error_head_loss(head, samples);
  return report;
}

}  // namespace lookaround::stopping
