// What a rollout feeds the model and pastes back: the proprioception tensor, and the seen views
// copied into a prediction ("memorize views", the published evaluation's).
#pragma once

#include "lookaround/env/look_around_env.hpp"
#include "lookaround/geometry/action_space.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::rollout {

/// (batch, 4) proprioception: (d_elev, d_azim, elevation index), as the published code feeds
/// it, then the azimuth in the agent's frame, which only ACT reads, with act_on_azimuth.
template <class Env, class S>
void proprio_tensor(const Env& env, nn::Tensor<S>& out) {
  out.resize(static_cast<Eigen::Index>(env.size()), 4);
  for (std::size_t i = 0; i < env.size(); ++i) {
    const Proprioception p = env.proprioception(i);
    const auto r = static_cast<Eigen::Index>(i);
    out(r, 0) = static_cast<S>(p.delta_elevation);
    out(r, 1) = static_cast<S>(p.delta_azimuth);
    out(r, 2) = static_cast<S>(p.elevation);
    out(r, 3) = static_cast<S>(env.agent_position(i).azimuth);
  }
}

/// Copies every view item i has seen into its prediction (agent frame): the published
/// evaluation's "memorize views". prediction: (batch, N*M*C*H*W).
template <class Env, class S>
void paste_seen_views(const Env& env, nn::Tensor<S>& prediction) {
  using G = typename Env::geometry;
  for (std::size_t i = 0; i < env.size(); ++i)
    for (int e = 0; e < G::elevations; ++e)
      for (int a = 0; a < G::azimuths; ++a) {
        if (!env.visited(i, e, a)) continue;
        const GridPosition agent = env.to_agent_frame(i, {e, a});
        const auto view = env.viewgrids().view(i, e, a);
        S* dst = prediction.row(static_cast<Eigen::Index>(i)).data() +
                 G::view_index(agent.elevation, agent.azimuth) * G::view_size;
        for (int k = 0; k < G::view_size; ++k) dst[k] = view[k];
      }
}

}  // namespace lookaround::rollout
