// Pix2Pix: a U-Net generator and a PatchGAN discriminator trained together with the pix2pix
// objective (Isola et al. 2017): D minimises (BCE(D(x, y), 1) + BCE(D(x, G(x)), 0)) / 2, G
// minimises BCE(D(x, G(x)), 1) + lambda * L1(G(x), y), each with its own Adam (lr 2e-4,
// beta1 0.5). Inputs and targets are rows of C x H x W images in [-1, 1].
#pragma once

#include <cstdint>
#include <functional>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/core/random.hpp"
#include "lookaround/optim/adam.hpp"
#include "lookaround/refine/patch_discriminator.hpp"
#include "lookaround/refine/pix2pix_loss.hpp"
#include "lookaround/refine/unet_generator.hpp"

namespace lookaround::refine {

/// What a pix2pix model looks like and how it trains.
struct Pix2PixOptions {
  int channels = 3;  ///< of input and target alike
  int height = 128;
  int width = 256;
  int generator_depth = 5;
  int generator_filters = 8;
  int dropout_blocks = 2;
  int discriminator_layers = 3;
  int discriminator_filters = 8;
  double lambda = 100.0;  ///< weight of the L1 term (pix2pix: 100)
  double lr = 2e-4;
  double beta1 = 0.5;
  int batch = 1;  ///< pix2pix: 1
  std::uint64_t seed = 0;
};

/// One step's (or an epoch's mean) losses.
struct Pix2PixLosses {
  double d = 0;      ///< the discriminator's loss
  double g_gan = 0;  ///< the generator's adversarial term
  double g_l1 = 0;   ///< the generator's L1 term (before lambda)
};

/// The pix2pix model and its training.
template <class S>
class Pix2Pix {
 public:
  using Scalar = S;

  explicit Pix2Pix(const Pix2PixOptions& o)
      : o_(o),
        g_(unet_options(o)),
        d_(patch_options(o)),
        opt_g_(g_.parameters(), o.lr, o.beta1, 0.999),
        opt_d_(d_.parameters(), o.lr, o.beta1, 0.999),
        shuffle_(o.seed ^ 0x9e3779b97f4a7c15ULL) {
    if (!(o.lambda >= 0)) throw std::invalid_argument("Pix2Pix: lambda must be >= 0");
    if (o.batch < 1) throw std::invalid_argument("Pix2Pix: batch must be >= 1");
  }
  // The optimisers hold pointers into the networks: the model stays where it was built.
  Pix2Pix(const Pix2Pix&) = delete;
  Pix2Pix& operator=(const Pix2Pix&) = delete;

  const Pix2PixOptions& options() const { return o_; }
  UNetGenerator<S>& generator() { return g_; }
  PatchDiscriminator<S>& discriminator() { return d_; }
  Eigen::Index features() const { return g_.in_features(); }

  /// One pix2pix update on a batch: D first (on G's output, detached), then G against the
  /// updated D. Returns the losses as they were computed.
  Pix2PixLosses step(const nn::Tensor<S>& input, const nn::Tensor<S>& target) {
    check(input, "input");
    check(target, "target");
    if (input.rows() != target.rows())
      throw std::invalid_argument("Pix2Pix: " + std::to_string(input.rows()) + " inputs but " +
                                  std::to_string(target.rows()) + " targets");
    Pix2PixLosses out;
    g_.set_training(true);
    typename UNetGenerator<S>::Cache gc;
    nn::Tensor<S> fake;
    g_.forward(input, fake, gc);
    // Discriminator.
    for (auto* p : d_.parameters()) p->zero_grad();
    nn::Tensor<S> pair, logits, dlogits;
    typename PatchDiscriminator<S>::Cache dc;
    concat(input, target, pair);
    d_.forward(pair, logits, dc);
    out.d += 0.5 * bce_with_logits(logits, 1.0, &dlogits);
    dlogits *= S(0.5);
    d_.backward(dlogits, nullptr, dc);
    concat(input, fake, pair);
    d_.forward(pair, logits, dc);
    out.d += 0.5 * bce_with_logits(logits, 0.0, &dlogits);
    dlogits *= S(0.5);
    d_.backward(dlogits, nullptr, dc);
    opt_d_.step();
    // Generator: its gradient flows through the (updated) discriminator into the fake half.
    for (auto* p : g_.parameters()) p->zero_grad();
    d_.forward(pair, logits, dc);
    out.g_gan = bce_with_logits(logits, 1.0, &dlogits);
    nn::Tensor<S> dpair, dfake;
    d_.backward(dlogits, &dpair, dc);
    out.g_l1 = l1_loss(fake, target, &dfake);
    dfake *= static_cast<S>(o_.lambda);
    dfake += dpair.rightCols(fake.cols());
    g_.backward(dfake, nullptr, gc);
    opt_g_.step();
    return out;
  }

  /// One pass over (inputs, targets) in batches of options().batch, in an order shuffled by the
  /// model's own generator; returns the mean losses. `progress` (when set) hears each step.
  Pix2PixLosses epoch(const nn::Tensor<S>& inputs, const nn::Tensor<S>& targets,
                      const std::function<void(std::size_t, const Pix2PixLosses&)>& progress = {}) {
    check(inputs, "input");
    check(targets, "target");
    if (inputs.rows() != targets.rows() || inputs.rows() == 0)
      throw std::invalid_argument("Pix2Pix: " + std::to_string(inputs.rows()) + " inputs and " +
                                  std::to_string(targets.rows()) + " targets");
    std::vector<Eigen::Index> order(static_cast<std::size_t>(inputs.rows()));
    std::iota(order.begin(), order.end(), Eigen::Index{0});
    for (std::size_t i = order.size(); i > 1; --i)
      std::swap(order[i - 1], order[uniform_index(shuffle_, i)]);
    Pix2PixLosses mean;
    std::size_t steps = 0;
    nn::Tensor<S> x, y;
    for (std::size_t at = 0; at < order.size(); at += static_cast<std::size_t>(o_.batch)) {
      const std::size_t n = std::min(order.size() - at, static_cast<std::size_t>(o_.batch));
      x.resize(static_cast<Eigen::Index>(n), inputs.cols());
      y.resize(static_cast<Eigen::Index>(n), targets.cols());
      for (std::size_t b = 0; b < n; ++b) {
        x.row(static_cast<Eigen::Index>(b)) = inputs.row(order[at + b]);
        y.row(static_cast<Eigen::Index>(b)) = targets.row(order[at + b]);
      }
      const Pix2PixLosses l = step(x, y);
      mean.d += l.d;
      mean.g_gan += l.g_gan;
      mean.g_l1 += l.g_l1;
      ++steps;
      if (progress) progress(steps, l);
    }
    mean.d /= static_cast<double>(steps);
    mean.g_gan /= static_cast<double>(steps);
    mean.g_l1 /= static_cast<double>(steps);
    return mean;
  }

  /// The generator's output for each row (evaluation mode: no dropout).
  nn::Tensor<S> refine(const nn::Tensor<S>& input) {
    check(input, "input");
    g_.set_training(false);
    nn::Tensor<S> out(input.rows(), input.cols()), x, y;
    for (Eigen::Index b = 0; b < input.rows(); ++b) {
      x = input.row(b);
      g_.forward(x, y);
      out.row(b) = y.row(0);
    }
    return out;
  }

 private:
  static UNetOptions unet_options(const Pix2PixOptions& o) {
    UNetOptions u;
    u.in_channels = u.out_channels = o.channels;
    u.height = o.height;
    u.width = o.width;
    u.depth = o.generator_depth;
    u.filters = o.generator_filters;
    u.dropout_blocks = o.dropout_blocks;
    u.seed = o.seed;
    return u;
  }
  static PatchOptions patch_options(const Pix2PixOptions& o) {
    PatchOptions p;
    p.in_channels = 2 * o.channels;
    p.height = o.height;
    p.width = o.width;
    p.layers = o.discriminator_layers;
    p.filters = o.discriminator_filters;
    p.seed = o.seed + 1;
    return p;
  }
  void check(const nn::Tensor<S>& t, const char* what) const {
    nn::check_input_features(std::string("Pix2Pix ") + what, t, g_.in_features(),
                             nn::chw(o_.channels, o_.height, o_.width));
    if (!t.allFinite())
      throw std::invalid_argument(std::string("Pix2Pix: a non-finite ") + what + " value");
  }
  static void concat(const nn::Tensor<S>& a, const nn::Tensor<S>& b, nn::Tensor<S>& out) {
    out.resize(a.rows(), a.cols() + b.cols());
    out.leftCols(a.cols()) = a;
    out.rightCols(b.cols()) = b;
  }
  Pix2PixOptions o_;
  UNetGenerator<S> g_;
  PatchDiscriminator<S> d_;
  optim::Adam<S> opt_g_, opt_d_;
  Rng shuffle_;
};

}  // namespace lookaround::refine
