// The masked completion model's weights round-trip through a checkpoint file; neither model loads
// the other's checkpoint, nor one of other sizes.
#include <catch2/catch.hpp>
#include <filesystem>
#include <lookaround/model/masked_completion_model.hpp>
#include <lookaround/model/model_io.hpp>

using namespace lookaround;

namespace mae_io_test {
using MioG = Geometry<2, 4, 8, 8, 1>;
using MioModel = model::MaskedCompletionModel<MioG, paper_actions, float>;
using MioPaper = model::LookAroundModel<MioG, paper_actions, float>;

model::MaskedCompletionOptions tiny_arch() {
  model::MaskedCompletionOptions a;
  a.depth = 1;
  a.decoder_embed = 16;
  a.mlp_ratio = 2;
  return a;
}
}  // namespace mae_io_test

using namespace mae_io_test;

TEST_CASE("MaskedCompletionModel weights round-trip; 2019 checkpoints and other sizes are refused",
          "[model][mae]") {
  const auto dir = std::filesystem::temp_directory_path() / "lookaround_mae_io";
  std::filesystem::create_directories(dir);
  MioModel a({}, tiny_arch()), b({}, tiny_arch());
  Rng ra(1), rb(2);
  a.reset_parameters(ra);
  b.reset_parameters(rb);
  a.buffers()[0]->value.setConstant(0.25f);  // a running mean that is not the initial one
  const std::array<double, 1> mean{0.375};
  model::save_weights(dir / "mae.ckpt", a, &mean);
  const auto ck = model::load_weights(b, dir / "mae.ckpt");
  CHECK(ck.value("model") == "masked_completion");
  CHECK(ck.value("mae.patch") == "4");
  CHECK(model::stored_mean<1>(ck) == mean);
  const auto pa = a.parameters(), pb = b.parameters();
  REQUIRE(pa.size() == pb.size());
  for (std::size_t k = 0; k < pa.size(); ++k) CHECK(pa[k]->value == pb[k]->value);
  CHECK(b.buffers()[0]->value == a.buffers()[0]->value);

  MioPaper paper;
  Rng rp(3);
  paper.reset_parameters(rp);
  model::save_weights(dir / "paper.ckpt", paper);
  CHECK_THROWS_WITH(model::load_weights(b, dir / "paper.ckpt"),
                    Catch::Contains("holds a 2019 LookAroundModel's weights, not a "
                                    "'masked_completion' model's"));
  CHECK_THROWS_WITH(model::load_weights(paper, dir / "mae.ckpt"),
                    Catch::Contains("holds a 'masked_completion' model's weights, not a 2019"));
  CHECK_NOTHROW(model::load_weights(paper, dir / "paper.ckpt"));  // the 2019 path as before
  CHECK(model::weights_checkpoint(paper).meta.empty());

  auto deeper = tiny_arch();
  deeper.depth = 2;
  MioModel c({}, deeper);
  CHECK_THROWS_WITH(model::load_weights(c, dir / "mae.ckpt"),
                    Catch::Contains("made with mae.depth = 1, the model has 2"));
  model::ModelOptions azimuth;
  azimuth.act_on_azimuth = true;
  MioModel d(azimuth, tiny_arch());
  CHECK_THROWS_WITH(model::load_weights(d, dir / "mae.ckpt"),
                    Catch::Contains("act_on_azimuth = false"));
  std::filesystem::remove_all(dir);
}
