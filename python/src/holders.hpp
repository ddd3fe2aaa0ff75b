// The C++ objects the Python classes hold, for one geometry: a dataset, a loaded model (with the
// channel mean its inputs are centred with) and the environment core shared by LookAroundEnv and
// VecEnv (a batch of cameras, optionally scored by the completion model).
#pragma once

#include <lookaround/data/dataset.hpp>
#include <lookaround/data/native_format.hpp>
#include <lookaround/env/look_around_env.hpp>
#include <lookaround/model/model_io.hpp>
#include <lookaround/nn/mse_loss.hpp>
#include <lookaround/rollout/model_inputs.hpp>
#ifdef LOOKAROUND_HAVE_SAFETENSORS
#include <lookaround/adapters/model_weights.hpp>
#endif
#ifdef LOOKAROUND_HAVE_HDF5
#include <lookaround/adapters/hdf5.hpp>
#endif

#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>

#include "common.hpp"

namespace lookaround::python {

using Actions = paper_actions;

template <ViewgridGeometry G>
struct Data {
  Dataset<G> d;
};

inline bool has_extension(const std::filesystem::path& p, std::initializer_list<const char*> ext) {
  for (const char* e : ext)
    if (p.extension() == e) return true;
  return false;
}

/// A .lkd or .h5 file of this geometry; another geometry's file is a BadValue.
template <ViewgridGeometry G>
Dataset<G> load_dataset(const std::filesystem::path& path) {
  require_file(path, "load");
  try {
    if (has_extension(path, {".h5", ".hdf5"})) {
#ifdef LOOKAROUND_HAVE_HDF5
      return load_hdf5<G>(path);
#else
      throw std::runtime_error(path.string() +
                               ": HDF5 files need a build with -DLOOKAROUND_WITH_HDF5=ON");
#endif
    }
    return load_native<G>(path);
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    if (m.find("geometry mismatch") != std::string::npos ||
        m.find("for this geometry") != std::string::npos)
      throw BadValue(m);
    throw;
  }
}

template <ViewgridGeometry G>
void save_dataset(const Dataset<G>& d, const std::filesystem::path& path) {
  if (has_extension(path, {".h5", ".hdf5"})) {
#ifdef LOOKAROUND_HAVE_HDF5
    return save_hdf5<G>(path, d);
#else
    throw std::runtime_error(path.string() +
                             ": HDF5 files need a build with -DLOOKAROUND_WITH_HDF5=ON");
#endif
  }
  save_native<G>(path, d);
}

/// The ModelOptions a checkpoint's or safetensors file's metadata records (model_io.hpp's
/// store_variant keys), over `o`.
inline model::ModelOptions variant_options(const std::map<std::string, std::string>& meta,
                                           model::ModelOptions o = {}) {
  const auto flag = [&](const char* key, bool& field) {
    const auto it = meta.find(key);
    if (it != meta.end()) field = it->second == "true";
  };
  const auto real = [&](const char* key, double& field) {
    const auto it = meta.find(key);
    if (it == meta.end()) return;
    char* end = nullptr;
    field = std::strtod(it->second.c_str(), &end);
    if (end == it->second.c_str() || *end != '\0')
      throw BadValue(std::string("weights: metadata '") + key + "' = '" + it->second +
                     "' is not a number");
  };
  flag(model::known_elevation_key, o.known_elevation);
  flag(model::act_on_azimuth_key, o.act_on_azimuth);
  flag(model::critic_full_observation_key, o.critic_full_observation);
  real(model::pole_prior_key, o.pole_prior);
  real(model::revisit_prior_key, o.revisit_prior);
  return o;
}

inline bool native_checkpoint(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  return in && std::memcmp(magic, model::checkpoint_magic, 8) == 0;
}

/// A trained model in evaluation mode and the channel mean (0-255 scale) it centres inputs with.
template <ViewgridGeometry G>
struct ModelHolder {
  using Model = model::LookAroundModel<G, Actions, float>;
  explicit ModelHolder(model::ModelOptions o) : model(o) {}
  Model model;
  std::array<double, G::channels> mean{};
  std::string format, path;
  std::map<std::string, std::string> metadata;
  std::mutex mutex;                 ///< steps may run without the GIL; one at a time per model
  typename Model::StepCache cache;  ///< Model.step's
};

template <ViewgridGeometry G>
std::shared_ptr<ModelHolder<G>> load_model(const std::filesystem::path& path,
                                           const std::string& geometry) {
  require_file(path, "Model.load");
  std::shared_ptr<ModelHolder<G>> h;
  if (native_checkpoint(path)) {
    const auto want = model::checkpoint_shape<G, Actions, float>();
    model::CheckpointShape found;
    {
      std::ifstream in(path, std::ios::binary);
      in.seekg(12);
      for (std::uint32_t* f : {&found.elevations, &found.azimuths, &found.channels, &found.height,
                               &found.width, &found.actions, &found.scalar_bytes})
        in.read(reinterpret_cast<char*>(f), 4);
      if (!in) throw std::runtime_error("checkpoint " + path.string() + ": truncated header");
    }
    if (found != want)
      throw BadValue("checkpoint " + path.string() + " was written for " + found.describe() +
                     ", not for the " + geometry + " geometry (" + want.describe() + ")");
    const auto ck = model::load_checkpoint<float>(path, want);
    h = std::make_shared<ModelHolder<G>>(variant_options(ck.meta));
    model::restore_tensors(h->model.parameters(), ck);
    model::restore_tensors(h->model.buffers(), ck);
    if (!ck.meta.count("mean"))
      throw std::runtime_error("checkpoint " + path.string() +
                               " records no channel mean (metadata 'mean')");
    h->mean = model::stored_mean<G::channels>(ck);
    h->format = "lookaround checkpoint";
    h->metadata = ck.meta;
  } else {
#ifdef LOOKAROUND_HAVE_SAFETENSORS
    model::ModelOptions o;
    {
      const adapters::SafetensorsFile f(path);
      o = variant_options(f.view().metadata, adapters::options_for(adapters::layout_of(f.view())));
    }
    h = std::make_shared<ModelHolder<G>>(o);
    adapters::LoadedWeights w;
    try {
      w = adapters::load_model_weights(h->model, path);
    } catch (const std::runtime_error& e) {
      if (std::string(e.what()).find("wrong geometry") != std::string::npos)
        throw BadValue(e.what());
      throw;
    }
    const std::vector<double> mean = adapters::channel_mean(w, G::channels);
    std::copy(mean.begin(), mean.end(), h->mean.begin());
    h->format = w.format;
    h->metadata = w.metadata;
#else
    throw std::runtime_error(path.string() +
                             ": not a lookaround checkpoint (safetensors files need a build with "
                             "nlohmann-json3-dev, LOOKAROUND_WITH_SAFETENSORS)");
#endif
  }
  h->path = path.string();
  h->model.set_training(false);
  return h;
}

enum class RewardMode { none, error_reduction, final_error };

inline RewardMode reward_mode(const std::string& s) {
  if (s == "none") return RewardMode::none;
  if (s == "error_reduction") return RewardMode::error_reduction;
  if (s == "final_error") return RewardMode::final_error;
  throw BadValue(
      "reward must be 'error_reduction' (error_t - error_t+1 on every transition), "
      "'final_error' (-error_T on the last) or 'none', got '" +
      s + "'");
}

/// A batch of cameras on viewgrids drawn from one split: the state LookAroundEnv and VecEnv
/// wrap. With a model, every glimpse runs it (DECODE included) and its error against the rolled
/// ground truth scores the transition, as training's rewards do (actor_critic_loss.hpp).
template <ViewgridGeometry G>
class EnvCore {
 public:
  using Env = LookAroundEnv<G, Actions, float>;
  using Tensor = nn::Tensor<float>;

  EnvCore(std::shared_ptr<Data<G>> data, const std::string& split, std::size_t batch, int glimpses,
          std::uint64_t seed, std::shared_ptr<ModelHolder<G>> model, RewardMode reward,
          bool memorize)
      : data_(std::move(data)),
        split_(&data_->d.split(split)),
        model_(std::move(model)),
        reward_(reward),
        memorize_(memorize),
        glimpses_(glimpses),
        rng_(seed),
        grids_(batch),
        env_(grids_),
        items_(batch, 0),
        errors_(batch, 0.0f),
        rewards_(batch, 0.0f) {
    if (split_->size() == 0) throw BadValue("the '" + split + "' split holds no viewgrids");
    if (batch < 1) throw BadValue("batch must be >= 1");
    if (glimpses < 1) throw BadValue("glimpses must be >= 1, got " + std::to_string(glimpses));
    if (reward_ != RewardMode::none && !model_)
      throw BadValue("a reward scores the completion model's error: pass model=");
    if (memorize_ && !model_)
      throw BadValue(
          "memorize pastes seen views into the model's "
          "prediction: pass model=");
    // The model's inputs are centred with its own training mean; without one, the data's.
    mean_ = model_                  ? model_->mean
            : data_->d.train.size() ? data_->d.mean()
                                    : channel_mean(split_->viewgrids);
    env_.set_known_elevation(model_ ? model_->model.options().known_elevation : true);
  }

  std::size_t size() const { return items_.size(); }
  int glimpses() const { return glimpses_; }
  bool has_model() const { return model_ != nullptr; }
  const Env& env() const { return env_; }
  const std::vector<std::size_t>& items() const { return items_; }
  const std::vector<float>& errors() const { return errors_; }
  const std::vector<float>& rewards() const { return rewards_; }
  std::size_t split_size() const { return split_->size(); }
  const std::array<double, G::channels>& mean() const { return mean_; }
  bool finished() const { return env_.time() >= glimpses_; }
  bool started() const { return env_.time() > 0; }
  std::shared_ptr<ModelHolder<G>> model() const { return model_; }

  void seed(std::uint64_t s) { rng_.seed(s); }

  /// Starts every camera: on the given viewgrids (else drawn) at the given views (else drawn).
  void reset(const std::vector<std::size_t>* items, const std::vector<GridPosition>* starts) {
    if (items) {
      if (items->size() != size())
        throw BadValue(std::to_string(items->size()) + " viewgrid indices for a batch of " +
                       std::to_string(size()));
      for (std::size_t i : *items)
        if (i >= split_->size())
          throw BadValue("viewgrid " + std::to_string(i) + " outside the split's " +
                         std::to_string(split_->size()));
      items_ = *items;
    } else {
      for (auto& i : items_)
        i = static_cast<std::size_t>(uniform_int(rng_, static_cast<int>(split_->size())));
    }
    preprocess_into(split_->viewgrids, items_, mean_, grids_);
    if (starts) {
      try {
        env_.reset(*starts);
      } catch (const std::logic_error& e) {  // out_of_range, invalid_argument
        throw BadValue(e.what());
      }
    } else {
      env_.reset(rng_);
    }
    std::fill(rewards_.begin(), rewards_.end(), 0.0f);
    if (model_) {
      targets_.resize(static_cast<Eigen::Index>(size()), G::grid_size);
      env_.targets(targets_.data());
      run_model();
    }
  }

  /// Moves every camera by its action, then scores the new glimpse.
  void step(const int* actions) {
    if (!started()) throw std::runtime_error("step before reset()");
    if (finished())
      throw std::runtime_error("the episode ended after " + std::to_string(glimpses_) +
                               " glimpses: call reset()");
    for (std::size_t i = 0; i < size(); ++i)
      if (actions[i] < 0 || actions[i] >= Actions::size)
        throw BadValue("action " + std::to_string(actions[i]) + " outside [0, " +
                       std::to_string(Actions::size) + ")");
    env_.step(std::span<const int>(actions, size()));
    if (!model_) return;
    const std::vector<float> before = errors_;
    run_model();
    for (std::size_t i = 0; i < size(); ++i)
      rewards_[i] = reward_ == RewardMode::error_reduction             ? before[i] - errors_[i]
                    : reward_ == RewardMode::final_error && finished() ? -errors_[i]
                                                                       : 0.0f;
  }

  /// The current views, item after item ((batch, C*H*W) floats).
  void glimpses_into(float* out) const { env_.glimpses(out); }
  /// (d_elev, d_azim, elevation) per item.
  void proprioception_into(float* out) const {
    for (std::size_t i = 0; i < size(); ++i) {
      const Proprioception p = env_.proprioception(i);
      out[3 * i] = static_cast<float>(p.delta_elevation);
      out[3 * i + 1] = static_cast<float>(p.delta_azimuth);
      out[3 * i + 2] = static_cast<float>(p.elevation);
    }
  }
  /// The last decoded prediction of item i in its frame (N*M*C*H*W), or null.
  const float* prediction(std::size_t i) const {
    return model_ && cache_.prediction.rows() > 0
               ? cache_.prediction.row(static_cast<Eigen::Index>(i)).data()
               : nullptr;
  }

 private:
  void run_model() {
    auto& m = *model_;
    const auto B = static_cast<Eigen::Index>(size());
    const int t = env_.time() - 1;
    views_.resize(B, G::view_size);
    env_.glimpses(views_.data());
    rollout::proprio_tensor(env_, proprio_);
    if (t == 0) state_ = m.model.zero_state(B);
    {
      const std::lock_guard<std::mutex> lock(m.mutex);
      m.model.step(views_, proprio_, t, state_, cache_,
                   {.decode = true, .act = false, .critic = false, .keep_caches = false});
    }
    state_ = cache_.state;
    if (memorize_) rollout::paste_seen_views(env_, cache_.prediction);
    const Tensor e = nn::mse_per_row(cache_.prediction, targets_);
    for (Eigen::Index b = 0; b < B; ++b) errors_[static_cast<std::size_t>(b)] = e(b, 0);
  }

  std::shared_ptr<Data<G>> data_;
  const DatasetSplit<G>* split_;
  std::shared_ptr<ModelHolder<G>> model_;
  RewardMode reward_;
  bool memorize_;
  int glimpses_;
  Rng rng_;
  ViewgridBatch<G, float> grids_;
  Env env_;
  std::array<double, G::channels> mean_{};
  std::vector<std::size_t> items_;
  std::vector<float> errors_, rewards_;
  Tensor views_, proprio_, targets_;
  typename ModelHolder<G>::Model::State state_;
  typename ModelHolder<G>::Model::StepCache cache_;
};

}  // namespace lookaround::python
