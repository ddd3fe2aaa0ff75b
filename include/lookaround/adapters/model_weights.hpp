// A LookAroundModel's weights in and out of safetensors under the published PyTorch names and
// shapes, native checkpoints <-> safetensors, and one loader that takes either file by its content.
// Part of lookaround::safetensors (needs nlohmann_json).
#pragma once

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "lookaround/adapters/safetensors.hpp"
#include "lookaround/adapters/weights_layout.hpp"
#include "lookaround/model/checkpoint.hpp"
#include "lookaround/model/look_around_model.hpp"
#include "lookaround/training/model_state.hpp"

namespace lookaround::adapters {

struct WeightsOptions {
  std::string strip_prefix;  ///< removed from every file name first ("module.")
};

/// What a load did: the file's format, one line per variant it mapped, and its metadata.
struct LoadedWeights {
  std::string format;  ///< "safetensors" or "lookaround checkpoint"
  std::vector<std::string> notes;
  std::map<std::string, std::string> metadata;
};

namespace detail {
inline TensorShapes shapes_of(const SafetensorsView& v, const std::string& strip = "") {
  TensorShapes s;
  for (const auto& t : v.tensors)
    s[strip.empty() || !t.name.starts_with(strip) ? t.name : t.name.substr(strip.size())] = t.shape;
  return s;
}

template <class M>
std::set<std::string> vector_names(M& model) {
  // Biases and BatchNorm tensors are 1-D in PyTorch; a BatchNorm weight is one whose layer
  // has running statistics.
  std::set<std::string> out, bn_layers;
  for (auto* b : model.buffers())
    if (b->name.ends_with(".running_mean"))
      bn_layers.insert(b->name.substr(0, b->name.size() - 13));
  auto all = model.parameters();
  nn::append_parameters(all, model.buffers());
  for (auto* p : all) {
    const auto dot = p->name.rfind('.');
    const std::string layer = p->name.substr(0, dot), field = p->name.substr(dot + 1);
    if (field.starts_with("bias") || (bn_layers.count(layer) && field != "num_batches_tracked"))
      out.insert(p->name);
  }
  return out;
}

inline std::string did_you_mean(const std::string& missing, const TensorShapes& file) {
  for (const auto& [name, shape] : file)
    if (name.size() > missing.size() && name.ends_with(missing))
      return " (the file has '" + name + "': did you mean to strip the prefix '" +
             name.substr(0, name.size() - missing.size()) + "'?)";
  return "";
}
}  // namespace detail

/// The layout of a parsed safetensors buffer, after `strip_prefix`.
inline WeightsLayout layout_of(const SafetensorsView& v, const WeightsOptions& o = {}) {
  return detect_layout(detail::shapes_of(v, o.strip_prefix), v.metadata);
}

/// Model options that build the network the file holds (its decoder input when recorded; the
/// azimuth input of a 128x261 ACT; the full-observation critic of a 128x517 one).
inline model::ModelOptions options_for(const WeightsLayout& l, model::ModelOptions base = {}) {
  if (l.normalize_decoder_input) base.normalize_decoder_input = *l.normalize_decoder_input;
  if (l.act_inputs == 261) base.act_on_azimuth = true;
  if (l.critic_inputs == 517) base.critic_full_observation = true;
  return base;
}

/// Copies a safetensors buffer's tensors into `model`; every problem is named: a missing or
/// unexpected tensor (with a "did you mean" for a wrapper prefix), another shape, a dtype that is
/// not a float, another geometry or decoder input. Returns the variant lines.
template <ViewgridGeometry G, ActionSpaceType A, class S>
std::vector<std::string> load_safetensors_into(model::LookAroundModel<G, A, S>& model,
                                               const SafetensorsView& v,
                                               const WeightsOptions& o = {}) {
  // A wrapper prefix on every name ("module." of nn.DataParallel) is stripped unasked.
  const std::string found = o.strip_prefix.empty() ? layout_of(v).prefix : std::string();
  const std::string strip = WeightsLayout::is_wrapper(found) ? found : o.strip_prefix;
  const TensorShapes shapes = detail::shapes_of(v, strip);
  WeightsLayout l = detect_layout(shapes, v.metadata);
  if (strip != o.strip_prefix) l.prefix = strip;
  auto fail = [](const std::string& what) { throw SafetensorsError("weights: " + what); };
  if (l.channels && l.view_size && l.maps && l.actions && !l.template fits<G, A>()) {
    WeightsLayout want;
    want.channels = G::channels, want.view_size = G::height, want.maps = G::views * G::channels;
    want.actions = A::size;
    const auto fits = l.known_fits();
    std::string hint;
    for (const auto& f : fits) hint += (hint.empty() ? "; it fits " : ", ") + f;
    fail("wrong geometry: the file holds a network for " + l.describe_geometry() +
         ", the model is for " + want.describe_geometry() + hint);
  }
  if (l.normalize_decoder_input &&
      *l.normalize_decoder_input != model.options().normalize_decoder_input)
    fail(std::string("wrong variant: the file's decoder reads ") +
         (*l.normalize_decoder_input ? "the L1-normalised h" : "h") +
         ", the model's does not; build it with ModelOptions::normalize_decoder_input = " +
         (*l.normalize_decoder_input ? "true" : "false") + " (adapters::options_for)");
  auto file_name = [&](const std::string& ours) {
    std::string n = ours;
    if (l.lstm == "lstm" && n.starts_with("aggregate.")) n = "lstm." + n.substr(10);
    return strip + n;
  };
  const std::set<std::string> vectors = detail::vector_names(model);
  auto all = model.parameters();
  nn::append_parameters(all, model.buffers());
  // No critic at all: the published default (baselineType 'average') trains none. Deployment
  // never computes it; training would start it afresh, so it is initialised as a new model's.
  const bool no_critic = std::none_of(shapes.begin(), shapes.end(), [](const auto& s) {
    return s.first.starts_with("critic.") || s.first.starts_with("critic_fuse.");
  });
  std::vector<nn::Parameter<S>*> fresh_all;
  std::optional<model::LookAroundModel<G, A, S>> fresh;  // made when first needed
  std::set<std::string> used;
  std::vector<float> buffer;
  for (std::size_t k = 0; k < all.size(); ++k) {
    auto* p = all[k];
    if (no_critic && (p->name.starts_with("critic.") || p->name.starts_with("critic_fuse."))) {
      if (!fresh) {
        fresh.emplace(model.options());
        Rng rng(1);
        fresh->reset_parameters(rng);
        fresh_all = fresh->parameters();
        nn::append_parameters(fresh_all, fresh->buffers());
      }
      p->value = fresh_all[k]->value;
      continue;
    }
    const std::string fname = file_name(p->name);
    const SafetensorsTensor* t = v.find(fname);
    const bool counter = p->name.ends_with(".num_batches_tracked");
    if (!t && counter) {  // torch < 0.4.1 (the published code's): counted from 0, as PyTorch does
      p->value.setZero();
      continue;
    }
    if (!t) fail("missing tensor '" + fname + "'" + detail::did_you_mean(p->name, shapes));
    used.insert(fname);
    if (!counter && t->dtype != "F32" && t->dtype != "F16" && t->dtype != "BF16" &&
        t->dtype != "F64")
      fail("tensor '" + fname + "' has dtype " + t->dtype + ", expected a float (F32, F16, BF16)");
    if (counter && t->dtype != "I64" && t->dtype != "F32")
      fail("tensor '" + fname + "' has dtype " + t->dtype + ", expected I64");
    const auto want =
        published_shape<G>(p->name, p->value.rows(), p->value.cols(), vectors.count(p->name) > 0);
    const bool head0 = p->name == "act.0.weight" || p->name == "critic.0.weight";
    const bool no_time = head0 && t->shape == std::vector<std::uint64_t>{want[0], want[1] - 1};
    if (t->shape != want && !no_time && !(counter && t->elements == 1))
      fail("tensor '" + fname + "' is " + t->shape_string() + ", the model's is " +
           shape_string(want));
    buffer.resize(t->elements);
    safetensors_to_float(*t, buffer.data());
    for (float x : buffer)
      if (!std::isfinite(x)) fail("tensor '" + fname + "' holds NaN or infinity");
    if (no_time) {
      // The time input's column gets weight 0: the same function as the network without it.
      const auto in = static_cast<Eigen::Index>(t->shape[1]);
      for (Eigen::Index r = 0; r < p->value.rows(); ++r) {
        for (Eigen::Index c = 0; c < in; ++c) p->value(r, c) = static_cast<S>(buffer[r * in + c]);
        p->value(r, in) = S(0);
      }
    } else {
      for (Eigen::Index k = 0; k < p->value.size(); ++k)
        p->value.data()[k] = static_cast<S>(buffer[k]);
    }
  }
  for (const auto& t : v.tensors)
    if (!used.count(t.name)) {
      std::string hint;
      for (auto* p : all)
        if (t.name.size() > p->name.size() && t.name.ends_with(p->name)) {
          hint = " (did you mean '" + p->name + "'? strip the prefix '" +
                 t.name.substr(0, t.name.size() - p->name.size()) + "')";
          break;
        }
      fail("unexpected tensor '" + t.name + "' " + t.shape_string() + hint);
    }
  return l.notes();
}

/// The model's tensors as a safetensors file's contents: published names and shapes, F32, the
/// BatchNorm step counters I64 scalars, so PyTorch's load_state_dict(strict=True) takes them.
template <ViewgridGeometry G, ActionSpaceType A, class S>
std::vector<std::byte> safetensors_from_model(model::LookAroundModel<G, A, S>& model,
                                              std::map<std::string, std::string> metadata = {}) {
  const std::set<std::string> vectors = detail::vector_names(model);
  auto all = model.parameters();
  nn::append_parameters(all, model.buffers());
  std::vector<std::vector<float>> values;
  std::vector<SafetensorsOut> out;
  values.reserve(all.size());
  for (auto* p : all) {
    values.emplace_back(p->value.data(), p->value.data() + p->value.size());
    const bool counter = p->name.ends_with(".num_batches_tracked");
    out.push_back(
        {p->name,
         published_shape<G>(p->name, p->value.rows(), p->value.cols(), vectors.count(p->name) > 0),
         values.back().data(), counter ? "I64" : "F32"});
  }
  metadata["format"] = "pt";
  metadata["producer"] = "lookaround";
  metadata["normalize_decoder_input"] = model.options().normalize_decoder_input ? "true" : "false";
  return safetensors_bytes(out, metadata);
}

template <ViewgridGeometry G, ActionSpaceType A, class S>
void save_safetensors(model::LookAroundModel<G, A, S>& model, const std::filesystem::path& path,
                      const std::map<std::string, std::string>& metadata = {}) {
  const auto bytes = safetensors_from_model(model, metadata);
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) throw SafetensorsError("safetensors: cannot write " + tmp.string());
  }
  std::filesystem::rename(tmp, path);
}

/// True when the file starts with the native checkpoint's magic.
inline bool is_native_checkpoint(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  return in && std::memcmp(magic, model::checkpoint_magic, 8) == 0;
}

/// The geometry a native checkpoint was written for (its header only).
inline model::CheckpointShape peek_checkpoint_shape(const std::filesystem::path& path) {
  if (!is_native_checkpoint(path))
    throw std::runtime_error("checkpoint " + path.string() + ": not a lookaround checkpoint");
  std::ifstream in(path, std::ios::binary);
  in.seekg(12);
  model::CheckpointShape s;
  for (std::uint32_t* f :
       {&s.elevations, &s.azimuths, &s.channels, &s.height, &s.width, &s.actions, &s.scalar_bytes})
    in.read(reinterpret_cast<char*>(f), 4);
  if (!in) throw std::runtime_error("checkpoint " + path.string() + ": truncated header");
  return s;
}

/// Loads `model`'s parameters and buffers from a native checkpoint or a safetensors file, chosen
/// by the file's content. Build the model with options_for(weights_layout(path)) so a file whose
/// decoder reads h (not the L1-normalised h) fits.
template <ViewgridGeometry G, ActionSpaceType A, class S>
LoadedWeights load_model_weights(model::LookAroundModel<G, A, S>& model,
                                 const std::filesystem::path& path, const WeightsOptions& o = {}) {
  LoadedWeights r;
  if (is_native_checkpoint(path)) {
    const auto ck = model::load_checkpoint<S>(path, model::checkpoint_shape<G, A, S>());
    training::restore_tensors(model.parameters(), ck);
    training::restore_tensors(model.buffers(), ck);
    r.format = "lookaround checkpoint";
    r.metadata = ck.meta;
    return r;
  }
  const SafetensorsFile f(path);
  try {
    r.notes = load_safetensors_into(model, f.view(), o);
  } catch (const SafetensorsError& e) {
    throw SafetensorsError(path.string() + ": " + e.what());
  }
  r.format = "safetensors";
  r.metadata = f.view().metadata;
  return r;
}

/// The per-channel mean (0-255 scale) a file records as metadata "mean" ("119.16,107.68,95.12"),
/// which deployment (Agent) subtracts; throws naming the file's problem when absent or malformed.
inline std::vector<double> channel_mean(const LoadedWeights& w, std::size_t channels) {
  auto it = w.metadata.find("mean");
  if (it == w.metadata.end())
    throw std::runtime_error(
        "weights: no channel mean recorded (metadata 'mean'); give it with "
        "tools/weights/convert_published.py --mean");
  std::vector<double> out;
  std::size_t at = 0;
  const std::string& s = it->second;
  while (at <= s.size()) {
    const std::size_t comma = std::min(s.find(',', at), s.size());
    try {
      std::size_t used = 0;
      const std::string field = s.substr(at, comma - at);
      out.push_back(std::stod(field, &used));
      if (used != field.size()) throw std::invalid_argument(field);
    } catch (const std::exception&) {
      throw std::runtime_error("weights: bad channel mean '" + s + "'");
    }
    at = comma + 1;
  }
  if (out.size() != channels)
    throw std::runtime_error("weights: channel mean '" + s + "' has " + std::to_string(out.size()) +
                             " values, the geometry has " + std::to_string(channels) + " channels");
  return out;
}

/// The layout of a safetensors file (a native checkpoint has no variants: default layout).
inline WeightsLayout weights_layout(const std::filesystem::path& path,
                                    const WeightsOptions& o = {}) {
  if (is_native_checkpoint(path)) return {};
  const SafetensorsFile f(path);
  return layout_of(f.view(), o);
}

/// A safetensors file -> a native checkpoint holding the model's tensors and the file's metadata.
template <ViewgridGeometry G, ActionSpaceType A>
std::vector<std::string> import_safetensors(const std::filesystem::path& in,
                                            const std::filesystem::path& out,
                                            const WeightsOptions& o = {}) {
  model::LookAroundModel<G, A, float> m(options_for(weights_layout(in, o)));
  auto loaded = load_model_weights(m, in, o);
  model::Checkpoint<float> ck;
  ck.shape = model::checkpoint_shape<G, A, float>();
  ck.meta = loaded.metadata;
  ck.meta["normalize_decoder_input"] = m.options().normalize_decoder_input ? "true" : "false";
  training::store_tensors(m.parameters(), ck);
  training::store_tensors(m.buffers(), ck);
  model::save_checkpoint(out, ck);
  return loaded.notes;
}

/// A native checkpoint -> a safetensors file (the model's tensors; its metadata but the
/// optimizer's and the random generator's state).
template <ViewgridGeometry G, ActionSpaceType A>
void export_safetensors(const std::filesystem::path& in, const std::filesystem::path& out) {
  const auto ck = model::load_checkpoint<float>(in, model::checkpoint_shape<G, A, float>());
  model::ModelOptions opts;
  if (auto it = ck.meta.find("normalize_decoder_input"); it != ck.meta.end())
    opts.normalize_decoder_input = it->second == "true";
  model::LookAroundModel<G, A, float> m(opts);
  training::restore_tensors(m.parameters(), ck);
  training::restore_tensors(m.buffers(), ck);
  std::map<std::string, std::string> meta;
  for (const auto& [k, v] : ck.meta)
    if (!k.starts_with("adam.") && k != "rng") meta[k] = v;
  save_safetensors(m, out, meta);
}

}  // namespace lookaround::adapters
