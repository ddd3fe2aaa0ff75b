// MaskedCompletionModel: a masked-autoencoder (ViT) rival to the 2019 completion network, with the
// same per-glimpse interface as LookAroundModel so that rollouts, training and evaluation take
// either. The design follows MAE (He et al., CVPR 2022) and AME (Pardyl et al., IJCAI 2023).
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lookaround/geometry/action_space.hpp"
#include "lookaround/model/head_input.hpp"
#include "lookaround/model/mae_decoder.hpp"
#include "lookaround/model/mae_encoder.hpp"
#include "lookaround/model/model_options.hpp"
#include "lookaround/model/pole_prior.hpp"
#include "lookaround/model/policy_head.hpp"
#include "lookaround/model/revisit_prior.hpp"
#include "lookaround/nn/patch_embedding.hpp"
#include "lookaround/nn/position_embedding.hpp"

namespace lookaround::model {

/// The architecture's sizes (the embedding width is the model's `hidden`, fixed at 128).
struct MaskedCompletionOptions {
  int depth = 3;           ///< encoder blocks
  int heads = 4;           ///< encoder attention heads
  int decoder_embed = 64;  ///< E_dec
  int decoder_depth = 1;   ///< decoder blocks (the last one's map gives the view scores)
  int decoder_heads = 4;
  int mlp_ratio = 4;
  int patch = 0;  ///< patch side; 0 is half the view (2 x 2 patches, 16 on 32 x 32)
};

/// Design. SENSE: each glimpse's view is cut into P patches (nn::PatchEmbedding, E = 128
/// features) plus the fixed sin-cos embedding of (view elevation, view azimuth, patch row, patch
/// column) in the AGENT frame (nn::viewgrid_position_embedding): elevation from the
/// proprioception's column 2, azimuth from its column 3 when given, else the previous glimpse's
/// plus d_azim (mod M), 0 at the first glimpse. The proprioception is not embedded otherwise.
/// The State carries the token memory: c (batch, L*E) holds the L embedded tokens of every view
/// seen so far (revisits included), `views` (batch, glimpses) their agent-frame view indices,
/// and h (batch, E) the mean of the encoded tokens. AGGREGATE: step() appends the new view's P
/// tokens and runs the encoder (MaeEncoder: `depth` blocks, a final LayerNorm) over all of
/// them; h is their mean. DECODE (MaeDecoder): the encoded tokens, projected to E_dec, at their
/// positions, and a mask token at every patch of every view, through decoder_depth blocks, each
/// mask token's output a patch's pixels: the whole viewgrid (batch, N*M*C*H*W) in the agent
/// frame. ACT and the critic: PolicyHead on [h, proprio, t] as LookAroundModel (act_on_*, the
/// temperature, the pole and revisit priors). StepCache::view_scores: AME's attention entropy
/// per view (MaeDecoder::forward).
///
/// Part mapping: sense = the patch embedding; fuse = nothing (frozen() is true); aggregate =
/// the encoder; act, critic = the heads; decode = the decoder. Phase 2 (sense and fuse frozen)
/// thus still trains the encoder. Refused ModelOptions: critic_full_observation, a precision
/// other than fp32; normalize_decoder_input is the 2019 DECODE's and ignored here.
template <ViewgridGeometry G, ActionSpaceType Actions = paper_actions, class S = float>
class MaskedCompletionModel {
 public:
  using geometry = G;
  using actions = Actions;
  using Scalar = S;
  using Tensor = nn::Tensor<S>;
  static constexpr int hidden = 128;  ///< E, the tokens' and h's width
  static constexpr int proprio_features = head_proprio_features;
  static constexpr int act_features = hidden + proprio_features + 1;
  static int act_width(const ModelOptions& o) { return head_input_width(hidden, o); }
  static int critic_width(const ModelOptions& o) { return act_width(o); }

  /// The state after a glimpse: h (batch, E), the token memory c (batch, L*E) and the view of
  /// each glimpse (batch, glimpses; agent-frame view indices as values of S).
  struct State {
    Tensor h, c, views;
  };
  /// Unused: the critic never sees the viewgrid here (critic_full_observation is refused).
  struct Panorama {
    Tensor features;
  };
  struct StepCache {
    typename nn::PatchEmbedding<S>::Cache sense;
    typename MaeEncoder<S>::Cache encoder;
    typename PolicyHead<S>::Cache act, critic;
    typename MaeDecoder<G, S>::Cache decode;  ///< the decoder's own (Rollout swaps it)
    Tensor tokens, encoded, act_input;
    State state;
    Tensor prediction;  ///< (batch, N*M*C*H*W), agent frame
    Tensor logits;      ///< (batch, A)
    Tensor value;       ///< (batch, 1)
    /// (batch, N*M), agent frame, when the step decoded (else empty): AME's attention entropy
    /// per view.
    Tensor view_scores;
    /// The decoder's gradient for the encoded tokens when backward_decoder ran, else empty.
    Tensor d_encoded;
    bool sense_cached = false;
    StepParts parts;
  };

  explicit MaskedCompletionModel(ModelOptions options = {}, MaskedCompletionOptions arch = {})
      : options_(options),
        arch_(checked(arch)),
        patch_(G::channels, G::height, G::width, arch_.patch, hidden, "sense"),
        encoder_(hidden, arch_.depth, arch_.heads, arch_.mlp_ratio, "encoder"),
        decoder_(hidden, arch_.patch, arch_.decoder_embed, arch_.decoder_depth, arch_.decoder_heads,
                 arch_.mlp_ratio),
        act_(act_width(options), Actions::size, "act"),
        critic_(critic_width(options), 1, "critic"),
        position_(nn::viewgrid_position_embedding<S>(
            hidden, G::elevations, G::azimuths, G::height / arch_.patch, G::width / arch_.patch)) {
    check_pole_prior<G>(options_);
    check_revisit_prior(options_);
    const std::string who = "MaskedCompletionModel: ModelOptions::";
    if (options_.critic_full_observation)
      throw std::invalid_argument(who +
                                  "critic_full_observation is not supported (the critic "
                                  "sees [h, proprio, t] only)");
    if (options_.precision != nn::Precision::fp32 || options_.act_precision != nn::Precision::fp32)
      throw std::invalid_argument(who + "precision and act_precision must be fp32");
  }

  const ModelOptions& options() const { return options_; }
  const MaskedCompletionOptions& architecture() const { return arch_; }
  /// What ExperimentSettings::completion_model (and --model) call it.
  static constexpr const char* completion_model_name = "mae";
  /// What its checkpoints record beside the weights and require of the model that loads them
  /// (model_io.hpp): its kind and its sizes, so neither model loads the other's file.
  std::vector<std::pair<std::string, std::string>> checkpoint_identity() const {
    return {{"model", "masked_completion"},
            {"mae.depth", std::to_string(arch_.depth)},
            {"mae.heads", std::to_string(arch_.heads)},
            {"mae.decoder_embed", std::to_string(arch_.decoder_embed)},
            {"mae.decoder_depth", std::to_string(arch_.decoder_depth)},
            {"mae.decoder_heads", std::to_string(arch_.decoder_heads)},
            {"mae.mlp_ratio", std::to_string(arch_.mlp_ratio)},
            {"mae.patch", std::to_string(arch_.patch)}};
  }
  int tokens_per_view() const { return patch_.tokens(); }

  void reset_parameters(Rng& rng) {
    patch_.reset_parameters(options_.init, rng);
    encoder_.reset_parameters(options_.init, rng);
    act_.reset_parameters(options_.init, rng);
    critic_.reset_parameters(options_.init, rng);
    decoder_.reset_parameters(options_.init, rng);
  }
  /// A no-op: no weight here is left untrained by one-view pretraining (the encoder's attention
  /// over one view's P tokens trains as it does over many).
  void reset_memory(double, Rng&) {}
  void set_training(bool on) {
    act_.set_training(on);
    critic_.set_training(on);
  }
  /// An empty memory: h zero, no tokens, no glimpses.
  State zero_state(Eigen::Index batch) const {
    return {Tensor::Zero(batch, hidden), Tensor(batch, 0), Tensor(batch, 0)};
  }

  /// One glimpse, as LookAroundModel::step (panorama unused).
  void step(const Tensor& views, const Tensor& proprio, int t, const State& prev, StepCache& c,
            StepParts parts = {}, const Panorama* = nullptr) {
    check_inputs(views, proprio, prev);
    c.parts = parts;
    c.d_encoded.resize(0, 0);
    const bool keep = parts.keep_caches;
    const Eigen::Index B = views.rows(), P = tokens_per_view(), g0 = prev.views.cols();
    c.state.views.resize(B, g0 + 1);
    c.state.views.leftCols(g0) = prev.views;
    for (Eigen::Index b = 0; b < B; ++b)
      c.state.views(b, g0) = static_cast<S>(view_of(b, proprio, prev));
    c.sense_cached = keep && !frozen(Part::sense);
    if (c.sense_cached)
      patch_.forward(views, c.tokens, c.sense);
    else
      patch_.forward(views, c.tokens);
    for (Eigen::Index b = 0; b < B; ++b) {
      const auto v = static_cast<Eigen::Index>(c.state.views(b, g0));
      Eigen::Map<Tensor>(c.tokens.row(b).data(), P, hidden) += position_.middleRows(v * P, P);
    }
    c.state.c.resize(B, prev.c.cols() + P * hidden);
    c.state.c.leftCols(prev.c.cols()) = prev.c;  // (an empty block: no comma initialiser)
    c.state.c.rightCols(c.tokens.cols()) = c.tokens;
    if (keep)
      encoder_.forward(c.state.c, c.encoded, c.encoder);
    else
      encoder_.forward(c.state.c, c.encoded);
    pool(c.encoded, c.state.h);
    if (parts.act || parts.critic)
      assemble_head_input(options_, c.state.h, proprio, t, c.act_input);
    if (parts.act) {
      head(act_, c.act_input, c.logits, c.act, keep);
      shape_logits<G, Actions>(options_, proprio, c.logits);
    }
    if (parts.critic) head(critic_, c.act_input, c.value, c.critic, keep);
    if (!parts.decode) c.view_scores.resize(0, 0);  // no stale scores from an earlier use
    if (parts.decode)
      decoder_.forward(c.encoded, c.state.views, c.prediction, keep ? c.decode : scratch_,
                       &c.view_scores);
  }

  /// Decodes a state's viewgrid (inference): the encoder over its memory, then the decoder.
  void decode(const State& state, Tensor& prediction) {
    if (state.c.cols() == 0)
      throw std::invalid_argument("MaskedCompletionModel::decode: the state has seen no view");
    encoder_.forward(state.c, encoded_);
    decoder_.forward(encoded_, state.views, prediction, scratch_);
  }

  /// As LookAroundModel::backward_step: dh (batch, E) and dc (batch, L*E) carry the gradient for
  /// the state after this glimpse in and, on return, for the state before it (dc then has the
  /// earlier tokens' columns; dh is zero, since h is recomputed from the memory).
  void backward_step(const StepCache& c, const Tensor* d_prediction, const Tensor* d_logits,
                     const Tensor* d_value, Tensor& dh, Tensor& dc, Tensor* = nullptr) {
    if (!c.parts.keep_caches)
      throw std::logic_error(
          "MaskedCompletionModel::backward_step: the glimpse ran forward for inference "
          "(StepParts::keep_caches off) and kept nothing for backward");
    const Eigen::Index B = c.state.h.rows(), width = c.state.c.cols();
    const Eigen::Index L = width / hidden, earlier = width - tokens_per_view() * hidden;
    if (dh.size() == 0) dh = Tensor::Zero(B, hidden);
    if (dc.size() == 0) dc = Tensor::Zero(B, width);
    if (dh.rows() != B || dh.cols() != hidden || dc.rows() != B || dc.cols() != width)
      throw std::invalid_argument("MaskedCompletionModel::backward_step: dh must be (" +
                                  std::to_string(B) + ", " + std::to_string(hidden) + ") and dc (" +
                                  std::to_string(B) + ", " + std::to_string(width) +
                                  "), the state after this glimpse");
    dh_total_ = dh;
    g_in_.setZero(B, act_width(options_));
    bool any_head = false;
    if (d_logits && c.parts.act) {
      g_out_ = *d_logits;
      scale_logit_gradient(options_, g_out_);
      act_.backward(g_out_, &g_head_, c.act);
      g_in_ += g_head_;
      any_head = true;
    }
    if (d_value && c.parts.critic) {
      critic_.backward(*d_value, &g_head_, c.critic);
      g_in_ += g_head_;
      any_head = true;
    }
    if (any_head && !options_.detach_policy_input) dh_total_ += g_in_.leftCols(hidden);
    // h is the mean of the L encoded tokens.
    g_z_.resize(B, width);
    for (Eigen::Index j = 0; j < L; ++j)
      g_z_.middleCols(j * hidden, hidden) = dh_total_ / static_cast<S>(L);
    if (c.d_encoded.size() > 0) {
      g_z_ += c.d_encoded;
    } else if (d_prediction && c.parts.decode) {
      decoder_.backward(*d_prediction, g_dec_, c.decode);
      g_z_ += g_dec_;
    }
    encoder_.backward(g_z_, g_x_, c.encoder);
    g_x_ += dc;
    if (!frozen(Part::sense)) {
      if (!c.sense_cached)
        throw std::logic_error(
            "MaskedCompletionModel::backward_step: SENSE was frozen when this glimpse ran "
            "forward, so it kept no caches; unfreeze it before the forward pass");
      patch_.backward(g_x_.rightCols(width - earlier), nullptr, c.sense);
    }
    dc = g_x_.leftCols(earlier);
    dh.setZero(B, hidden);
  }

  /// DECODE's backward for this glimpse alone, right after its step (training's eager decoder):
  /// its gradient for the encoded tokens is kept in c.d_encoded, which backward_step adds.
  void backward_decoder(StepCache& c, const Tensor& d_prediction) {
    if (!c.parts.decode || !c.parts.keep_caches)
      throw std::logic_error(
          "MaskedCompletionModel::backward_decoder: the step did not decode with caches");
    decoder_.backward(d_prediction, c.d_encoded, c.decode);
  }

  void encode_panorama(const Tensor&, Panorama&) { refuse_panorama(); }
  void backward_panorama(const Panorama&, const Tensor&) { refuse_panorama(); }

  /// Named "sense.proj.*", "encoder.*", "act.*", "critic.*", "decoder.*".
  nn::ParameterList<S> parameters() {
    nn::ParameterList<S> p;
    for (Part part :
         {Part::sense, Part::fuse, Part::aggregate, Part::act, Part::critic, Part::decode})
      nn::append_parameters(p, parameters(part));
    return p;
  }
  nn::ParameterList<S> parameters(Part part) {
    switch (part) {
      case Part::sense:
        return patch_.parameters();
      case Part::fuse:
        return {};
      case Part::aggregate:
        return encoder_.parameters();
      case Part::act:
        return act_.parameters();
      case Part::critic:
        return critic_.parameters();
      case Part::decode:
        return decoder_.parameters();
    }
    return {};
  }
  /// The heads' BatchNorm running statistics.
  nn::ParameterList<S> buffers() {
    nn::ParameterList<S> b = act_.buffers();
    nn::append_parameters(b, critic_.buffers());
    return b;
  }
  nn::ParameterList<S> buffers(Part part) {
    if (part == Part::act) return act_.buffers();
    if (part == Part::critic) return critic_.buffers();
    return {};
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
  static MaskedCompletionOptions checked(MaskedCompletionOptions a) {
    if (a.patch == 0) a.patch = G::height / 2;
    const std::string who = "MaskedCompletionModel: ";
    if (a.patch <= 0 || G::height % a.patch != 0 || G::width % a.patch != 0)
      throw std::invalid_argument(who + "patch " + std::to_string(a.patch) +
                                  " must divide the view size " + std::to_string(G::height));
    if (a.depth < 1 || a.decoder_depth < 1)
      throw std::invalid_argument(who + "the encoder and the decoder need at least one block");
    if (a.decoder_embed <= 0 || a.decoder_embed % 8 != 0)
      throw std::invalid_argument(who + "decoder_embed " + std::to_string(a.decoder_embed) +
                                  " must be a positive multiple of 8 (four sin-cos coordinates)");
    return a;
  }
  [[noreturn]] static void refuse_panorama() {
    throw std::logic_error(
        "MaskedCompletionModel: the critic does not see the viewgrid "
        "(critic_full_observation is not supported)");
  }

  // The agent-frame view of item b's new glimpse.
  int view_of(Eigen::Index b, const Tensor& proprio, const State& prev) const {
    const int e = static_cast<int>(std::lround(static_cast<double>(proprio(b, 2))));
    int a = 0;
    if (proprio.cols() > proprio_features) {
      a = static_cast<int>(std::lround(static_cast<double>(proprio(b, 3))));
    } else if (prev.views.cols() > 0) {
      const int last =
          static_cast<int>(std::lround(static_cast<double>(prev.views(b, prev.views.cols() - 1))));
      const int d = static_cast<int>(std::lround(static_cast<double>(proprio(b, 1))));
      a = ((last % G::azimuths + d) % G::azimuths + G::azimuths) % G::azimuths;
    }
    if (e < 0 || e >= G::elevations || a < 0 || a >= G::azimuths)
      throw std::invalid_argument("MaskedCompletionModel::step: item " + std::to_string(b) +
                                  " is at view (" + std::to_string(e) + ", " + std::to_string(a) +
                                  "), outside the " + std::to_string(G::elevations) + "x" +
                                  std::to_string(G::azimuths) + " viewgrid");
    return G::view_index(e, a);
  }
  static void pool(const Tensor& z, Tensor& h) {
    const Eigen::Index L = z.cols() / hidden;
    h.setZero(z.rows(), hidden);
    for (Eigen::Index j = 0; j < L; ++j) h += z.middleCols(j * hidden, hidden);
    h /= static_cast<S>(L);
  }
  static void head(PolicyHead<S>& h, const Tensor& x, Tensor& y, typename PolicyHead<S>::Cache& c,
                   bool keep) {
    if (keep)
      h.forward(x, y, c);
    else
      h.forward(x, y);
  }
  void check_inputs(const Tensor& views, const Tensor& proprio, const State& prev) const {
    const std::string who = "MaskedCompletionModel::step: ";
    if (views.cols() != G::view_size)
      throw std::invalid_argument(who + "views have " + std::to_string(views.cols()) +
                                  " values, the geometry's view has " +
                                  std::to_string(G::view_size));
    if ((proprio.cols() != proprio_features && proprio.cols() != proprio_features + 1) ||
        proprio.rows() != views.rows())
      throw std::invalid_argument(who + "proprioception must be (batch, 3) or (batch, 4)");
    if (options_.act_on_azimuth && proprio.cols() != proprio_features + 1)
      throw std::invalid_argument(who +
                                  "ModelOptions::act_on_azimuth needs the azimuth, a "
                                  "(batch, 4) proprioception (rollout::proprio_tensor)");
    if (prev.c.rows() != views.rows() || prev.views.rows() != views.rows() ||
        prev.c.cols() != prev.views.cols() * tokens_per_view() * hidden)
      throw std::invalid_argument(who +
                                  "the previous state does not match the batch (use "
                                  "zero_state(batch) at the first glimpse)");
    if (!views.allFinite()) throw std::invalid_argument(who + "a view value is not finite");
  }

  ModelOptions options_;
  MaskedCompletionOptions arch_;
  nn::PatchEmbedding<S> patch_;
  MaeEncoder<S> encoder_;
  MaeDecoder<G, S> decoder_;
  PolicyHead<S> act_, critic_;
  Tensor position_;                           ///< (N*M*P, E), fixed
  typename MaeDecoder<G, S>::Cache scratch_;  ///< inference decoding's (the view scores need it)
  Tensor encoded_, dh_total_, g_in_, g_out_, g_head_, g_z_, g_dec_, g_x_;
};

}  // namespace lookaround::model
