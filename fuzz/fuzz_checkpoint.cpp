// libFuzzer target: a checkpoint (training/checkpoint.hpp) loaded into state the way the trainer
// resumes: tensors, Adam moments and steps, the RNG. The seeds hold the state of two small
// parameters (a whole model's checkpoint is megabytes: too big to mutate usefully), and the
// model's own parameters are tried too, so that a mismatch is refused with a message.
#include <lookaround/model/checkpoint.hpp>
#include <lookaround/model/look_around_model.hpp>
#include <lookaround/training/model_state.hpp>

#include "fuzz_seeds.hpp"
#include "fuzz_support.hpp"

using namespace lookaround;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using G = fuzz::CheckpointGeometry;
  static const auto path = fuzz::scratch_path(".ckpt");
  static auto small = fuzz::small_parameters();
  static optim::Adam<float> small_adam(small.list);
  static model::LookAroundModel<G> net;
  static Rng rng(1);
  fuzz::write_file(path, data, size);
  fuzz::expect_clean([&] {
    const auto ck =
        model::load_checkpoint<float>(path, model::checkpoint_shape<G, paper_actions, float>());
    for (const auto& [name, t] : ck.tensors)  // loaded means well formed
      if (t.rows() < 0 || t.cols() < 0) std::abort();
    fuzz::expect_clean([&] { training::restore_rng(rng, ck.value("rng")); });
    fuzz::expect_clean([&] {
      training::restore_tensors(small.list, ck);
      training::restore_optimizer(small_adam, ck);
    });
    training::restore_tensors(net.parameters(), ck);
    training::restore_tensors(net.buffers(), ck);
  });
  return 0;
}
