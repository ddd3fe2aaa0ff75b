// LookAroundModel: the per-glimpse network of the paper (SENSE, FUSE, AGGREGATE, DECODE, ACT and
// the critic), assembled from the geometry. One call of step() processes one glimpse for a batch;
// backward_step() runs the same glimpse backward, so training loops backward through time.
#pragma once

#include <algorithm>
#include <stdexcept>
#include <string>

#include "lookaround/geometry/action_space.hpp"
#include "lookaround/model/critic_fuse.hpp"
#include "lookaround/model/head_input.hpp"
#include "lookaround/model/image_encoder.hpp"
#include "lookaround/model/model_options.hpp"
#include "lookaround/model/pole_prior.hpp"
#include "lookaround/model/policy_head.hpp"
#include "lookaround/model/revisit_prior.hpp"
#include "lookaround/model/viewgrid_decoder.hpp"
#include "lookaround/nn/batch_norm1d.hpp"
#include "lookaround/nn/linear.hpp"
#include "lookaround/nn/lstm.hpp"
#include "lookaround/nn/relu.hpp"

namespace lookaround::model {

/// The paper's per-glimpse network: SENSE, FUSE, AGGREGATE, DECODE, ACT and the critic.
template <ViewgridGeometry G, ActionSpaceType Actions = paper_actions, class S = float>
class LookAroundModel {
 public:
  using geometry = G;
  using actions = Actions;
  using Scalar = S;
  using Tensor = nn::Tensor<S>;
  using State = typename nn::LSTM<S>::State;
  static constexpr int hidden = 256;
  static constexpr int proprio_features = head_proprio_features;  ///< (d_elev, d_azim, elevation)
  static constexpr int act_features = hidden + proprio_features + 1;  ///< [h, proprio, t]
  /// ACT's and the critic's input width (model/head_input.hpp).
  static int act_width(const ModelOptions& o) { return head_input_width(hidden, o); }
  /// The critic's: ACT's, or, seeing the viewgrid, [h, proprio, azimuth, t, panorama].
  static int critic_width(const ModelOptions& o) {
    return o.critic_full_observation ? act_features + 1 + CriticFuse<G, S>::out_features
                                     : act_width(o);
  }

  /// The asymmetric critic's view of one episode's viewgrids: the same at every glimpse, so
  /// computed once (encode_panorama) and its gradient summed over the glimpses
  /// (backward_step's d_panorama) before one backward_panorama, the published gradient. Its
  /// BatchNorms update their running statistics once per episode, not once per glimpse: they
  /// serve evaluation, which never computes the critic.
  struct Panorama {
    Tensor sense;     ///< (batch * N*M, 256) SENSE features of every view
    Tensor features;  ///< (batch, 256), the critic's extra input
    typename CriticFuse<G, S>::Cache fuse;
    Tensor chunk, chunk_features;
  };

  /// Everything one glimpse leaves for backward, plus its outputs.
  struct StepCache {
    typename ImageEncoder<G, S>::Cache sense;
    typename nn::Linear<S>::Cache pro;
    typename nn::ReLU<S>::Cache pro_relu;
    typename nn::Linear<S>::Cache fuse0, fuse2;
    typename nn::ReLU<S>::Cache fuse_relu;
    typename nn::BatchNorm1d<S>::Cache fuse_bn;
    typename nn::LSTM<S>::StepCache lstm;
    typename PolicyHead<S>::Cache act, critic;
    typename ViewgridDecoder<G, S>::Cache decode;
    Tensor pro_in;  ///< SENSE's (batch, 3) of a (batch, 4) proprioception
    Tensor image_features, pro_pre, pro_features, fused_in, f0, f1, f2, fused;
    Tensor act_input, critic_input, decode_input, l1_norm;
    State state;  ///< (h_t, c_t) after this glimpse
    /// (batch, N*M*C*H*W), the viewgrid in the agent's frame. DECODE's backward reads it back
    /// (its last LeakyReLU's sign), so only entries whose loss gradient is 0 may change.
    Tensor prediction;
    Tensor logits;  ///< (batch, A), divided by the temperature, shifted by the pole prior
    Tensor value;   ///< (batch, 1)
    /// DECODE's gradient for h when backward_decoder ran (training's eager decoder), else empty.
    Tensor dh_decoded;
    bool sense_cached = false;  ///< SENSE kept its caches (it was not frozen)
    StepParts parts;
  };

  explicit LookAroundModel(ModelOptions options = {})
      : options_(options),
        pro_(proprio_features, 16, "sense_pro.0"),
        fuse0_(ImageEncoder<G, S>::out_features + 16, hidden, "fuse.0"),
        fuse2_(hidden, hidden, "fuse.2"),
        fuse_bn_(hidden, "fuse.3"),
        lstm_(hidden, hidden, "aggregate"),
        act_(act_width(options), Actions::size, "act"),
        critic_(critic_width(options), 1, "critic"),
        critic_fuse_(options.critic_full_observation ? CriticFuse<G, S>("critic_fuse")
                                                     : CriticFuse<G, S>()) {
    check_pole_prior<G>(options_);
    check_revisit_prior(options_);
    decode_.set_precision(options_.precision);
  }

  const ModelOptions& options() const { return options_; }

  void reset_parameters(Rng& rng) {
    sense_.reset_parameters(options_.init, rng);
    pro_.reset_parameters(options_.init, rng);
    fuse0_.reset_parameters(options_.init, rng);
    fuse2_.reset_parameters(options_.init, rng);
    lstm_.reset_parameters(options_.init, rng);
    act_.reset_parameters(options_.init, rng);
    critic_.reset_parameters(options_.init, rng);
    if (options_.critic_full_observation) critic_fuse_.reset_parameters(options_.init, rng);
    decode_.reset_parameters(options_.init, rng);
  }

  /// Before training on several glimpses: re-draws the LSTM's recurrent weights and forget gate,
  /// which one-view pretraining (T = 1) cannot train, with the given forget-gate bias.
  void reset_memory(double forget_bias, Rng& rng) {
    lstm_.reset_memory(options_.init, forget_bias, rng);
  }

  /// Training mode uses batch statistics in every BatchNorm; evaluation the running ones.
  void set_training(bool on) {
    fuse_bn_.set_training(on);
    act_.set_training(on);
    critic_.set_training(on);
    critic_fuse_.set_training(on);
    decode_.set_training(on);
  }

  State zero_state(Eigen::Index batch) const { return lstm_.zero_state(batch); }

  /// One glimpse. views: (batch, C*H*W) preprocessed; proprio: (batch, 3) = (d_elev, d_azim,
  /// elevation index) or (batch, 4) with the azimuth (rollout::proprio_tensor), which SENSE never
  /// sees and ACT needs with act_on_azimuth; t: 0-based glimpse index; prev: the state after the
  /// previous glimpse. panorama: the episode's (encode_panorama), which the critic needs when it
  /// sees the viewgrid (ModelOptions::critic_full_observation).
  void step(const Tensor& views, const Tensor& proprio, int t, const State& prev, StepCache& c,
            StepParts parts = {}, const Panorama* panorama = nullptr) {
    check_inputs(views, proprio, parts, panorama);
    c.parts = parts;
    c.dh_decoded.resize(0, 0);  // a new forward: no eager decoder gradient yet
    // A frozen SENSE never runs backward: no caches (phase 2 freezes it).
    const bool keep = parts.keep_caches;
    c.sense_cached = keep && !frozen(Part::sense);
    if (c.sense_cached)
      sense_.forward(views, c.image_features, c.sense);
    else  // training steps (a frozen SENSE) stay fp32 whatever act_precision says
      sense_.forward(views, c.image_features, keep ? nn::Precision::fp32 : options_.act_precision);
    const Tensor& pro_in = proprio.cols() == proprio_features
                               ? proprio
                               : (c.pro_in = proprio.leftCols(proprio_features));
    forward(pro_, pro_in, c.pro_pre, c.pro, keep);
    forward(pro_relu_, c.pro_pre, c.pro_features, c.pro_relu, keep);
    c.fused_in.resize(views.rows(), c.image_features.cols() + c.pro_features.cols());
    c.fused_in << c.image_features, c.pro_features;
    forward(fuse0_, c.fused_in, c.f0, c.fuse0, keep);
    forward(fuse_relu_, c.f0, c.f1, c.fuse_relu, keep);
    forward(fuse2_, c.f1, c.f2, c.fuse2, keep);
    fuse_bn_.forward(c.f2, c.fused, c.fuse_bn);  // its inference form would allocate a cache
    if (keep)
      lstm_.forward_step(c.fused, prev, c.state, c.lstm);
    else
      lstm_.forward_step(c.fused, prev, c.state);
    const Tensor& h = c.state.h;
    if (parts.act || parts.critic) {
      assemble_head_input(options_, h, proprio, t, c.act_input);
    }
    if (parts.act) {
      act_.forward(c.act_input, c.logits, c.act);
      shape_logits<G, Actions>(options_, proprio, c.logits);
    }
    if (parts.critic && options_.critic_full_observation) {
      c.critic_input.resize(h.rows(), critic_width(options_));
      c.critic_input << h, proprio, Tensor::Constant(h.rows(), 1, static_cast<S>(t)),
          panorama->features;
      critic_.forward(c.critic_input, c.value, c.critic);
    } else if (parts.critic) {
      critic_.forward(c.act_input, c.value, c.critic);
    }
    if (parts.decode) run_decoder(h, c.l1_norm, c.decode_input, c.prediction, c.decode);
  }

  /// Decodes a state's viewgrid (inference; for deployment after act-only steps).
  void decode(const State& state, Tensor& prediction) {
    run_decoder(state.h, decode_norm_, decode_in_, prediction, decode_cache_);
  }

  /// The same glimpse backward. Gradients of the loss with respect to this step's outputs are
  /// given (null = none); dh, dc carry the gradient from later glimpses in and, on return, hold
  /// the gradient for the previous glimpse. Parameter gradients accumulate. SENSE and FUSE are
  /// skipped when all of their parameters are frozen.
  /// With the critic seeing the viewgrid, the gradient for its panorama features is added into
  /// d_panorama (zero-sized: set to it), for backward_panorama after the episode's last step.
  void backward_step(const StepCache& c, const Tensor* d_prediction, const Tensor* d_logits,
                     const Tensor* d_value, Tensor& dh, Tensor& dc, Tensor* d_panorama = nullptr) {
    if (!c.parts.keep_caches)
      throw std::logic_error(
          "LookAroundModel::backward_step: the glimpse ran forward for inference "
          "(StepParts::keep_caches off) and kept nothing for backward");
    const Eigen::Index batch = c.state.h.rows();
    if (dh.size() == 0) dh = Tensor::Zero(batch, hidden);
    if (dc.size() == 0) dc = Tensor::Zero(batch, hidden);
    dh_total_ = dh;
    if (c.dh_decoded.size() > 0) {
      dh_total_ += c.dh_decoded;
    } else if (d_prediction && c.parts.decode) {
      decoder_gradient(c, *d_prediction, g_h_);
      dh_total_ += g_h_;
    }
    // Each head writes its dL/dx (nn/layer.hpp); ACT and the critic share one input, so add.
    g_act_in_.setZero(batch, act_width(options_));
    bool any_head = false;
    if (d_logits && c.parts.act) {
      g_logits_ = *d_logits;
      scale_logit_gradient(options_, g_logits_);
      act_.backward(g_logits_, &g_head_, c.act);
      g_act_in_ += g_head_;
      any_head = true;
    }
    if (d_value && c.parts.critic && options_.critic_full_observation) {
      if (!d_panorama)
        throw std::invalid_argument(
            "LookAroundModel::backward_step: the critic sees the viewgrid: "
            "its gradient needs d_panorama");
      g_critic_in_.setZero(batch, critic_width(options_));
      critic_.backward(*d_value, &g_head_, c.critic);
      g_critic_in_ += g_head_;
      if (!options_.detach_policy_input) dh_total_ += g_critic_in_.leftCols(hidden);
      const auto features = g_critic_in_.rightCols(CriticFuse<G, S>::out_features);
      if (d_panorama->size() == 0)
        *d_panorama = features;
      else
        *d_panorama += features;
    } else if (d_value && c.parts.critic) {
      critic_.backward(*d_value, &g_head_, c.critic);
      g_act_in_ += g_head_;
      any_head = true;
    }
    if (any_head && !options_.detach_policy_input) dh_total_ += g_act_in_.leftCols(hidden);
    dc_in_ = dc;
    const bool below = !(frozen(Part::sense) && frozen(Part::fuse));
    lstm_.backward_step(dh_total_, dc_in_, c.lstm, below ? &g_fused_ : nullptr, dh, dc);
    if (!below) return;
    fuse_bn_.backward(g_fused_, &g_a_, c.fuse_bn);
    fuse2_.backward(g_a_, &g_b_, c.fuse2);
    fuse_relu_.backward(g_b_, &g_a_, c.fuse_relu);
    fuse0_.backward(g_a_, &g_b_, c.fuse0);
    if (frozen(Part::sense)) return;
    if (!c.sense_cached)
      throw std::logic_error(
          "LookAroundModel::backward_step: SENSE was frozen when this glimpse ran forward, so "
          "it kept no caches; unfreeze it before the forward pass");
    const Eigen::Index img = c.image_features.cols();
    g_a_ = g_b_.leftCols(img);
    g_pro_ = g_b_.rightCols(g_b_.cols() - img);
    sense_.backward(g_a_, c.sense, g_b_, g_c_);
    pro_relu_.backward(g_pro_, &g_a_, c.pro_relu);
    pro_.backward(g_a_, nullptr, c.pro);
  }

  /// DECODE's backward for this glimpse alone, right after its step: accumulates DECODE's
  /// parameter gradients and keeps its gradient for h in c.dh_decoded, which backward_step
  /// then adds (and passing it d_prediction again would not run DECODE twice). With it a
  /// training rollout needs no glimpse's DECODE caches after that glimpse (rollout.hpp).
  void backward_decoder(StepCache& c, const Tensor& d_prediction) {
    if (!c.parts.decode)
      throw std::logic_error("LookAroundModel::backward_decoder: the step did not decode");
    decoder_gradient(c, d_prediction, c.dh_decoded);
  }

  /// The asymmetric critic's panorama of one episode: grids (batch, N*M*C*H*W), the viewgrids in
  /// the target's frame (preprocessed), through SENSE and CriticFuse. SENSE is detached here, no
  /// critic gradient reaches it: phase 2 freezes it anyway (as the published phase 2 leaves
  /// sense_im out of its optimizer), and so no N*M views' convolution caches are kept per item;
  /// it runs in chunks of 256 views to bound their memory.
  void encode_panorama(const Tensor& grids, Panorama& p) {
    if (!options_.critic_full_observation)
      throw std::logic_error(
          "LookAroundModel::encode_panorama: the critic does not see the "
          "viewgrid (ModelOptions::critic_full_observation)");
    if (grids.cols() != G::grid_size)
      throw std::invalid_argument("LookAroundModel::encode_panorama: grids must be (batch, " +
                                  std::to_string(G::grid_size) + ")");
    // Row-major: each item's row is its N*M views one after the other.
    const Eigen::Map<const Tensor> views(grids.data(), grids.rows() * G::views, G::view_size);
    p.sense.resize(views.rows(), CriticFuse<G, S>::view_features);
    for (Eigen::Index r = 0; r < views.rows(); r += 256) {
      const Eigen::Index n = std::min<Eigen::Index>(256, views.rows() - r);
      p.chunk = views.middleRows(r, n);
      sense_.forward(p.chunk, p.chunk_features);  // detached: no caches
      p.sense.middleRows(r, n) = p.chunk_features;
    }
    critic_fuse_.forward(p.sense, p.features, p.fuse);
  }
  /// CriticFuse's parameter gradients from the episode's summed d_panorama.
  void backward_panorama(const Panorama& p, const Tensor& d_panorama) {
    critic_fuse_.backward(d_panorama, p.fuse);
  }

  /// All learnable parameters, named as in the published PyTorch state_dict.
  nn::ParameterList<S> parameters() {
    nn::ParameterList<S> p;
    for (Part part :
         {Part::sense, Part::fuse, Part::aggregate, Part::act, Part::critic, Part::decode})
      nn::append_parameters(p, parameters(part));
    return p;
  }
  nn::ParameterList<S> parameters(Part part) {
    nn::ParameterList<S> p;
    switch (part) {
      case Part::sense:
        p = sense_.parameters();
        nn::append_parameters(p, pro_.parameters());
        break;
      case Part::fuse:
        p = fuse0_.parameters();
        nn::append_parameters(p, fuse2_.parameters());
        nn::append_parameters(p, fuse_bn_.parameters());
        break;
      case Part::aggregate:
        p = lstm_.parameters();
        break;
      case Part::act:
        p = act_.parameters();
        break;
      case Part::critic:
        p = critic_.parameters();
        if (options_.critic_full_observation) nn::append_parameters(p, critic_fuse_.parameters());
        break;
      case Part::decode:
        p = decode_.parameters();
        break;
    }
    return p;
  }
  /// Non-learnable state: the BatchNorm running statistics.
  nn::ParameterList<S> buffers() {
    nn::ParameterList<S> b;
    for (Part part : {Part::fuse, Part::act, Part::critic, Part::decode})
      nn::append_parameters(b, buffers(part));
    return b;
  }
  nn::ParameterList<S> buffers(Part part) {
    nn::ParameterList<S> b;
    if (part == Part::fuse) b = fuse_bn_.buffers();
    if (part == Part::act) b = act_.buffers();
    if (part == Part::critic) b = critic_.buffers();
    if (part == Part::critic && options_.critic_full_observation)
      nn::append_parameters(b, critic_fuse_.buffers());
    if (part == Part::decode) b = decode_.buffers();
    return b;
  }

  void set_frozen(Part part, bool on) {
    for (auto* p : parameters(part)) p->frozen = on;
  }
  bool frozen(Part part) {
    for (auto* p : parameters(part))
      if (!p->frozen) return false;
    return true;
  }

 private:
  // A layer's forward, keeping its cache only when the step may run backward.
  template <class Layer>
  static void forward(Layer& layer, const Tensor& x, Tensor& y, typename Layer::Cache& cache,
                      bool keep) {
    if (keep)
      layer.forward(x, y, cache);
    else
      layer.forward(x, y);
  }

  /// dL/dh through DECODE (and the decoder input's L1 normalisation) into g, accumulating
  /// DECODE's parameter gradients.
  void decoder_gradient(const StepCache& c, const Tensor& d_prediction, Tensor& g) {
    decode_.backward(d_prediction, c.prediction, g_dec_, c.decode);
    if (options_.normalize_decoder_input) {
      // y = h / n with n = sum |h|: dh = dy / n - sign(h) (dy . h) / n^2.
      const Tensor& h = c.state.h;
      const auto n = c.l1_norm.col(0).array();
      const auto dot = (g_dec_.array() * h.array()).rowwise().sum();
      const auto sign = h.array().sign();
      g = g_dec_.array().colwise() / n - sign.colwise() * (dot / (n * n));
    } else {
      g = g_dec_;
    }
  }
  // DECODE of h, through the published L1 normalisation (y = h / sum |h|) when it is on; `norm`
  // and `input` keep what backward needs.
  void run_decoder(const Tensor& h, Tensor& norm, Tensor& input, Tensor& prediction,
                   typename ViewgridDecoder<G, S>::Cache& cache) {
    if (!options_.normalize_decoder_input) return decode_.forward(h, prediction, cache);
    norm = h.cwiseAbs().rowwise().sum().cwiseMax(S(1e-12));
    input = h.array().colwise() / norm.col(0).array();
    decode_.forward(input, prediction, cache);
  }

  void check_inputs(const Tensor& views, const Tensor& proprio, StepParts parts,
                    const Panorama* panorama) const {
    if (views.cols() != G::view_size)
      throw std::invalid_argument(
          "LookAroundModel::step: views have " + std::to_string(views.cols()) +
          " values, the geometry's view has " + std::to_string(G::view_size));
    if ((proprio.cols() != proprio_features && proprio.cols() != proprio_features + 1) ||
        proprio.rows() != views.rows())
      throw std::invalid_argument(
          "LookAroundModel::step: proprioception must be (batch, 3) or (batch, 4)");
    // Only the heads read the azimuth: SENSE-only callers (the one-view tables) pass 3 columns.
    const bool full_critic = parts.critic && options_.critic_full_observation;
    if ((((parts.act || parts.critic) && options_.act_on_azimuth) || full_critic) &&
        proprio.cols() != proprio_features + 1)
      throw std::invalid_argument(
          std::string("LookAroundModel::step: ModelOptions::") +
          (full_critic ? "critic_full_observation" : "act_on_azimuth") +
          " needs the azimuth, a (batch, 4) proprioception (rollout::proprio_tensor)");
    if (full_critic && (!panorama || panorama->features.rows() != views.rows()))
      throw std::invalid_argument(
          "LookAroundModel::step: the critic sees the viewgrid "
          "(ModelOptions::critic_full_observation): pass the episode's encode_panorama");
  }

  ModelOptions options_;
  ImageEncoder<G, S> sense_;
  nn::Linear<S> pro_;
  nn::ReLU<S> pro_relu_;
  nn::Linear<S> fuse0_;
  nn::ReLU<S> fuse_relu_;
  nn::Linear<S> fuse2_;
  nn::BatchNorm1d<S> fuse_bn_;
  nn::LSTM<S> lstm_;
  PolicyHead<S> act_, critic_;
  CriticFuse<G, S> critic_fuse_;  ///< empty unless ModelOptions::critic_full_observation
  ViewgridDecoder<G, S> decode_;
  Tensor decode_in_, decode_norm_;
  typename ViewgridDecoder<G, S>::Cache decode_cache_;
  // Backward's intermediate gradients, reused across calls.
  Tensor dh_total_, dc_in_, g_dec_, g_h_, g_logits_, g_head_, g_act_in_, g_critic_in_, g_fused_,
      g_a_, g_b_, g_c_, g_pro_;
};

}  // namespace lookaround::model
