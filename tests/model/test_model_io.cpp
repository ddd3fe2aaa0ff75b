// Model I/O: weights and the channel mean round-trip exactly through a checkpoint file, and a
// file for another geometry or a garbled mean is refused with a message.
#include <catch2/catch.hpp>
#include <filesystem>
#include <lookaround/model/model_io.hpp>

using namespace lookaround;
using IoG = Geometry<2, 4, 8, 8, 1>;
using IoModel = model::LookAroundModel<IoG, paper_actions, float>;

TEST_CASE("save_weights and load_weights round-trip a model and its mean exactly") {
  const auto dir = std::filesystem::temp_directory_path() / "lookaround_model_io";
  std::filesystem::create_directories(dir);
  IoModel a, b;
  Rng ra(1), rb(2);
  a.reset_parameters(ra);
  b.reset_parameters(rb);
  const std::array<double, 1> mean{117.123456789012345};
  model::save_weights(dir / "a.ckpt", a, &mean);
  const auto ck = model::load_weights(b, dir / "a.ckpt");
  const auto pa = a.parameters(), pb = b.parameters();
  REQUIRE(pa.size() == pb.size());
  for (std::size_t k = 0; k < pa.size(); ++k) CHECK(pa[k]->value == pb[k]->value);
  CHECK(model::stored_mean<1>(ck) == mean);

  auto garbled = ck;
  garbled.meta["mean"] = "12x";
  CHECK_THROWS_WITH(model::stored_mean<1>(garbled), Catch::Contains("bad channel mean '12x'"));
  garbled.meta["mean"] = "";
  CHECK_THROWS_WITH(model::stored_mean<1>(garbled), Catch::Contains("bad channel mean"));

  model::LookAroundModel<Geometry<2, 4, 8, 8, 3>, paper_actions, float> colour;
  CHECK_THROWS(model::load_weights(colour, dir / "a.ckpt"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("a checkpoint of unknown elevation loads only into a model of unknown elevation") {
  const auto dir = std::filesystem::temp_directory_path() / "lookaround_model_io_elev";
  std::filesystem::create_directories(dir);
  model::ModelOptions unknown;
  unknown.known_elevation = false;
  IoModel known_model, unknown_model(unknown);
  Rng rng(3);
  known_model.reset_parameters(rng);
  unknown_model.reset_parameters(rng);
  // A default model's checkpoint records nothing new: its metadata is as before the switch.
  CHECK(model::weights_checkpoint(known_model).meta.empty());
  model::save_weights(dir / "known.ckpt", known_model);
  model::save_weights(dir / "unknown.ckpt", unknown_model);
  IoModel other_known, other_unknown(unknown);
  CHECK_NOTHROW(model::load_weights(other_known, dir / "known.ckpt"));
  CHECK_NOTHROW(model::load_weights(other_unknown, dir / "unknown.ckpt"));
  CHECK(other_unknown.parameters()[0]->value == unknown_model.parameters()[0]->value);
  CHECK_THROWS_WITH(model::load_weights(other_known, dir / "unknown.ckpt"),
                    Catch::Contains("known_elevation = false"));
  CHECK_THROWS_WITH(model::load_weights(other_unknown, dir / "known.ckpt"),
                    Catch::Contains("known_elevation = true"));
  std::filesystem::remove_all(dir);
}
