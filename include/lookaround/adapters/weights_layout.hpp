// WeightsLayout: what the names and shapes of a file's tensors say about the published network
// they hold (wrapper prefix, LSTM name, time input of ACT and the critic, decoder input, geometry),
// and the PyTorch shape of each of a LookAroundModel's tensors. Part of lookaround::safetensors.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "lookaround/geometry/action_space.hpp"
#include "lookaround/geometry/geometry.hpp"

namespace lookaround::adapters {

using TensorShapes = std::map<std::string, std::vector<std::uint64_t>>;

/// The shape of a tensor as a string, "[128, 260]".
inline std::string shape_string(const std::vector<std::uint64_t>& shape) {
  std::string s = "[";
  for (std::size_t k = 0; k < shape.size(); ++k) s += (k ? ", " : "") + std::to_string(shape[k]);
  return s + "]";
}

/// What a file's tensor names and shapes say about the network they hold.
struct WeightsLayout {
  std::string prefix;              ///< a wrapper prefix on the names ("module."), empty if none
  std::string lstm = "aggregate";  ///< the LSTM's module name: "aggregate" or "lstm"
  int channels = 0;                ///< C, from sense_im.0.weight
  int view_size = 0;               ///< H = W, from the number of SENSE convolutions
  int maps = 0;                    ///< N*M*C, the last up-convolution's output channels
  int actions = 0;                 ///< A, from ACT's last Linear
  int act_inputs = 0;     ///< 260 with the time input, 259 without, 261 with the azimuth too
  int critic_inputs = 0;  ///< as act_inputs; 0 when the file has no critic
  std::optional<bool> normalize_decoder_input;  ///< from __metadata__, when recorded
  /// BatchNorm layers (by their running_mean) without a num_batches_tracked: a state dict of
  /// torch < 0.4.1, as the published code's (torch 0.3.1) writes. Imported with the counter 0.
  std::vector<std::string> counterless;
  /// __metadata__ published.layout, which tools/weights/convert_published.py records when it
  /// folded visual-exploration's extra BatchNorms into the Linears.
  std::string published_layout;

  /// True for a prefix made of wrappers that add nothing to the names' meaning:
  /// nn.DataParallel's / DistributedDataParallel's "module." and torch.compile's "_orig_mod.".
  static bool is_wrapper(std::string p) {
    if (p.empty()) return false;
    while (!p.empty()) {
      if (p.starts_with("module."))
        p = p.substr(7);
      else if (p.starts_with("_orig_mod."))
        p = p.substr(10);
      else
        return false;
    }
    return true;
  }

  /// One line per variant: which published network this is.
  std::vector<std::string> notes() const {
    std::vector<std::string> n;
    if (!prefix.empty())
      n.push_back("names carry the prefix '" + prefix + "'" +
                  (is_wrapper(prefix) ? std::string(" (nn.DataParallel / torch.compile): stripped")
                                      : std::string()));
    if (!published_layout.empty())
      n.push_back("converted from " + published_layout +
                  " (published.layout): the same function in evaluation, sidekicks' layout");
    if (!counterless.empty()) {
      std::string layers;
      for (const auto& c : counterless) layers += (layers.empty() ? "" : ", ") + c;
      n.push_back("BatchNorm step counters absent (" + layers +
                  "; a torch < 0.4.1 state dict, as the published code's torch 0.3.1 writes): "
                  "num_batches_tracked set to 0, as PyTorch's load_state_dict does");
    }
    n.push_back("LSTM named '" + lstm + ".*'" +
                (lstm == "aggregate" ? std::string(" (published)") : ", mapped to 'aggregate.*'"));
    auto head = [&](const char* name, int inputs) {
      if (inputs == 517)
        n.push_back(std::string(name) + " seeing the viewgrid (" + name +
                    ".0.weight 128x517, published critic_full_obs): "
                    "ModelOptions::critic_full_observation");
      else if (inputs == 261)
        n.push_back(std::string(name) + " with the azimuth and time inputs (" + name +
                    ".0.weight 128x261, published actOnAzim): ModelOptions::act_on_azimuth");
      else if (inputs == 260)
        n.push_back(std::string(name) + " with the time input (" + name + ".0.weight 128x260)");
      else if (inputs == 259)
        n.push_back(std::string(name) + " without the time input (" + name +
                    ".0.weight 128x259): mapped with a zero weight for t");
      else if (inputs == 0)
        n.push_back(std::string(name) + ": none in the file (published baselineType 'average')" +
                    (std::string(name) == "critic"
                         ? ": initialised as a new model's; deployment never computes it"
                         : ""));
      else
        n.push_back(std::string(name) + ": " + std::to_string(inputs) + " inputs (unsupported)");
    };
    head("act", act_inputs);
    head("critic", critic_inputs);
    if (!normalize_decoder_input)
      n.push_back(
          "decoder input not recorded (__metadata__ normalize_decoder_input): the model's setting "
          "is kept");
    else
      n.push_back(*normalize_decoder_input ? "decoder on the L1-normalised h (published)"
                                           : "decoder on h (normalize_decoder_input = false)");
    return n;
  }
  std::string describe_geometry() const {
    return std::to_string(channels) + "-channel " + std::to_string(view_size) + "x" +
           std::to_string(view_size) + " views, " + std::to_string(maps) +
           " decoder maps (N*M*C), " + std::to_string(actions) + " actions";
  }
  template <class G, class A>
  bool fits() const {
    return channels == G::channels && view_size == G::height && maps == G::views * G::channels &&
           actions == A::size;
  }
  /// The library's named geometries and action spaces this file fits.
  std::vector<std::string> known_fits() const {
    std::vector<std::string> out;
    auto try_one = [&]<class G>(const char* name) {
      if (fits<G, paper_actions>()) out.push_back(std::string(name) + " (paper_actions, 5x5)");
      if (fits<G, published_code_actions>())
        out.push_back(std::string(name) + " (published_code_actions, 3x5)");
    };
    try_one.template operator()<sun360>("sun360");
    try_one.template operator()<modelnet>("modelnet");
    try_one.template operator()<sun360_16>("sun360_16");
    try_one.template operator()<modelnet_16>("modelnet_16");
    return out;
  }
};

namespace detail {
inline int dim_or_zero(const TensorShapes& s, const std::string& name, std::size_t rank,
                       std::size_t k) {
  auto it = s.find(name);
  if (it == s.end() || it->second.size() != rank) return 0;
  return static_cast<int>(std::min<std::uint64_t>(it->second[k], 1u << 30));
}
}  // namespace detail

/// Reads the layout from a file's tensor shapes and metadata; fields it cannot find stay 0.
inline WeightsLayout detect_layout(const TensorShapes& shapes,
                                   const std::map<std::string, std::string>& metadata) {
  WeightsLayout l;
  const std::string anchor = "sense_im.0.weight";
  if (!shapes.count(anchor))
    for (const auto& [name, shape] : shapes)
      if (name.size() > anchor.size() && name.ends_with("." + anchor)) {
        l.prefix = name.substr(0, name.size() - anchor.size());
        break;
      }
  const std::string& p = l.prefix;
  if (shapes.count(p + "lstm.weight_ih_l0") && !shapes.count(p + "aggregate.weight_ih_l0"))
    l.lstm = "lstm";
  l.channels = detail::dim_or_zero(shapes, p + anchor, 4, 1);
  int convs = 0;
  while (shapes.count(p + "sense_im." + std::to_string(3 * convs) + ".weight") &&
         shapes.at(p + "sense_im." + std::to_string(3 * convs) + ".weight").size() == 4)
    ++convs;
  l.view_size = convs > 0 && convs < 12 ? 4 << convs : 0;
  int ups = 0;
  while (shapes.count(p + "decode." + std::to_string(4 + 2 * ups) + ".weight")) ++ups;
  if (ups > 0)
    l.maps =
        detail::dim_or_zero(shapes, p + "decode." + std::to_string(2 + 2 * ups) + ".weight", 4, 1);
  l.actions = detail::dim_or_zero(shapes, p + "act.5.weight", 2, 0);
  l.act_inputs = detail::dim_or_zero(shapes, p + "act.0.weight", 2, 1);
  l.critic_inputs = detail::dim_or_zero(shapes, p + "critic.0.weight", 2, 1);
  if (auto it = metadata.find("normalize_decoder_input"); it != metadata.end())
    l.normalize_decoder_input = it->second == "true" || it->second == "1";
  if (auto it = metadata.find("published.layout"); it != metadata.end())
    l.published_layout = it->second;
  for (const auto& [name, shape] : shapes)
    if (name.starts_with(p) && name.ends_with(".running_mean")) {
      const std::string layer = name.substr(p.size(), name.size() - p.size() - 13);
      if (!shapes.count(p + layer + ".num_batches_tracked")) l.counterless.push_back(layer);
    }
  return l;
}

/// The PyTorch shape of one of a LookAroundModel<G>'s tensors, stored (rows, cols) here: 5x5
/// convolutions of SENSE (sense_im.3k) and DECODE (decode.4+2k) are 4-D, vectors 1-D, the
/// BatchNorm step counter a scalar, the rest (out, in). `is_vector`: a bias or BatchNorm tensor.
template <class G>
std::vector<std::uint64_t> published_shape(const std::string& name, long rows, long cols,
                                           bool is_vector) {
  const auto r = static_cast<std::uint64_t>(rows), c = static_cast<std::uint64_t>(cols);
  if (name.ends_with(".num_batches_tracked")) return {};
  if (is_vector) return {c};
  for (int k = 0; k < G::scale_steps; ++k)
    if (name == "sense_im." + std::to_string(3 * k) + ".weight" ||
        name == "decode." + std::to_string(4 + 2 * k) + ".weight")
      return {r, c / 25, 5, 5};
  return {r, c};
}

}  // namespace lookaround::adapters
