// Episode pictures like the paper's Fig. 4: the ground-truth viewgrid, then the prediction after
// each glimpse (rolled back from the agent's frame to absolute azimuths so the rows line up with
// the truth), the current glimpse outlined in red and earlier ones in yellow; several methods'
// pictures side by side, and the rule that picks the episodes drawn (nearest the median).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "lookaround/evaluation/error_plot.hpp"
#include "lookaround/evaluation/evaluator.hpp"
#include "lookaround/io/png.hpp"

namespace lookaround::evaluation {

/// The median of `x` (the mean of the two middle values for an even count); NaN when empty.
inline double median(std::vector<double> x) {
  if (x.empty()) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t h = x.size() / 2;
  std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(h), x.end());
  if (x.size() % 2) return x[h];
  const double upper = x[h];
  return 0.5 * (upper + *std::max_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(h)));
}

/// One recorded episode, every viewgrid in absolute azimuths.
template <ViewgridGeometry G>
struct EpisodeRecord {
  ViewgridBatch<G, std::uint8_t> truth;                     ///< one viewgrid
  std::vector<ViewgridBatch<G, std::uint8_t>> predictions;  ///< after glimpse 1, ..., T
  std::vector<GridPosition> positions;                      ///< absolute view of each glimpse
  std::vector<double> errors;                               ///< MSE after each glimpse
};

/// Runs one episode per (item, start) pair and records it (same protocol as the evaluator:
/// evaluation mode, seen views pasted in when options.memorize).
template <model::CompletionModel M, class Policy, ViewgridGeometry G = typename M::geometry,
          ActionSpaceType A = typename M::actions, class S = typename M::Scalar>
std::vector<EpisodeRecord<G>> record_episodes(
    M& model, const ViewgridBatch<G, std::uint8_t>& viewgrids, std::span<const std::size_t> items,
    std::span<const GridPosition> starts, const std::array<double, G::channels>& mean,
    Policy&& policy, const EvaluationOptions& options = {}) {
  using Env = LookAroundEnv<G, A, S>;
  static_assert(policies::ExplorationPolicy<std::remove_cvref_t<Policy>, Env, S>,
                "record_episodes: the policy must satisfy ExplorationPolicy");
  if (items.size() != starts.size())
    throw std::invalid_argument("record_episodes: " + std::to_string(items.size()) + " items but " +
                                std::to_string(starts.size()) + " start views");
  if (options.episode_length < 1)
    throw std::invalid_argument("record_episodes: episode_length must be >= 1");
  for (std::size_t i : items)
    if (i >= viewgrids.size())
      throw std::out_of_range("record_episodes: item " + std::to_string(i) + " of " +
                              std::to_string(viewgrids.size()));
  std::vector<EpisodeRecord<G>> out;
  if (items.empty()) return out;
  const std::vector<std::size_t> picked(items.begin(), items.end());
  const auto truth = viewgrids.select(picked);
  const auto batch = preprocess<S>(truth, mean);
  Env env(batch);
  env.reset(starts);  // checks the start views
  model.set_training(false);
  Rng rng(options.seed);
  rollout::Rollout<G, A, S, M> episode;
  const int T = options.episode_length;
  rollout::RolloutOptions ro;
  ro.glimpses = T;
  ro.memorize = options.memorize;
  episode.run(model, env, policy, rng, ro);
  std::vector<S> agent(G::grid_size);
  for (std::size_t b = 0; b < picked.size(); ++b) {
    EpisodeRecord<G> r;
    r.truth = truth.select({b});
    GridPosition p = starts[b];
    for (int t = 0; t < T; ++t) {
      if (t > 0) p = A::template move<G>(p, episode.actions[static_cast<std::size_t>(t - 1)][b]);
      r.positions.push_back(p);
      const auto& pred = episode.steps[static_cast<std::size_t>(t)].prediction;
      const S* row = pred.data() + b * static_cast<std::size_t>(G::grid_size);
      ViewgridBatch<G, S> absolute(1);
      env.to_absolute(b, row, absolute.data());  // agent frame -> absolute
      r.predictions.push_back(deprocess(absolute, mean));
      r.errors.push_back(static_cast<double>(
          episode.errors[static_cast<std::size_t>(t)](static_cast<Eigen::Index>(b), 0)));
    }
    out.push_back(std::move(r));
  }
  return out;
}

/// How an episode picture (Fig. 4) is laid out.
struct EpisodePictureOptions {
  int scale = 2;       ///< pixels per view pixel
  int separator = 2;   ///< pixels between views
  int row_gap = 10;    ///< pixels between viewgrids
  int font_scale = 2;  ///< label size
  bool labels = true;  ///< "truth", "t=1 err 12.34" (MSE x 1000) left of each row
};

/// The picture of one episode (RGB; gray views are replicated into the three channels).
template <ViewgridGeometry G>
Image episode_picture(const EpisodeRecord<G>& r, const EpisodePictureOptions& o = {}) {
  if (r.truth.size() != 1 || r.predictions.size() != r.positions.size() ||
      r.errors.size() != r.positions.size())
    throw std::invalid_argument("episode_picture: an inconsistent episode record");
  const int s = std::max(1, o.scale), sep = std::max(1, o.separator),
            fs = std::max(1, o.font_scale);
  ViewgridPictureOptions vo;
  vo.scale = s;
  vo.separator = sep;
  vo.separator_colour = {40};
  auto rgb = [](const Image& img) {
    if (img.channels == 3) return img;
    Image out(img.width, img.height, 3);
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x)
        for (int c = 0; c < 3; ++c) out.at(x, y, c) = img.at(x, y, std::min(c, img.channels - 1));
    return out;
  };
  std::vector<Image> rows{rgb(viewgrid_image(r.truth, 0, vo))};
  std::vector<std::string> names{"truth"};
  const int vw = G::width * s, vh = G::height * s;
  auto outline = [&](Image& img, GridPosition p, const std::vector<std::uint8_t>& colour, int w) {
    const int x = p.azimuth * (vw + sep), y = (G::elevations - 1 - p.elevation) * (vh + sep);
    draw_rectangle(img, x, y, x + vw + 2 * sep, y + vh + 2 * sep, colour, w);
  };
  for (std::size_t t = 0; t < r.predictions.size(); ++t) {
    Image img = rgb(viewgrid_image(r.predictions[t], 0, vo));
    for (std::size_t k = 0; k < t; ++k) outline(img, r.positions[k], {255, 220, 0}, sep);
    outline(img, r.positions[t], {255, 0, 0}, sep + 1);
    rows.push_back(std::move(img));
    char label[64];
    std::snprintf(label, sizeof label, "t=%zu\nerr\n%.2f", t + 1, r.errors[t] * 1000.0);
    names.push_back(label);
  }
  int label_w = 0;
  if (o.labels) {
    for (const std::string& name : names)
      for (std::size_t a = 0, b; a <= name.size(); a = b + 1) {
        b = std::min(name.find('\n', a), name.size());
        label_w = std::max(label_w, detail::text_width(name.substr(a, b - a), fs) + 16);
      }
  }
  const int gap = std::max(0, o.row_gap);
  Image pic(label_w + rows[0].width, static_cast<int>(rows.size()) * (rows[0].height + gap) - gap,
            3, 255);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const int y = static_cast<int>(k) * (rows[0].height + gap);
    blit(pic, rows[k], label_w, y);
    if (o.labels) draw_text(pic, 6, y + 4, names[k], {0, 0, 0}, fs);
  }
  return pic;
}

/// The pictures of one episode under several methods side by side, each headed by its name, a
/// caption (lines) above them all.
inline Image side_by_side(const std::vector<std::pair<std::string, Image>>& pictures,
                          const std::string& caption, int font_scale = 2) {
  if (pictures.empty()) throw std::invalid_argument("side_by_side: no pictures");
  const int fs = std::max(1, font_scale), line = 8 * fs + 4, gap = 24;
  int lines = 1, width = -gap, height = 0;
  for (char c : caption) lines += c == '\n';
  for (const auto& [name, img] : pictures) {
    width += img.width + gap;
    height = std::max(height, img.height);
  }
  int caption_w = 0;
  for (std::size_t a = 0, b; a <= caption.size(); a = b + 1) {
    b = std::min(caption.find('\n', a), caption.size());
    caption_w = std::max(caption_w, detail::text_width(caption.substr(a, b - a), fs));
  }
  const int top = 8 + lines * line + 16, head = line + 6;
  Image out(std::max(width, caption_w) + 16, top + head + height + 8, 3, 255);
  draw_text(out, 8, 8, caption, {0, 0, 0}, fs);
  int x = 8;
  for (const auto& [name, img] : pictures) {
    if (img.channels != 3) throw std::invalid_argument("side_by_side: pictures must be RGB");
    draw_text(out, x, top, name, {0, 0, 0}, fs);
    blit(out, img, x, top + head);
    x += img.width + gap;
  }
  return out;
}

/// Which k episodes to draw, by rule: the indices of the k `errors` nearest their median (the
/// mean of the two middle values for an even count), nearest first, a tie to the lower index.
/// Throws on a non-finite error.
inline std::vector<std::size_t> nearest_median(const std::vector<double>& errors, std::size_t k) {
  for (double e : errors)
    if (!std::isfinite(e)) throw std::invalid_argument("nearest_median: a non-finite error");
  std::vector<std::size_t> order(errors.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  if (errors.empty()) return order;
  const double m = median(errors);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return std::abs(errors[a] - m) < std::abs(errors[b] - m);
  });
  order.resize(std::min(k, order.size()));
  return order;
}

/// Writes one episode picture (Fig. 4) as PNG.
template <ViewgridGeometry G>
void write_episode_png(const std::filesystem::path& path, const EpisodeRecord<G>& record,
                       const EpisodePictureOptions& options = {}) {
  write_png(path, episode_picture(record, options));
}

}  // namespace lookaround::evaluation
