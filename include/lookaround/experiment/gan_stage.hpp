// The GAN refinement stage (the paper's Fig. 5 / Fig. S6 and its supplementary "GAN refinement
// for viewgrid visualization"): each of lookaround and rnd-actions explores training viewgrids for
// T glimpses as its row moves; a pix2pix (refine/pix2pix.hpp) per method learns to map its final
// decoded reconstructions to the truth; on test viewgrids it writes gan_<k>.png (truth, each
// agent's raw and refined reconstruction, unseen views) and gan.md / gan.json: MSE x1000 of the
// raw and refined reconstructions and their sharpness (mean image gradient over the truth's).
// Every draw comes from settings.gan.seed's own generators, so the rest of a run is unchanged.
#pragma once

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "lookaround/evaluation/episode_picture.hpp"
#include "lookaround/evaluation/gan_picture.hpp"
#include "lookaround/experiment/methods.hpp"
#include "lookaround/refine/canvas.hpp"
#include "lookaround/refine/pix2pix.hpp"
#include "lookaround/refine/sharpness.hpp"

namespace lookaround::experiment {

/// What the stage measured for one method.
struct GanRow {
  std::string method;
  double raw_mse = 0, refined_mse = 0;              ///< x1000, mean over the test viewgrids
  double raw_sharpness = 0, refined_sharpness = 0;  ///< mean gradient / the truth's
  double seconds_per_epoch = 0;
  double last_l1 = 0;  ///< the generator's L1 term (on [-1, 1]) over its last epoch
};

namespace detail {
/// Each item's episode from its start, T glimpses, in batches of 64: the final reconstructions
/// (absolute azimuths, 0..255) and the views each glimpsed.
template <ViewgridGeometry G, class Row>
ViewgridBatch<G, std::uint8_t> final_reconstructions(
    const Row& row, const ViewgridBatch<G, std::uint8_t>& viewgrids,
    const std::vector<std::size_t>& items, const std::vector<GridPosition>& starts,
    const std::array<double, G::channels>& mean, int T, std::uint64_t seed,
    std::vector<std::vector<GridPosition>>* seen = nullptr) {
  ViewgridBatch<G, std::uint8_t> out;
  evaluation::EvaluationOptions eo;
  eo.episode_length = T;
  for (std::size_t at = 0; at < items.size(); at += 64) {
    const std::size_t n = std::min<std::size_t>(64, items.size() - at);
    eo.seed = seed + at;
    const std::vector<std::size_t> chunk(items.begin() + at, items.begin() + at + n);
    const std::vector<GridPosition> from(starts.begin() + at, starts.begin() + at + n);
    const auto records = with_policy(row, [&](auto& policy) {
      return evaluation::record_episodes(*row.model, viewgrids, chunk, from, mean, policy, eo);
    });
    for (const auto& r : records) {
      out.push_back(Eigen::Map<const Eigen::Array<std::uint8_t, Eigen::Dynamic, 1>>(
          r.predictions.back().data(), G::grid_size));
      if (seen) seen->push_back(r.positions);
    }
  }
  return out;
}
}  // namespace detail

/// The stage (rank 0 alone; settings.gan must have `run`). `data`: the training split feeds the
/// refiners; `test`: the table and the pictures. Returns one row per refined method.
template <class Ex, ViewgridGeometry G>
std::vector<GanRow> run_gan_refinement(Ex& ex, const Dataset<G>& data,
                                       const ViewgridBatch<G, std::uint8_t>& test,
                                       const std::array<double, G::channels>& mean) {
  const auto& s = ex.settings();
  const GanSettings& g = s.gan;
  std::vector<GanRow> rows;
  if (!ex.communicator().root() || test.empty()) return rows;
  const int T = s.episode_length();
  Rng rng(g.seed);
  const auto pick = [&](std::size_t available, std::size_t wanted, std::vector<std::size_t>& items,
                        std::vector<GridPosition>& starts) {
    const std::size_t n = wanted == 0 ? available : std::min(wanted, available);
    for (std::size_t i = 0; i < n; ++i) {
      items.push_back(i);
      starts.push_back({uniform_int(rng, G::elevations), uniform_int(rng, G::azimuths)});
    }
  };
  const auto& train = data.train.viewgrids;
  std::vector<std::size_t> train_items, test_items;
  std::vector<GridPosition> train_starts, test_starts;
  pick(train.size(), g.train_items, train_items, train_starts);
  pick(test.size(), g.test_items, test_items, test_starts);
  const auto truth_train = train.select(train_items), truth_test = test.select(test_items);
  const auto target = refine::to_canvas<float>(truth_train);

  refine::Pix2PixOptions po;
  po.channels = G::channels;
  po.height = refine::canvas_height<G>();
  po.width = refine::canvas_width<G>();
  po.generator_depth = refine::canvas_depth<G>();
  po.generator_filters = po.discriminator_filters = g.filters;
  po.dropout_blocks = std::max(0, std::min(2, po.generator_depth - 2));
  po.seed = g.seed;

  std::vector<std::vector<evaluation::GanPanel<G>>> panels(
      std::min<std::size_t>(static_cast<std::size_t>(std::max(0, g.pictures)), test_items.size()));
  for (const std::string name : {"lookaround", "rnd-actions"}) {
    const auto* row = ex.find(name);
    if (!row) continue;
    GanRow out;
    out.method = name;
    const auto raw_train =
        detail::final_reconstructions<G>(*row, train, train_items, train_starts, mean, T, g.seed);
    std::vector<std::vector<GridPosition>> seen;
    const auto raw_test = detail::final_reconstructions<G>(*row, test, test_items, test_starts,
                                                           mean, T, g.seed + 1, &seen);
    refine::Pix2Pix<float> model(po);
    const auto input = refine::to_canvas<float>(raw_train);
    for (int e = 0; e < g.epochs; ++e) {
      refine::Pix2PixLosses l;
      const double sec = timed([&] { l = model.epoch(input, target); });
      out.seconds_per_epoch += sec / g.epochs;
      out.last_l1 = l.g_l1;
      if (s.train.progress)
        std::fprintf(stderr, "gan %s: epoch %d/%d  D %.3f  G adv %.3f  L1 %.4f  (%.0f s)\n",
                     name.c_str(), e + 1, g.epochs, l.d, l.g_gan, l.g_l1, sec);
    }
    const auto refined = refine::from_canvas<G>(model.refine(refine::to_canvas<float>(raw_test)));
    double grad_truth = 0, grad_raw = 0, grad_refined = 0;
    for (std::size_t i = 0; i < test_items.size(); ++i) {
      out.raw_mse += 1000.0 * refine::viewgrid_mse(raw_test, truth_test, i);
      out.refined_mse += 1000.0 * refine::viewgrid_mse(refined, truth_test, i);
      grad_truth += refine::mean_gradient(truth_test, i);
      grad_raw += refine::mean_gradient(raw_test, i);
      grad_refined += refine::mean_gradient(refined, i);
    }
    out.raw_mse /= static_cast<double>(test_items.size());
    out.refined_mse /= static_cast<double>(test_items.size());
    out.raw_sharpness = grad_truth > 0 ? grad_raw / grad_truth : 0.0;
    out.refined_sharpness = grad_truth > 0 ? grad_refined / grad_truth : 0.0;
    for (std::size_t k = 0; k < panels.size(); ++k)
      panels[k].push_back({name, raw_test.select({k}), refined.select({k}),
                           1000.0 * refine::viewgrid_mse(raw_test, truth_test, k),
                           1000.0 * refine::viewgrid_mse(refined, truth_test, k), seen[k]});
    rows.push_back(out);
  }
  if (rows.empty()) return rows;

  for (std::size_t k = 0; k < panels.size(); ++k) {
    const std::string caption =
        "test viewgrid " + std::to_string(test_items[k]) + ", T = " + std::to_string(T) +
        " glimpses from a random start (e" + std::to_string(test_starts[k].elevation) + ", a" +
        std::to_string(test_starts[k].azimuth) + "); err: MSE x1000\nGAN: pix2pix trained on " +
        std::to_string(train_items.size()) + " training reconstructions, " +
        std::to_string(g.epochs) + " epoch(s); outlined: views neither agent saw";
    write_png(s.out / ("gan_" + std::to_string(k) + ".png"),
              evaluation::gan_picture(truth_test.select({k}), panels[k], caption));
  }
  std::string md =
      "# GAN refinement (Fig. 5 / Fig. S6)\n\nEach agent explores for T = " + std::to_string(T) +
      " glimpses from a random start view; a pix2pix (U-Net generator, PatchGAN discriminator, "
      "cGAN + 100 L1, Adam 2e-4 / 0.5, instance norm) per agent learns to map its final decoded "
      "viewgrid, stitched into one " +
      std::to_string(po.channels) + "x" + std::to_string(po.height) + "x" +
      std::to_string(po.width) + " picture, to the truth, from " +
      std::to_string(train_items.size()) + " training viewgrids for " + std::to_string(g.epochs) +
      " epoch(s) (first-level filters " + std::to_string(g.filters) + ", depth " +
      std::to_string(po.generator_depth) + "). Measured on " + std::to_string(test_items.size()) +
      " test viewgrids: MSE x1000 (on 0..255 pictures / 255) and sharpness, the mean "
      "image-gradient magnitude over the truth's (1 = as sharp as the truth).\n\n"
      "| method | MSE raw | MSE refined | sharpness raw | sharpness refined | s / epoch |\n"
      "|---|---:|---:|---:|---:|---:|\n";
  std::string json = "{\n  \"glimpses\": " + std::to_string(T) +
                     ",\n  \"train_items\": " + std::to_string(train_items.size()) +
                     ",\n  \"test_items\": " + std::to_string(test_items.size()) +
                     ",\n  \"epochs\": " + std::to_string(g.epochs) +
                     ",\n  \"filters\": " + std::to_string(g.filters) +
                     ",\n  \"depth\": " + std::to_string(po.generator_depth) +
                     ",\n  \"seed\": " + std::to_string(g.seed) + ",\n  \"methods\": [";
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const GanRow& r = rows[k];
    using evaluation::format_number;
    md += "| " + r.method + " | " + format_number(r.raw_mse) + " | " +
          format_number(r.refined_mse) + " | " + format_number(r.raw_sharpness, "%.3f") + " | " +
          format_number(r.refined_sharpness, "%.3f") + " | " +
          format_number(r.seconds_per_epoch, "%.0f") + " |\n";
    json += std::string(k ? "," : "") + "\n    {\"method\": " + evaluation::json_string(r.method) +
            ", \"raw_mse_x1000\": " + evaluation::json_number(r.raw_mse) +
            ", \"refined_mse_x1000\": " + evaluation::json_number(r.refined_mse) +
            ", \"raw_sharpness\": " + evaluation::json_number(r.raw_sharpness) +
            ", \"refined_sharpness\": " + evaluation::json_number(r.refined_sharpness) +
            ", \"seconds_per_epoch\": " + evaluation::json_number(r.seconds_per_epoch) +
            ", \"last_epoch_l1\": " + evaluation::json_number(r.last_l1) + "}";
  }
  md += "\nPictures: gan_0.png ... gan_" + std::to_string(panels.size() - 1) +
        ".png (the first test viewgrids).\n";
  json += "\n  ]\n}\n";
  std::ofstream(s.out / "gan.md") << md;
  std::ofstream(s.out / "gan.json") << json;
  if (s.train.progress) std::fprintf(stderr, "\n%s", md.c_str());
  return rows;
}

}  // namespace lookaround::experiment
