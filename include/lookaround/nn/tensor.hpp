// Tensor and Parameter: the storage every layer speaks. A batch of activations is a row-major
// (batch x features) matrix; images flatten as C x H x W, as in PyTorch's contiguous layout.
#pragma once

#include <Eigen/Core>
#include <concepts>
#include <string>
#include <vector>

namespace lookaround::nn {

/// Rows are batch items, columns are features (an image's C*H*W values in C, H, W order).
template <class Scalar>
using Tensor = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// A named learnable tensor and its gradient. Gradients accumulate across backward calls until
/// zero_grad(); a frozen parameter's gradient is left untouched and updaters skip it.
/// Non-learnable state (BatchNorm's running statistics) uses the same type, listed as buffers.
template <class Scalar>
struct Parameter {
  std::string name;
  Tensor<Scalar> value;
  Tensor<Scalar> grad;
  bool frozen = false;

  Parameter() = default;
  Parameter(std::string n, Eigen::Index rows, Eigen::Index cols)
      : name(std::move(n)),
        value(Tensor<Scalar>::Zero(rows, cols)),
        grad(Tensor<Scalar>::Zero(rows, cols)) {}
  Eigen::Index size() const { return value.size(); }
  void zero_grad() { grad.setZero(); }
};

/// A list of parameters (or buffers) as modules hand them out: pointers into the module.
template <class Scalar>
using ParameterList = std::vector<Parameter<Scalar>*>;

/// Appends the parameters of `from` to `to`.
template <class Scalar>
void append_parameters(ParameterList<Scalar>& to, const ParameterList<Scalar>& from) {
  to.insert(to.end(), from.begin(), from.end());
}

/// What every module provides: its scalar type and its parameters (learnable state), named as
/// in a PyTorch state_dict ("sense.conv1.weight"). Modules with non-learnable state (running
/// statistics) also provide `buffers()`, a ParameterList whose gradients are unused.
template <class M>
concept Module = requires(M m) {
  typename M::Scalar;
  { m.parameters() } -> std::same_as<ParameterList<typename M::Scalar>>;
};

}  // namespace lookaround::nn
