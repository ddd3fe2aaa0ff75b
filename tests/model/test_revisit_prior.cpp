// The revisit prior (ModelOptions::revisit_prior): exactly the motions that would show the view
// the agent is on or the one its last motion came from lose the prior from their logits, and a
// checkpoint made with the prior is refused by a model with another.
#include <catch2/catch.hpp>
#include <filesystem>
#include <lookaround/model/model_io.hpp>
#include <support/gradcheck.hpp>

namespace revisit_prior_test {
using lookaround::ActionSpace;
using lookaround::Geometry;
using lookaround::GridPosition;
using lookaround::Rng;
namespace model = lookaround::model;
namespace nn = lookaround::nn;
using lookaround::testing::random_tensor;

using RG = Geometry<4, 6, 8, 8, 1>;
using RActions = ActionSpace<3, 3>;  // steps -1, 0, +1 in each direction
using RModel = model::LookAroundModel<RG, RActions, double>;

RModel revisit_model(double prior) {
  model::ModelOptions o;
  o.init = nn::Init::pytorch;
  o.revisit_prior = prior;
  RModel m(o);
  Rng rng(5);
  m.reset_parameters(rng);
  m.set_training(false);
  return m;
}
}  // namespace revisit_prior_test
using namespace revisit_prior_test;

TEST_CASE("the revisit prior lowers the motions back to the view just seen or the one before",
          "[model]") {
  // Items: (d_elev, d_azim, elevation) after the last motion.
  nn::Tensor<double> p(4, 3);
  p << 0, 0, 0,  // first glimpse on the top row: stays are the elevation steps -1 and 0, azim 0
      1, 1, 2,   // came from (1, -1): the reversal (-1, -1), and only "stay" stays
      0, -1, 3,  // on the bottom row, came along it from azimuth +1: (+1, +1) and (0, +1) return
      1, 0, 1;   // came from row 0 straight down: (-1, 0) returns
  const int lowered[4][RActions::size] = {// actions row-major from (-1, -1): (-1,-1) (-1,0) (-1,1)
                                          // (0,-1) (0,0) (0,1) (1,-1) (1,0) (1,1)
                                          {0, 1, 0, 0, 1, 0, 0, 0, 0},
                                          {1, 0, 0, 0, 1, 0, 0, 0, 0},
                                          {0, 0, 0, 0, 1, 1, 0, 1, 1},
                                          {0, 1, 0, 0, 1, 0, 0, 0, 0}};
  Rng rng(9);
  const auto views = random_tensor(4, RG::view_size, rng);
  RModel with = revisit_model(2.5), without = revisit_model(0);
  RModel::StepCache a, b;
  with.step(views, p, 1, with.zero_state(4), a);
  without.step(views, p, 1, without.zero_state(4), b);
  const nn::Tensor<double> shift = b.logits - a.logits;
  for (int i = 0; i < 4; ++i)
    for (int act = 0; act < RActions::size; ++act) {
      CAPTURE(i, act);
      CHECK(shift(i, act) == Approx(2.5 * lowered[i][act]).margin(1e-12));
    }
  CHECK(a.value == b.value);  // the critic is not shifted
}

TEST_CASE("the revisit prior is checked as an option and kept in checkpoints", "[model]") {
  model::ModelOptions o;
  o.revisit_prior = -1;
  CHECK_THROWS_WITH(RModel(o), Catch::Contains("revisit_prior must be finite"));
  o.revisit_prior = 1;
  o.known_elevation = false;
  CHECK_THROWS_WITH(RModel(o), Catch::Contains("needs the absolute elevation"));

  const auto dir = std::filesystem::temp_directory_path() / "lookaround_revisit_prior_test";
  std::filesystem::create_directories(dir);
  RModel with = revisit_model(1.5), without = revisit_model(0), other = revisit_model(3);
  model::save_weights(dir / "with.ckpt", with);
  model::save_weights(dir / "without.ckpt", without);
  CHECK_THROWS_WITH(model::load_weights(other, dir / "with.ckpt"),
                    Catch::Contains("made with ModelOptions::revisit_prior = 1.5"));
  CHECK_THROWS_WITH(model::load_weights(without, dir / "with.ckpt"),
                    Catch::Contains("revisit_prior"));
  CHECK_NOTHROW(model::load_weights(other, dir / "without.ckpt"));  // a policy may take it on
  std::filesystem::remove_all(dir);
}
