// Agent: a trained look-around policy for deployment. Feed it each glimpse and what the robot
// senses of its motion; it answers with the next motion and, on request, its prediction of the
// whole viewgrid. Runs in evaluation mode, batch of one, DECODE only when asked.
#pragma once

#include <array>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>

#include "lookaround/env/look_around_env.hpp"
#include "lookaround/model/completion_model.hpp"
#include "lookaround/model/look_around_model.hpp"
#include "lookaround/model/model_io.hpp"
#include "lookaround/nn/categorical.hpp"

namespace lookaround {

/// A trained look-around policy for deployment: glimpse and motion in, next motion out. M: any
/// model::CompletionModel of the geometry, actions and scalar (default: the 2019 model).
template <ViewgridGeometry G, ActionSpaceType A = paper_actions, class S = float,
          class M = model::LookAroundModel<G, A, S>>
class Agent {
 public:
  static_assert(model::CompletionModel<M>,
                "Agent: M must satisfy lookaround::model::CompletionModel");
  static_assert(!model::CompletionModel<M> || model::CompletionModelOf<M, G, A, S>,
                "Agent: the model's geometry, actions and Scalar must be the agent's");
  using Model = M;
  using Tensor = nn::Tensor<S>;

  /// Loads a checkpoint written by the trainer (any of its checkpoints).
  explicit Agent(const std::filesystem::path& checkpoint, model::ModelOptions options = {},
                 std::uint64_t seed = 1)
      : model_(options), rng_(seed) {
    mean_ = model::stored_mean<G::channels>(model::load_weights(model_, checkpoint));
    model_.set_training(false);
    reset();
  }
  /// Takes a model whose weights are already loaded (e.g. by adapters::load_model_weights from a
  /// safetensors file) and the per-channel mean (0-255 scale) its inputs are centred with.
  Agent(Model model, const std::array<double, G::channels>& mean, std::uint64_t seed = 1)
      : model_(std::move(model)), rng_(seed), mean_(mean) {
    model_.set_training(false);
    reset();
  }

  /// Starts a new episode: forgets every glimpse.
  void reset() {
    state_ = model_.zero_state(1);
    t_ = 0;
    azimuth_ = 0;
    decoded_ = false;
  }

  /// Takes one raw glimpse (C*H*W bytes, channel-major) and the proprioception, returns the next
  /// action: the most probable one (greedy) or one sampled from the policy.
  int observe(const std::uint8_t* view, Proprioception p, bool greedy = true) {
    views_.resize(1, G::view_size);
    for (int c = 0; c < G::channels; ++c)
      for (int k = 0; k < G::pixels; ++k)
        views_(0, c * G::pixels + k) = static_cast<S>(
            (static_cast<double>(view[c * G::pixels + k]) - mean_[static_cast<std::size_t>(c)]) /
            255.0);
    return observe_preprocessed(views_, p, greedy);
  }
  /// As observe(), for a view already preprocessed as (x - mean_c) / 255: a (1, C*H*W) tensor.
  int observe_preprocessed(const Tensor& view, Proprioception p, bool greedy = true) {
    // The azimuth in the agent's frame (ModelOptions::act_on_azimuth): its motions summed.
    azimuth_ = ((azimuth_ + p.delta_azimuth) % G::azimuths + G::azimuths) % G::azimuths;
    proprio_.resize(1, 4);
    proprio_ << static_cast<S>(p.delta_elevation), static_cast<S>(p.delta_azimuth),
        static_cast<S>(p.elevation), static_cast<S>(azimuth_);
    model_.step(view, proprio_, t_, state_, cache_,
                {.decode = false, .act = true, .critic = false, .keep_caches = false});
    state_ = cache_.state;
    ++t_;
    decoded_ = false;
    const nn::Categorical<S> dist(cache_.logits);
    return greedy ? dist.argmax()[0] : dist.sample(rng_)[0];
  }

  /// The predicted viewgrid (1, N*M*C*H*W) in the agent's frame (azimuth 0 = first glimpse),
  /// preprocessed scale. Decoded on demand.
  const Tensor& prediction() {
    if (t_ == 0) throw std::logic_error("Agent::prediction before the first observe()");
    if (!decoded_) model_.decode(state_, prediction_);
    decoded_ = true;
    return prediction_;
  }
  /// Action probabilities after the last glimpse.
  Tensor probabilities() const { return nn::Categorical<S>(cache_.logits).probs(); }
  /// ACT's logits (1, A) after the last glimpse, and the LSTM state it left: what an exported
  /// copy of the policy (tools/weights/export_onnx.py) is checked against.
  const Tensor& logits() const { return cache_.logits; }
  const typename Model::State& state() const { return state_; }
  int glimpses() const { return t_; }
  const std::array<double, G::channels>& mean() const { return mean_; }
  Model& model() { return model_; }

 private:
  Model model_;
  Rng rng_;
  std::array<double, G::channels> mean_{};
  typename Model::State state_;
  typename Model::StepCache cache_;
  Tensor views_, proprio_, prediction_;
  int t_ = 0, azimuth_ = 0;
  bool decoded_ = false;
};

}  // namespace lookaround
