// The transfer tasks and their losses: a task names a dataset label and whether it is classified
// (cross entropy over classes) or regressed (the relative squared error ((m_g - m_p) / m_g)^2 the
// surface-area task is scored by), with per-row losses (for rewards) and their gradients.
#pragma once

#include <cmath>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/nn/tensor.hpp"

namespace lookaround::transfer {

enum class TaskKind { classification, regression };

/// One task of the transfer table.
struct TaskSpec {
  std::string name;   ///< "recognition", "light", "surface_area"
  std::string label;  ///< the dataset label it predicts ("category", "light", "surface_area")
  TaskKind kind = TaskKind::classification;
  int classes = 2;  ///< classification only: the label's values are 0 .. classes - 1
  int outputs() const { return kind == TaskKind::classification ? classes : 1; }
};

/// Throws unless `targets` suit the task: integral classes in range, or positive finite values
/// (the relative error divides by them).
inline void check_targets(const TaskSpec& task, std::span<const float> targets) {
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const float v = targets[i];
    if (task.kind == TaskKind::classification) {
      if (!(v >= 0) || v >= static_cast<float>(task.classes) || v != std::floor(v))
        throw std::invalid_argument("task '" + task.name + "': label " + std::to_string(v) +
                                    " of item " + std::to_string(i) + " is not a class in [0, " +
                                    std::to_string(task.classes) + ")");
    } else if (!(v > 0) || !std::isfinite(v)) {
      throw std::invalid_argument("task '" + task.name + "': target " + std::to_string(v) +
                                  " of item " + std::to_string(i) +
                                  " is not positive (the relative error divides by it)");
    }
  }
}

/// Per-row losses of the head's outputs (batch x outputs) against the targets, and, when
/// `d_outputs` is not null, the gradient of their mean over the batch. Classification: cross
/// entropy of the softmax; regression: ((t - y) / t)^2 of output column 0.
template <class S>
nn::Tensor<S> task_loss(const TaskSpec& task, const nn::Tensor<S>& outputs,
                        std::span<const float> targets, nn::Tensor<S>* d_outputs = nullptr) {
  const Eigen::Index B = outputs.rows();
  if (outputs.cols() != task.outputs())
    throw std::invalid_argument("task '" + task.name + "': outputs have " +
                                std::to_string(outputs.cols()) + " columns, expected " +
                                std::to_string(task.outputs()));
  if (static_cast<Eigen::Index>(targets.size()) != B)
    throw std::invalid_argument("task '" + task.name + "': " + std::to_string(targets.size()) +
                                " targets for " + std::to_string(B) + " rows");
  check_targets(task, targets);
  nn::Tensor<S> loss(B, 1);
  if (d_outputs) d_outputs->setZero(B, outputs.cols());
  const S inv_b = B ? S(1) / static_cast<S>(B) : S(0);
  for (Eigen::Index b = 0; b < B; ++b) {
    const S t = static_cast<S>(targets[static_cast<std::size_t>(b)]);
    if (task.kind == TaskKind::classification) {
      // log-softmax with the maximum subtracted: no overflow for large logits.
      const S top = outputs.row(b).maxCoeff();
      S sum = 0;
      for (Eigen::Index a = 0; a < outputs.cols(); ++a) sum += std::exp(outputs(b, a) - top);
      const S lse = top + std::log(sum);
      const auto c = static_cast<Eigen::Index>(t);
      loss(b, 0) = lse - outputs(b, c);
      if (d_outputs) {
        for (Eigen::Index a = 0; a < outputs.cols(); ++a)
          (*d_outputs)(b, a) = std::exp(outputs(b, a) - lse) * inv_b;
        (*d_outputs)(b, c) -= inv_b;
      }
    } else {
      const S r = (t - outputs(b, 0)) / t;
      loss(b, 0) = r * r;
      if (d_outputs) (*d_outputs)(b, 0) = S(-2) * r / t * inv_b;
    }
    if (!std::isfinite(static_cast<double>(loss(b, 0))))
      throw std::runtime_error("task '" + task.name + "': the loss of row " + std::to_string(b) +
                               " is not finite");
  }
  return loss;
}

/// Each row's prediction: the most probable class (first on ties) or the regressed value.
template <class S>
std::vector<float> task_predictions(const TaskSpec& task, const nn::Tensor<S>& outputs) {
  std::vector<float> out(static_cast<std::size_t>(outputs.rows()));
  for (Eigen::Index b = 0; b < outputs.rows(); ++b) {
    if (task.kind == TaskKind::classification) {
      Eigen::Index best;
      outputs.row(b).maxCoeff(&best);
      out[static_cast<std::size_t>(b)] = static_cast<float>(best);
    } else {
      out[static_cast<std::size_t>(b)] = static_cast<float>(outputs(b, 0));
    }
  }
  return out;
}

}  // namespace lookaround::transfer
