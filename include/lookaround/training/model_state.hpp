// Moving a model's parameters and buffers, an Adam's state and an Rng into and out of a
// Checkpoint, with errors that name the parameter that does not fit.
#pragma once

#include <sstream>
#include <string>

#include "lookaround/core/random.hpp"
#include "lookaround/optim/adam.hpp"
#include "lookaround/training/checkpoint.hpp"

namespace lookaround::training {

template <class S>
void store_tensors(const nn::ParameterList<S>& list, Checkpoint<S>& ck) {
  for (const auto* p : list) ck.tensors[p->name] = p->value;
}

/// Copies every listed parameter's value from the checkpoint; a missing name or another shape
/// is an error (the model was built differently).
template <class S>
void restore_tensors(const nn::ParameterList<S>& list, const Checkpoint<S>& ck) {
  for (auto* p : list) {
    auto it = ck.tensors.find(p->name);
    if (it == ck.tensors.end())
      throw std::runtime_error("checkpoint has no tensor '" + p->name + "'");
    if (it->second.rows() != p->value.rows() || it->second.cols() != p->value.cols())
      throw std::runtime_error(
          "checkpoint tensor '" + p->name + "' is " + std::to_string(it->second.rows()) + "x" +
          std::to_string(it->second.cols()) + ", the model's is " +
          std::to_string(p->value.rows()) + "x" + std::to_string(p->value.cols()));
    if (!it->second.allFinite())
      throw std::runtime_error("checkpoint tensor '" + p->name + "' holds NaN or infinity");
    p->value = it->second;
  }
}

template <class S>
void store_optimizer(const optim::Adam<S>& adam, Checkpoint<S>& ck) {
  for (const auto& s : adam.state()) {
    ck.tensors["adam.exp_avg/" + s.name] = s.exp_avg;
    ck.tensors["adam.exp_avg_sq/" + s.name] = s.exp_avg_sq;
    ck.meta["adam.step/" + s.name] = std::to_string(s.step);
  }
}
template <class S>
void restore_optimizer(optim::Adam<S>& adam, const Checkpoint<S>& ck) {
  std::vector<optim::AdamState<S>> saved;
  for (const auto& s : adam.state())
    saved.push_back({s.name, std::stoll(ck.value("adam.step/" + s.name)),
                     ck.tensor("adam.exp_avg/" + s.name), ck.tensor("adam.exp_avg_sq/" + s.name)});
  adam.load_state(std::move(saved));
}

inline std::string rng_state(const Rng& rng) {
  std::ostringstream out;
  out << rng;
  return out.str();
}
inline void restore_rng(Rng& rng, const std::string& state) {
  std::istringstream in(state);
  in >> rng;
  if (!in) throw std::runtime_error("checkpoint: unreadable random generator state");
}

}  // namespace lookaround::training
