// Moving an Adam's state and an Rng into and out of a Checkpoint (a model's weights move
// through model/model_io.hpp).
#pragma once

#include <sstream>
#include <string>

#include "lookaround/core/random.hpp"
#include "lookaround/model/model_io.hpp"
#include "lookaround/optim/adam.hpp"

namespace lookaround::training {

// Parameters and buffers move through model/model_io.hpp.
using model::restore_tensors;
using model::store_tensors;

template <class S>
void store_optimizer(const optim::Adam<S>& adam, model::Checkpoint<S>& ck) {
  for (const auto& s : adam.state()) {
    ck.tensors["adam.exp_avg/" + s.name] = s.exp_avg;
    ck.tensors["adam.exp_avg_sq/" + s.name] = s.exp_avg_sq;
    ck.meta["adam.step/" + s.name] = std::to_string(s.step);
  }
}
template <class S>
void restore_optimizer(optim::Adam<S>& adam, const model::Checkpoint<S>& ck) {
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
