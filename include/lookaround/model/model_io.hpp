// A model's weights in and out of checkpoints (model/checkpoint.hpp): parameters and buffers by
// name, the channel mean its inputs are centred with, and whole-file save and load.
#pragma once

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lookaround/model/checkpoint.hpp"
#include "lookaround/model/completion_model.hpp"
#include "lookaround/model/look_around_model.hpp"

namespace lookaround::model {

using model::Checkpoint;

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

/// The ModelOptions a checkpoint's weights only make sense with, as metadata: each is written
/// only when it differs from the default, so checkpoints of default models stay as they were.
inline constexpr const char* known_elevation_key = "known_elevation";
inline constexpr const char* act_on_azimuth_key = "act_on_azimuth";
inline constexpr const char* critic_full_observation_key = "critic_full_observation";
inline constexpr const char* pole_prior_key = "pole_prior";
inline constexpr const char* revisit_prior_key = "revisit_prior";
/// Which completion model wrote the weights: absent for the 2019 LookAroundModel (so its
/// checkpoints stay as they were), e.g. "masked_completion" for MaskedCompletionModel's.
inline constexpr const char* model_kind_key = "model";

/// A real option as metadata: shortest exact decimal, so that it reads back to the same double.
inline std::string exact_decimal(double v) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, v).ptr;
  return std::string(text, end);
}

template <class S>
void store_variant(const ModelOptions& o, Checkpoint<S>& ck) {
  if (!o.known_elevation) ck.meta[known_elevation_key] = "false";
  if (o.act_on_azimuth) ck.meta[act_on_azimuth_key] = "true";
  if (o.critic_full_observation) ck.meta[critic_full_observation_key] = "true";
  if (o.pole_prior != 0) ck.meta[pole_prior_key] = exact_decimal(o.pole_prior);
  if (o.revisit_prior != 0) ck.meta[revisit_prior_key] = exact_decimal(o.revisit_prior);
}
/// Throws unless the checkpoint was made with the model's setting of every option
/// store_variant records (a missing entry is the default), except that a checkpoint without a
/// revisit prior loads into a model with one.
template <class S>
void check_variant(const ModelOptions& o, const Checkpoint<S>& ck, const std::string& where) {
  auto check = [&](const char* key, bool fallback, bool model, const std::string& why) {
    const auto it = ck.meta.find(key);
    const bool made = it == ck.meta.end() ? fallback : it->second == "true";
    if (made != model)
      throw std::runtime_error(where + ": made with ModelOptions::" + key + " = " +
                               (made ? "true" : "false") + ", the model has " +
                               (model ? "true" : "false") + " (" + why + ")");
  };
  check(known_elevation_key, true, o.known_elevation, "its predictions are in another frame");
  check(act_on_azimuth_key, false, o.act_on_azimuth,
        "ACT's and the critic's inputs are 260 wide without the azimuth, 261 with it");
  check(critic_full_observation_key, false, o.critic_full_observation,
        "the critic seeing the viewgrid has the critic_fuse branch and a 517-wide input; "
        "model::copy_weights moves the rest");
  // The policy learned with the prior it acts with; another one would change what it does.
  const auto it = ck.meta.find(pole_prior_key);
  const std::string made = it == ck.meta.end() ? "0" : it->second;
  char* end = nullptr;
  const double value = std::strtod(made.c_str(), &end);
  if (end == made.c_str() || *end != '\0' || !std::isfinite(value))
    throw std::runtime_error(where + ": ModelOptions::pole_prior '" + made + "' is not a number");
  if (value != o.pole_prior)
    throw std::runtime_error(where + ": made with ModelOptions::pole_prior = " + made +
                             ", the model has " + exact_decimal(o.pole_prior) +
                             " (its policy learned with the prior it acts with)");
  // A policy that learned with the revisit prior acts with it; one without may take it on
  // (phase 2 from a branch or a one-view model, or a mask added at deployment).
  const auto r = ck.meta.find(revisit_prior_key);
  if (r != ck.meta.end() && r->second != exact_decimal(o.revisit_prior))
    throw std::runtime_error(where + ": made with ModelOptions::revisit_prior = " + r->second +
                             ", the model has " + exact_decimal(o.revisit_prior) +
                             " (its policy learned with the prior it acts with)");
}

/// What a checkpoint records of the model beside its weights and requires of the model that
/// loads it: a model other than the 2019 network provides `checkpoint_identity()`, metadata
/// entries naming it (model_kind_key) and its sizes; the 2019 model has none, so its
/// checkpoints stay as they were.
template <class M>
std::vector<std::pair<std::string, std::string>> checkpoint_identity(const M& model) {
  if constexpr (requires { model.checkpoint_identity(); })
    return model.checkpoint_identity();
  else
    return {};
}

/// Throws unless the checkpoint was written by the kind of model that loads it, with its sizes.
template <class M, class S>
void check_identity(const M& model, const Checkpoint<S>& ck, const std::string& where) {
  const auto want = checkpoint_identity(model);
  const auto kind = ck.meta.find(model_kind_key);
  const std::string made_by =
      kind == ck.meta.end() ? "a 2019 LookAroundModel's" : "a '" + kind->second + "' model's";
  if (want.empty()) {
    if (kind != ck.meta.end())
      throw std::runtime_error(where + " holds " + made_by +
                               " weights, not a 2019 LookAroundModel's");
    return;
  }
  for (const auto& [key, value] : want) {
    const auto it = ck.meta.find(key);
    const std::string made = it == ck.meta.end() ? "none" : it->second;
    if (made == value) continue;
    if (key == model_kind_key)
      throw std::runtime_error(where + " holds " + made_by + " weights, not a '" + value +
                               "' model's");
    throw std::runtime_error(where + ": made with " + key + " = " + made + ", the model has " +
                             value);
  }
}

/// A model's parameters and buffers, in a checkpoint made for its geometry and actions.
/// Any CompletionModel's: its checkpoint_identity() and its parameters' names tell the models
/// apart.
template <CompletionModel M, class S = typename M::Scalar>
Checkpoint<S> weights_checkpoint(const M& model) {
  Checkpoint<S> ck;
  ck.shape = checkpoint_shape<typename M::geometry, typename M::actions, S>();
  for (const auto& [key, value] : checkpoint_identity(model)) ck.meta[key] = value;
  store_variant(model.options(), ck);
  auto& m = const_cast<M&>(model);  // the lists are read, not changed
  store_tensors(m.parameters(), ck);
  store_tensors(m.buffers(), ck);
  return ck;
}

/// Loads the parameters and buffers of any checkpoint written for this geometry and actions
/// (the trainer's, or save_weights'); returns the checkpoint for its metadata.
template <CompletionModel M, class S = typename M::Scalar>
Checkpoint<S> load_weights(M& model, const std::filesystem::path& path) {
  auto ck =
      load_checkpoint<S>(path, checkpoint_shape<typename M::geometry, typename M::actions, S>());
  check_identity(model, ck, "checkpoint " + path.string());
  check_variant(model.options(), ck, "checkpoint " + path.string());
  restore_tensors(model.parameters(), ck);
  restore_tensors(model.buffers(), ck);
  return ck;
}

/// Copies `from`'s parameters and buffers into `to`, except those of the parts listed, which
/// `to` keeps: e.g. an asymmetric critic (ModelOptions::critic_full_observation, a wider
/// critic and its panorama branch) starting phase 2 from a one-view model, whose critic never
/// trained. Any other tensor of another shape is an error.
template <CompletionModel M>
void copy_weights(const M& from, M& to, std::initializer_list<Part> except = {}) {
  const auto ck = weights_checkpoint(from);
  nn::ParameterList<typename M::Scalar> list;
  for (Part part :
       {Part::sense, Part::fuse, Part::aggregate, Part::act, Part::critic, Part::decode}) {
    if (std::find(except.begin(), except.end(), part) != except.end()) continue;
    nn::append_parameters(list, to.parameters(part));
    nn::append_parameters(list, to.buffers(part));
  }
  restore_tensors(list, ck);
}

/// The channel mean in a checkpoint's metadata ("mean": comma-separated, exact doubles).
template <std::size_t C, class S>
void store_mean(const std::array<double, C>& mean, Checkpoint<S>& ck) {
  std::string s;
  for (double v : mean) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    if (!s.empty()) s += ',';
    s += buf;
  }
  ck.meta["mean"] = s;
}
template <std::size_t C, class S>
std::array<double, C> stored_mean(const Checkpoint<S>& ck) {
  std::array<double, C> mean{};
  std::istringstream in(ck.value("mean"));
  for (auto& m : mean) {
    std::string field;
    if (!std::getline(in, field, ',')) throw std::runtime_error("checkpoint: bad channel mean");
    std::size_t used = 0;
    try {
      m = std::stod(field, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != field.size())
      throw std::runtime_error("checkpoint: bad channel mean '" + field + "'");
  }
  return mean;
}

/// Writes the model's parameters and buffers (and `mean` when given) to `path`.
template <CompletionModel M, std::size_t C = M::geometry::channels>
void save_weights(const std::filesystem::path& path, const M& model,
                  const std::array<double, C>* mean = nullptr) {
  auto ck = weights_checkpoint(model);
  if (mean) store_mean(*mean, ck);
  save_checkpoint(path, ck);
}

}  // namespace lookaround::model
