// A test double of model::CompletionModel: a linear "model" whose state h is the running mean of
// its projected views, decoded, acted and valued linearly, with an exact backward. Small and
// unlike the 2019 network in every layer, so a consumer that runs it is generic, not just
// spelled so. With Scores, it also scores every view (model::HasViewScores).
#pragma once

#include <stdexcept>
#include <string>
#include <type_traits>

#include <lookaround/core/random.hpp>
#include <lookaround/geometry/action_space.hpp>
#include <lookaround/model/completion_model.hpp>
#include <lookaround/nn/tensor.hpp>

namespace lookaround::testing {

template <ViewgridGeometry G, ActionSpaceType A = paper_actions, class S = double,
          bool Scores = false>
class LinearCompletionModel {
 public:
  using geometry = G;
  using actions = A;
  using Scalar = S;
  using Tensor = nn::Tensor<S>;
  static constexpr int hidden = 6;
  struct State {
    Tensor h;  ///< (batch, hidden): the mean over the glimpses so far of views x W_sense^T
  };
  struct Panorama {};  ///< no asymmetric critic
  struct DecodeCache {
    Tensor h;  ///< the decoder's input
  };
  struct ViewScores {
    Tensor view_scores;  ///< (batch, N*M): the mean predicted value of each view
  };
  struct NoViewScores {};
  struct StepCache : std::conditional_t<Scores, ViewScores, NoViewScores> {
    State state;
    Tensor prediction, logits, value, dh_decoded;
    model::StepParts parts;
    DecodeCache decode;
    Tensor views;  ///< the glimpse's input, for SENSE's gradient
    int t = 0;
  };

  explicit LinearCompletionModel(model::ModelOptions o = {})
      : options_(o),
        sense_("sense.weight", hidden, G::view_size),
        act_("act.weight", A::size, hidden),
        critic_("critic.weight", 1, hidden),
        decode_w_("decode.weight", G::grid_size, hidden),
        decode_b_("decode.bias", 1, G::grid_size) {}

  const model::ModelOptions& options() const { return options_; }
  State zero_state(Eigen::Index batch) const { return {Tensor::Zero(batch, hidden)}; }

  void step(const Tensor& views, const Tensor& proprio, int t, const State& prev, StepCache& c,
            model::StepParts parts = {}, const Panorama* = nullptr) {
    if (views.cols() != G::view_size || proprio.rows() != views.rows())
      throw std::invalid_argument("LinearCompletionModel::step: wrong input shapes");
    c.parts = parts;
    c.t = t;
    c.dh_decoded.resize(0, 0);
    if (parts.keep_caches) c.views = views;
    const S a = static_cast<S>(t) / static_cast<S>(t + 1), b = S(1) / static_cast<S>(t + 1);
    c.state.h = a * prev.h + b * (views * sense_.value.transpose());
    if (parts.act) c.logits = c.state.h * act_.value.transpose();
    if (parts.critic) c.value = c.state.h * critic_.value.transpose();
    if (parts.decode) {
      c.decode.h = c.state.h;
      decode(c.state, c.prediction);
      if constexpr (Scores) {
        c.view_scores.resize(views.rows(), G::views);
        for (Eigen::Index r = 0; r < views.rows(); ++r)
          for (int v = 0; v < G::views; ++v)
            c.view_scores(r, v) =
                c.prediction.row(r).segment(v * G::view_size, G::view_size).mean();
      }
    }
  }

  void decode(const State& s, Tensor& prediction) const {
    prediction = (s.h * decode_w_.value.transpose()).rowwise() + decode_b_.value.row(0);
  }

  void backward_step(const StepCache& c, const Tensor* d_prediction, const Tensor* d_logits,
                     const Tensor* d_value, Tensor& dh, Tensor& dc, Tensor* = nullptr) {
    if (!c.parts.keep_caches)
      throw std::logic_error("LinearCompletionModel::backward_step: no caches kept");
    const Eigen::Index batch = c.state.h.rows();
    if (dh.size() == 0) dh = Tensor::Zero(batch, hidden);
    if (dc.size() == 0) dc = Tensor::Zero(batch, hidden);  // no cell state: stays zero
    Tensor g = dh;
    if (c.dh_decoded.size() > 0) {
      g += c.dh_decoded;
    } else if (d_prediction && c.parts.decode) {
      Tensor gd;
      decoder_gradient(c, *d_prediction, gd);
      g += gd;
    }
    if (d_logits && c.parts.act) {
      act_.grad += d_logits->transpose() * c.state.h;
      g += *d_logits * act_.value;
    }
    if (d_value && c.parts.critic) {
      critic_.grad += d_value->transpose() * c.state.h;
      g += *d_value * critic_.value;
    }
    const S a = static_cast<S>(c.t) / static_cast<S>(c.t + 1);
    const S b = S(1) / static_cast<S>(c.t + 1);
    if (!sense_.frozen) sense_.grad += b * (g.transpose() * c.views);
    dh = a * g;
  }

  void backward_decoder(StepCache& c, const Tensor& d_prediction) {
    if (!c.parts.decode)
      throw std::logic_error("LinearCompletionModel::backward_decoder: the step did not decode");
    decoder_gradient(c, d_prediction, c.dh_decoded);
  }

  void encode_panorama(const Tensor&, Panorama&) {
    throw std::logic_error("LinearCompletionModel: no asymmetric critic");
  }
  void backward_panorama(const Panorama&, const Tensor&) {}

  nn::ParameterList<S> parameters() { return {&sense_, &act_, &critic_, &decode_w_, &decode_b_}; }
  nn::ParameterList<S> parameters(model::Part part) {
    switch (part) {
      case model::Part::sense:
        return {&sense_};
      case model::Part::act:
        return {&act_};
      case model::Part::critic:
        return {&critic_};
      case model::Part::decode:
        return {&decode_w_, &decode_b_};
      default:
        return {};
    }
  }
  nn::ParameterList<S> buffers() { return {}; }
  void set_frozen(model::Part part, bool on) {
    for (auto* p : parameters(part)) p->frozen = on;
  }
  bool frozen(model::Part part) {
    for (auto* p : parameters(part))
      if (!p->frozen) return false;
    return true;
  }
  void set_training(bool on) { training_ = on; }
  bool training() const { return training_; }
  void reset_parameters(Rng& rng) {
    for (auto* p : parameters())
      for (Eigen::Index k = 0; k < p->value.size(); ++k)
        p->value.data()[k] = static_cast<S>(0.3 * normal01(rng));
  }
  void reset_memory(double, Rng&) {}  // a running mean has no memory gates

 private:
  void decoder_gradient(const StepCache& c, const Tensor& d_prediction, Tensor& g) {
    decode_w_.grad += d_prediction.transpose() * c.decode.h;
    decode_b_.grad += d_prediction.colwise().sum();
    g = d_prediction * decode_w_.value;
  }

  model::ModelOptions options_;
  nn::Parameter<S> sense_, act_, critic_, decode_w_, decode_b_;
  bool training_ = true;
};

}  // namespace lookaround::testing
