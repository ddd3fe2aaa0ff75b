// Categorical: a batch of categorical distributions over actions given by logits (batch x A):
// stable softmax, sampling, log-probabilities, entropy, and the gradients the policy losses need.
#pragma once

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/core/random.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

/// A batch of categorical distributions over actions, given by logits.
template <class S>
class Categorical {
 public:
  using Scalar = S;

  /// Logits may be -inf (an action that can never be taken) but not NaN or +inf, and every row
  /// needs at least one finite logit.
  explicit Categorical(const Tensor<S>& logits) : logits_(logits) {
    if (logits.rows() == 0 || logits.cols() == 0)
      throw std::invalid_argument("Categorical: empty logits (" + std::to_string(logits.rows()) +
                                  "x" + std::to_string(logits.cols()) + ")");
    const Eigen::Index B = logits.rows(), A = logits.cols();
    log_probs_.resize(B, A);
    for (Eigen::Index b = 0; b < B; ++b) {
      S top = -std::numeric_limits<S>::infinity();
      for (Eigen::Index a = 0; a < A; ++a) {
        const S z = logits(b, a);
        if (std::isnan(z) || z == std::numeric_limits<S>::infinity())
          throw std::invalid_argument("Categorical: logit (" + std::to_string(b) + ", " +
                                      std::to_string(a) + ") is " + std::to_string(z));
        top = std::max(top, z);
      }
      if (!std::isfinite(top))
        throw std::invalid_argument("Categorical: every logit of row " + std::to_string(b) +
                                    " is -inf");
      // log p = z - max - log sum exp(z - max): no overflow, exact for the largest logit.
      // Scalar std::exp: GCC 12 rejects Eigen's AVX-512 exp with a false -Wuninitialized.
      S sum = 0;
      for (Eigen::Index a = 0; a < A; ++a) sum += std::exp(logits(b, a) - top);
      const S lse = std::log(sum);
      log_probs_.row(b) = (logits.row(b).array() - top - lse).matrix();
    }
    probs_ = log_probs_.unaryExpr([](S v) { return std::exp(v); });
  }

  Eigen::Index batch() const { return logits_.rows(); }
  Eigen::Index actions() const { return logits_.cols(); }
  const Tensor<S>& logits() const { return logits_; }
  const Tensor<S>& probs() const { return probs_; }
  const Tensor<S>& log_probs() const { return log_probs_; }

  /// One action per row by inverse CDF with one uniform01 draw per row, in row order.
  std::vector<int> sample(Rng& rng) const {
    std::vector<int> out(static_cast<std::size_t>(batch()));
    for (Eigen::Index b = 0; b < batch(); ++b) {
      const double u = uniform01(rng);
      double cdf = 0;
      int pick = -1;
      for (Eigen::Index a = 0; a < actions(); ++a) {
        if (probs_(b, a) <= S(0)) continue;
        pick = static_cast<int>(a);  // the last possible action absorbs rounding at the top
        cdf += static_cast<double>(probs_(b, a));
        if (u < cdf) break;
      }
      out[static_cast<std::size_t>(b)] = pick;
    }
    return out;
  }

  /// The most probable action of each row (the first one on ties).
  std::vector<int> argmax() const {
    std::vector<int> out(static_cast<std::size_t>(batch()));
    for (Eigen::Index b = 0; b < batch(); ++b) {
      Eigen::Index best;
      logits_.row(b).maxCoeff(&best);
      out[static_cast<std::size_t>(b)] = static_cast<int>(best);
    }
    return out;
  }

  /// log pi(a_b) per row, batch x 1.
  Tensor<S> log_prob(const std::vector<int>& actions) const {
    check_actions(actions);
    Tensor<S> out(batch(), 1);
    for (Eigen::Index b = 0; b < batch(); ++b) out(b, 0) = log_probs_(b, at(actions, b));
    return out;
  }

  /// H_b = -sum_a p log p per row, batch x 1 (impossible actions contribute 0).
  Tensor<S> entropy() const {
    Tensor<S> out(batch(), 1);
    for (Eigen::Index b = 0; b < batch(); ++b) out(b, 0) = row_entropy(b);
    return out;
  }

  /// Writes into dlogits the gradient w.r.t. the logits of
  ///   sum_b wlogp_b * log pi(a_b) + went_b * H_b
  /// (weights batch x 1; an empty weight tensor means zero): the actor-critic loss with
  /// wlogp = -(advantage)/B and went = -entropy_coeff/B, for example.
  void policy_gradient(const std::vector<int>& actions, const Tensor<S>& wlogp,
                       const Tensor<S>& went, Tensor<S>& dlogits) const {
    check_weights(wlogp, "wlogp");
    check_weights(went, "went");
    if (wlogp.size() != 0) check_actions(actions);
    dlogits.setZero(batch(), this->actions());
    for (Eigen::Index b = 0; b < batch(); ++b) {
      if (wlogp.size() != 0) {
        // d log pi(a) / dz = onehot(a) - p
        dlogits.row(b) -= wlogp(b, 0) * probs_.row(b);
        dlogits(b, at(actions, b)) += wlogp(b, 0);
      }
      if (went.size() != 0) {
        // dH / dz_j = -p_j (log p_j + H), zero for impossible actions
        const S h = row_entropy(b);
        for (Eigen::Index a = 0; a < this->actions(); ++a)
          if (probs_(b, a) > S(0))
            dlogits(b, a) -= went(b, 0) * probs_(b, a) * (log_probs_(b, a) + h);
      }
    }
  }

  /// Cross entropy -sum_a q_ba log p_ba against target distributions q (batch x A), per row.
  Tensor<S> cross_entropy(const Tensor<S>& target) const {
    check_target(target);
    Tensor<S> out(batch(), 1);
    for (Eigen::Index b = 0; b < batch(); ++b) {
      S sum = 0;
      for (Eigen::Index a = 0; a < actions(); ++a)
        if (target(b, a) != S(0)) sum -= target(b, a) * log_probs_(b, a);
      out(b, 0) = sum;
    }
    return out;
  }
  /// Cross entropy against target actions: -log pi(target_b), per row.
  Tensor<S> cross_entropy(const std::vector<int>& target) const { return -log_prob(target); }

  /// Writes the gradient w.r.t. the logits of sum_b weight_b * CE_b (weights batch x 1):
  /// weight_b * (p_b * sum(q_b) - q_b).
  void cross_entropy_gradient(const Tensor<S>& target, const Tensor<S>& weights,
                              Tensor<S>& dlogits) const {
    check_target(target);
    check_weights(weights, "weights");
    dlogits.setZero(batch(), actions());
    if (weights.size() == 0) return;
    for (Eigen::Index b = 0; b < batch(); ++b)
      dlogits.row(b) = weights(b, 0) * (probs_.row(b) * target.row(b).sum() - target.row(b));
  }
  void cross_entropy_gradient(const std::vector<int>& target, const Tensor<S>& weights,
                              Tensor<S>& dlogits) const {
    check_actions(target);
    check_weights(weights, "weights");
    dlogits.setZero(batch(), actions());
    if (weights.size() == 0) return;
    for (Eigen::Index b = 0; b < batch(); ++b) {
      dlogits.row(b) = weights(b, 0) * probs_.row(b);
      dlogits(b, at(target, b)) -= weights(b, 0);
    }
  }

 private:
  static Eigen::Index at(const std::vector<int>& actions, Eigen::Index b) {
    return actions[static_cast<std::size_t>(b)];
  }
  S row_entropy(Eigen::Index b) const {
    S h = 0;
    for (Eigen::Index a = 0; a < actions(); ++a)
      if (probs_(b, a) > S(0)) h -= probs_(b, a) * log_probs_(b, a);
    return h;
  }
  void check_actions(const std::vector<int>& actions) const {
    if (static_cast<Eigen::Index>(actions.size()) != batch())
      throw std::invalid_argument("Categorical: " + std::to_string(actions.size()) +
                                  " actions for a batch of " + std::to_string(batch()));
    for (std::size_t b = 0; b < actions.size(); ++b)
      if (actions[b] < 0 || actions[b] >= this->actions())
        throw std::invalid_argument("Categorical: action " + std::to_string(actions[b]) +
                                    " of row " + std::to_string(b) + " is outside [0, " +
                                    std::to_string(this->actions()) + ")");
  }
  void check_weights(const Tensor<S>& w, const char* what) const {
    if (w.size() != 0 && (w.rows() != batch() || w.cols() != 1))
      throw std::invalid_argument(std::string("Categorical: ") + what + " is " +
                                  std::to_string(w.rows()) + "x" + std::to_string(w.cols()) +
                                  ", expected " + std::to_string(batch()) + "x1");
  }
  void check_target(const Tensor<S>& t) const {
    if (t.rows() != batch() || t.cols() != actions())
      throw std::invalid_argument("Categorical: target is " + std::to_string(t.rows()) + "x" +
                                  std::to_string(t.cols()) + ", expected " +
                                  std::to_string(batch()) + "x" + std::to_string(actions()));
  }

  Tensor<S> logits_, probs_, log_probs_;
};

}  // namespace lookaround::nn
