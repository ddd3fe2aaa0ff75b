// The masked completion model's weights in and out of the checkpoint format (checkpoint.hpp), as
// model_io.hpp does for the 2019 model: marked as this model's, with its architecture, so that
// neither model loads the other's file.
#pragma once

#include <array>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lookaround/model/masked_completion_model.hpp"
#include "lookaround/model/model_io.hpp"

namespace lookaround::model {

/// The architecture's sizes as metadata, in a fixed order.
inline std::vector<std::pair<std::string, int>> masked_completion_sizes(
    const MaskedCompletionOptions& a) {
  return {{"mae.depth", a.depth},
          {"mae.heads", a.heads},
          {"mae.decoder_embed", a.decoder_embed},
          {"mae.decoder_depth", a.decoder_depth},
          {"mae.decoder_heads", a.decoder_heads},
          {"mae.mlp_ratio", a.mlp_ratio},
          {"mae.patch", a.patch}};
}

/// The model's parameters and buffers, with meta "model" = "masked_completion", its sizes and
/// its ModelOptions variant (store_variant).
template <ViewgridGeometry G, ActionSpaceType A, class S>
Checkpoint<S> weights_checkpoint(const MaskedCompletionModel<G, A, S>& model) {
  Checkpoint<S> ck;
  ck.shape = checkpoint_shape<G, A, S>();
  ck.meta[model_kind_key] = masked_completion_kind;
  for (const auto& [key, value] : masked_completion_sizes(model.architecture()))
    ck.meta[key] = std::to_string(value);
  store_variant(model.options(), ck);
  auto& m = const_cast<MaskedCompletionModel<G, A, S>&>(model);  // the lists are read only
  store_tensors(m.parameters(), ck);
  store_tensors(m.buffers(), ck);
  return ck;
}

/// Loads a checkpoint written for this model, geometry, actions and architecture; a 2019
/// LookAroundModel's checkpoint (no "model" entry) or other sizes are refused by name.
template <ViewgridGeometry G, ActionSpaceType A, class S>
Checkpoint<S> load_weights(MaskedCompletionModel<G, A, S>& model,
                           const std::filesystem::path& path) {
  auto ck = load_checkpoint<S>(path, checkpoint_shape<G, A, S>());
  const std::string where = "checkpoint " + path.string();
  const auto kind = ck.meta.find(model_kind_key);
  if (kind == ck.meta.end() || kind->second != masked_completion_kind)
    throw std::runtime_error(where + " holds " +
                             (kind == ck.meta.end() ? std::string("a 2019 LookAroundModel's")
                                                    : "a '" + kind->second + "' model's") +
                             " weights, not a MaskedCompletionModel's");
  for (const auto& [key, value] : masked_completion_sizes(model.architecture())) {
    const auto it = ck.meta.find(key);
    const std::string made = it == ck.meta.end() ? "none" : it->second;
    if (made != std::to_string(value))
      throw std::runtime_error(where + ": made with " + key + " = " + made + ", the model has " +
                               std::to_string(value));
  }
  check_variant(model.options(), ck, where);
  restore_tensors(model.parameters(), ck);
  restore_tensors(model.buffers(), ck);
  return ck;
}

/// Writes the model's parameters and buffers (and `mean` when given) to `path`.
template <ViewgridGeometry G, ActionSpaceType A, class S, std::size_t C = G::channels>
void save_weights(const std::filesystem::path& path, const MaskedCompletionModel<G, A, S>& model,
                  const std::array<double, C>* mean = nullptr) {
  auto ck = weights_checkpoint(model);
  if (mean) store_mean(*mean, ck);
  save_checkpoint(path, ck);
}

}  // namespace lookaround::model
