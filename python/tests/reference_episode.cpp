// The C++ side of the Python module's equivalence tests: the library's own episode loop
// (rollout::Rollout over LookAroundEnv, training's transition rewards) and its deployed Agent on
// one recorded episode, printed as JSON for test_equivalence.py to compare. No Python here.
//
//   lookaround_python_reference episode DATA.lkd SPLIT CHECKPOINT VIEWGRID E A ACTIONS MEMORIZE
//   lookaround_python_reference agent DATA.lkd SPLIT CHECKPOINT VIEWGRID E A GLIMPSES
//   lookaround_python_reference init DATA.lkd OUT.ckpt POLE_PRIOR SEED
//     (a freshly initialised model with the data's mean: a checkpoint for the tests in seconds)
//   lookaround_python_reference safetensors CHECKPOINT OUT.safetensors
//     (adapters::export_safetensors, in a build with LOOKAROUND_WITH_SAFETENSORS)
// ACTIONS: comma-separated action indices (T - 1 of them). Geometry: sun360.
#include <cstdio>
#include <lookaround/agent/agent.hpp>
#ifdef LOOKAROUND_HAVE_SAFETENSORS
#include <lookaround/adapters/model_weights.hpp>
#endif
#include <lookaround/data/native_format.hpp>
#include <lookaround/model/model_io.hpp>
#include <lookaround/rollout/rollout.hpp>
#include <lookaround/training/actor_critic_loss.hpp>
#include <sstream>
#include <string>
#include <vector>

using namespace lookaround;
using G = sun360;
using A = paper_actions;
using Model = model::LookAroundModel<G, A, float>;

namespace {

/// The actions given, one per step.
struct Scripted {
  static constexpr bool learned = false;
  static constexpr bool needs_logits = false;
  std::vector<int> actions;
  template <class Env>
  void choose(const policies::Choice<Env, float>& c, std::span<int> out, Rng&) {
    out[0] = actions.at(static_cast<std::size_t>(c.t));
  }
};

/// The options a trainer's checkpoint records (model_io.hpp's store_variant).
model::ModelOptions options_of(const std::string& path) {
  const auto ck = model::load_checkpoint<float>(path, model::checkpoint_shape<G, A, float>());
  model::ModelOptions o;
  const auto get = [&](const char* key) {
    const auto it = ck.meta.find(key);
    return it == ck.meta.end() ? std::string() : it->second;
  };
  if (get(model::known_elevation_key) == "false") o.known_elevation = false;
  if (get(model::act_on_azimuth_key) == "true") o.act_on_azimuth = true;
  if (!get(model::pole_prior_key).empty()) o.pole_prior = std::stod(get(model::pole_prior_key));
  if (!get(model::revisit_prior_key).empty())
    o.revisit_prior = std::stod(get(model::revisit_prior_key));
  return o;
}

void print_floats(const float* v, int n) {
  std::printf("[");
  for (int k = 0; k < n; ++k) std::printf("%s%.9g", k ? "," : "", static_cast<double>(v[k]));
  std::printf("]");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 6 && std::string(argv[1]) == "init") {
    const Dataset<G> data = load_native<G>(argv[2]);
    model::ModelOptions o;
    o.pole_prior = std::stod(argv[4]);
    Model m(o);
    Rng rng(std::stoull(argv[5]));
    m.reset_parameters(rng);
    const auto mean = data.mean();
    model::save_weights(argv[3], m, &mean);
    return 0;
  }
  const std::string mode = argc > 1 ? argv[1] : "";
  if (argc == 4 && mode == "safetensors") {
#ifdef LOOKAROUND_HAVE_SAFETENSORS
    adapters::export_safetensors<G, A>(argv[2], argv[3]);
    return 0;
#else
    return 77;  // not built with safetensors
#endif
  }
  if (argc != (mode == "agent" ? 9 : 10)) {
    std::fprintf(stderr, "usage: see the header of reference_episode.cpp\n");
    return 2;
  }
  const Dataset<G> data = load_native<G>(argv[2]);
  const DatasetSplit<G>& split = data.split(argv[3]);
  const std::string checkpoint = argv[4];
  const auto item = static_cast<std::size_t>(std::stoul(argv[5]));
  const GridPosition start{std::stoi(argv[6]), std::stoi(argv[7])};
  const model::ModelOptions options = options_of(checkpoint);

  if (mode == "agent") {
    // The deployed Agent, greedy, fed the raw views of the episode it steers.
    Agent<G, A, float> agent(checkpoint, options);
    const int T = std::stoi(argv[8]);
    GridPosition at = start;
    Proprioception p{0, 0, at.elevation};
    std::printf("{\"actions\": [");
    for (int t = 0; t + 1 < T; ++t) {
      const std::uint8_t* view = split.viewgrids.data() + ViewgridBatch<G, std::uint8_t>::offset(
                                                              item, at.elevation, at.azimuth);
      const int action = agent.observe(view, p, true);
      const GridPosition next = A::move<G>(at, action);
      p = {next.elevation - at.elevation, A::motion(action).azimuth, next.elevation};
      at = next;
      std::printf("%s%d", t ? ", " : "", action);
    }
    std::printf("]}\n");
    return 0;
  }
  if (mode != "episode") return 2;

  Model model(options);
  model::load_weights(model, checkpoint);
  model.set_training(false);
  Scripted policy;
  std::stringstream list(argv[8]);
  for (std::string a; std::getline(list, a, ',');) policy.actions.push_back(std::stoi(a));
  const int T = static_cast<int>(policy.actions.size()) + 1;
  // The mean the trainer recorded: the one the model's inputs are centred with.
  const auto mean = model::stored_mean<G::channels>(
      model::load_checkpoint<float>(checkpoint, model::checkpoint_shape<G, A, float>()));
  ViewgridBatch<G, float> grids;
  preprocess_into(split.viewgrids, {item}, mean, grids);
  LookAroundEnv<G, A, float> env(grids);
  env.reset(std::vector<GridPosition>{start});
  rollout::Rollout<G, A, float> episode;
  rollout::RolloutOptions ro;
  ro.glimpses = T;
  ro.memorize = std::string(argv[9]) == "1";
  ro.keep_caches = false;
  Rng rng(1);
  // The views and positions glimpsed, replayed on a second environment (Rollout leaves only
  // the last state in env).
  LookAroundEnv<G, A, float> replay(grids);
  replay.reset(std::vector<GridPosition>{start});
  episode.run(model, env, policy, rng, ro);
  std::printf("{\"views\": [");
  for (int t = 0; t < T; ++t) {
    if (t) replay.step(std::vector<int>{policy.actions[static_cast<std::size_t>(t - 1)]});
    std::printf("%s", t ? ", " : "");
    print_floats(replay.glimpse(0).data(), G::view_size);
  }
  std::printf("], \"positions\": [");
  replay.reset(std::vector<GridPosition>{start});
  for (int t = 0; t < T; ++t) {
    if (t) replay.step(std::vector<int>{policy.actions[static_cast<std::size_t>(t - 1)]});
    const Proprioception p = replay.proprioception(0);
    std::printf("%s[%d, %d, %d, %d, %d]", t ? ", " : "", replay.position(0).elevation,
                replay.position(0).azimuth, p.delta_elevation, p.delta_azimuth, p.elevation);
  }
  std::printf("], \"errors\": [");
  for (int t = 0; t < T; ++t)
    std::printf("%s%.9g", t ? ", " : "",
                static_cast<double>(episode.errors[static_cast<std::size_t>(t)](0, 0)));
  // Training's rewards of these errors (no sidekick): each transition's.
  for (const auto signal :
       {training::RewardSignal::error_reduction, training::RewardSignal::final_error}) {
    training::LossOptions lo;
    lo.reward = signal;
    const auto r = training::transition_rewards(episode.errors, episode.shaped, lo);
    std::printf("], \"%s\": [", signal == training::RewardSignal::error_reduction
                                    ? "error_reduction"
                                    : "final_error");
    for (std::size_t t = 0; t < r.size(); ++t)
      std::printf("%s%.9g", t ? ", " : "", static_cast<double>(r[t](0, 0)));
  }
  std::printf("]}\n");
  return 0;
}
