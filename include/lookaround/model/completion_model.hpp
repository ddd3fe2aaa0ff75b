// The CompletionModel concept: what Rollout, Trainer, the evaluator, the transfer harness, the
// sidekicks' one-view tables and the stopping episodes ask of a completion model, so the 2019
// LookAroundModel and any other model with the same members plug into all of them.
#pragma once

#include <concepts>
#include <utility>

#include "lookaround/core/random.hpp"
#include "lookaround/geometry/action_space.hpp"
#include "lookaround/geometry/geometry.hpp"
#include "lookaround/model/model_options.hpp"
#include "lookaround/nn/layer.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::model {

/// A completion model M provides (the consumers use exactly these; LookAroundModel is one):
///   using geometry, actions, Scalar;  its ViewgridGeometry, ActionSpaceType and scalar;
///   using Tensor = nn::Tensor<Scalar>;  every input, output and gradient;
///   using State;  the aggregate after a glimpse; `state.h` is its (batch, hidden) summary, what
///                 the transfer heads and the stopping rule read;
///   static constexpr int hidden;  the width of State::h;
///   using StepCache;  one glimpse's outputs and what backward needs: `state` (the State after
///                 the glimpse), `prediction` ((batch, grid_size), the viewgrid in the agent's
///                 frame, when the step decoded), `logits` ((batch, A) when ACT ran), `value`
///                 ((batch, 1) when the critic ran), `parts` (the StepParts it ran with),
///                 and `decode` (the decoder's caches, swappable: an eager rollout hands one
///                 set from glimpse to glimpse);
///   using Panorama;  the asymmetric critic's encoding of an episode's viewgrids;
///   const ModelOptions& options() const;  frame (known_elevation) and critic variant;
///   State zero_state(Eigen::Index batch) const;  the state before the first glimpse;
///   void step(views, proprio, t, prev, cache, StepParts = {}, const Panorama* = nullptr);
///                 one glimpse forward: views (batch, view_size), proprio (batch, 3 or 4);
///   void backward_step(cache, d_prediction*, d_logits*, d_value*, dh, dc, Tensor* d_panorama
///                 = nullptr);  the same glimpse backward (null: no gradient for that output),
///                 dh/dc carry the recurrent gradient in and out, parameter gradients add up;
///   void backward_decoder(cache&, d_prediction);  the decoder's backward right after its step
///                 (the eager rollout), keeping its gradient in the cache for backward_step;
///   void encode_panorama(grids, Panorama&);  void backward_panorama(const Panorama&, d);
///   void decode(const State&, Tensor& prediction);  inference decoding of a state;
///   nn::ParameterList<Scalar> parameters(), parameters(Part), buffers();  named as in a
///                 checkpoint; Adam, clipping, broadcast and fingerprints walk them;
///   void set_frozen(Part, bool); bool frozen(Part);  phase 2 freezes sense and fuse;
///   void set_training(bool);  batch statistics (training) or running ones (evaluation);
///   void reset_parameters(Rng&); void reset_memory(double forget_bias, Rng&);  initialisation.
template <class M>
concept CompletionModel = ViewgridGeometry<typename M::geometry> &&
    ActionSpaceType<typename M::actions> &&
    std::same_as<typename M::Tensor, nn::Tensor<typename M::Scalar>> &&
    requires(M& m, const M& cm, const typename M::Tensor& x, typename M::Tensor& y,
             const typename M::Tensor* dx, typename M::Tensor* dy, const typename M::State& s,
             typename M::StepCache& c, const typename M::StepCache& cc, typename M::Panorama& p,
             const typename M::Panorama& cp, StepParts parts, Part part, bool on, Rng& rng,
             Eigen::Index batch, int t, double bias) {
  { M::hidden } -> std::convertible_to<int>;
  { s.h } -> std::convertible_to<const typename M::Tensor&>;
  { cc.state } -> std::convertible_to<const typename M::State&>;
  { cc.prediction } -> std::convertible_to<const typename M::Tensor&>;
  { cc.logits } -> std::convertible_to<const typename M::Tensor&>;
  { cc.value } -> std::convertible_to<const typename M::Tensor&>;
  { cc.parts } -> std::convertible_to<StepParts>;
  std::swap(c.decode, c.decode);
  { cm.options() } -> std::convertible_to<const ModelOptions&>;
  { cm.zero_state(batch) } -> std::convertible_to<typename M::State>;
  m.step(x, x, t, s, c);
  m.step(x, x, t, s, c, parts);
  m.step(x, x, t, s, c, parts, &cp);
  m.backward_step(cc, dx, dx, dx, y, y);
  m.backward_step(cc, dx, dx, dx, y, y, dy);
  m.backward_decoder(c, x);
  m.encode_panorama(x, p);
  m.backward_panorama(cp, x);
  m.decode(s, y);
  { m.parameters() } -> std::same_as<nn::ParameterList<typename M::Scalar>>;
  { m.parameters(part) } -> std::same_as<nn::ParameterList<typename M::Scalar>>;
  { m.buffers() } -> std::same_as<nn::ParameterList<typename M::Scalar>>;
  m.set_frozen(part, on);
  { m.frozen(part) } -> std::convertible_to<bool>;
  m.set_training(on);
  m.reset_parameters(rng);
  m.reset_memory(bias, rng);
};

/// A CompletionModel of the given geometry, actions and scalar (what a consumer templated on
/// them takes).
template <class M, class G, class A, class S>
concept CompletionModelOf = CompletionModel<M> && std::same_as<typename M::geometry, G> &&
    std::same_as<typename M::actions, A> && std::same_as<typename M::Scalar, S>;

/// Optional: a model MAY score every view of the viewgrid after a glimpse, e.g. by its decoder's
/// attention entropy. It then keeps StepCache::view_scores, (batch, N*M) in the agent's frame
/// (view e * M + a), filled whenever the step decodes; Rollout hands it to the policy
/// (policies::Choice::view_scores). The 2019 model has none.
template <class M>
concept HasViewScores = CompletionModel<M> && requires(const typename M::StepCache& cc) {
  { cc.view_scores } -> std::convertible_to<const typename M::Tensor&>;
};

}  // namespace lookaround::model
