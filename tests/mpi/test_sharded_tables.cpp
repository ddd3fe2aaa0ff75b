// Sharded one-view tables over MPI: the chunks of viewgrids spread over the ranks give every rank
// the table one process computes, bit for bit, and the cache is written once and read by all.
#include <unistd.h>
#include <catch2/catch.hpp>
#include <filesystem>
#include <lookaround/adapters/mpi.hpp>
#include <lookaround/sidekicks/one_view_cache.hpp>
#include <support/scene_splits.hpp>

using namespace lookaround;
namespace fs = std::filesystem;

namespace {
using TabG = Geometry<2, 4, 8, 8, 3>;
using TabModel = model::LookAroundModel<TabG, paper_actions, float>;

TabModel drawn_model() {
  TabModel m;
  Rng rng(6);
  m.reset_parameters(rng);
  return m;
}
}  // namespace

TEST_CASE("sharded one-view tables equal the one-process tables", "[mpi][sidekicks]") {
  mpi::MpiCommunicator world;
  REQUIRE(world.size() >= 2);
  const auto data = testing::scene_splits<TabG>(5, 0, 13);
  const auto& grids = data.train.viewgrids;
  TabModel m = drawn_model();
  sidekicks::OneViewOptions o;
  o.progress = false;
  o.batch_rows = 2 * TabG::views;  // 3 chunks of 2, 2 and 1 viewgrids: 2 + 1 on 2 ranks
  const auto alone = sidekicks::compute_one_view_tables(m, grids, data.mean(), o);
  o.communicator = &world;
  const auto spread = sidekicks::compute_one_view_tables(m, grids, data.mean(), o);
  REQUIRE(spread.count == alone.count);
  REQUIRE(spread.view_error.size() == alone.view_error.size());
  for (std::size_t k = 0; k < alone.view_error.size(); ++k) {
    INFO("error " << k << " (viewgrid " << k / (TabG::views * TabG::views) << ")");
    REQUIRE(spread.view_error[k] == alone.view_error[k]);
  }
  // Not a table of zeros or copies: the viewgrids differ, so do their rows.
  CHECK(alone.error(0, 0, 1) != alone.error(4, 0, 1));

  // More ranks than chunks: the idle rank still joins the gather. (The chunking is part of the
  // arithmetic: one pass over 5 viewgrids rounds otherwise than passes over 2, 2 and 1.)
  o.batch_rows = 8 * TabG::views;
  const auto one_spread = sidekicks::compute_one_view_tables(m, grids, data.mean(), o);
  o.communicator = nullptr;
  const auto one_alone = sidekicks::compute_one_view_tables(m, grids, data.mean(), o);
  CHECK(one_spread.view_error == one_alone.view_error);
}

TEST_CASE("the sharded one-view cache is written by rank 0 and read by every rank",
          "[mpi][sidekicks]") {
  mpi::MpiCommunicator world;
  std::uint64_t id[1] = {static_cast<std::uint64_t>(::getpid())};  // rank 0's names the folder
  world.broadcast(std::span<std::uint64_t>(id));
  const fs::path dir =
      fs::temp_directory_path() / ("lookaround_mpi_one_view_" + std::to_string(id[0]));
  if (world.root()) {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  world.barrier();
  const auto data = testing::scene_splits<TabG>(3, 0, 14);
  const auto& grids = data.train.viewgrids;
  TabModel m = drawn_model();
  sidekicks::OneViewOptions o;
  o.progress = false;
  o.batch_rows = TabG::views;
  const auto alone = sidekicks::compute_one_view_tables(m, grids, data.mean(), o);
  o.communicator = &world;
  const fs::path dataset = dir / "scenes.lkds";
  const auto made =
      sidekicks::load_or_compute_one_view_tables(m, dataset, "train", grids, data.mean(), o);
  CHECK(made.view_error == alone.view_error);
  world.barrier();  // rank 0 has written it
  const auto path =
      sidekicks::one_view_cache_path(dataset, "train", sidekicks::fingerprint(m, data.mean()));
  REQUIRE(fs::exists(path));
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  CHECK(files == 1);  // one cache, no temporaries of another rank
  const auto loaded =
      sidekicks::load_or_compute_one_view_tables(m, dataset, "train", grids, data.mean(), o);
  CHECK(loaded.view_error == alone.view_error);
  world.barrier();
  if (world.root()) fs::remove_all(dir);
}
