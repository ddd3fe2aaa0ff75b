// The convergence plot of the paper's Fig. S3: validation error per training epoch, one line per
// method, drawn with the error plot's axes and legend.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lookaround/evaluation/error_plot.hpp"

namespace lookaround::evaluation {

/// One method's curve: its name and the validation error after each epoch (epoch 1 first).
struct Curve {
  std::string name;
  std::vector<double> values;
};

/// The first epoch (1-based) at which `values` is at or below `target`; 0 when it never is.
inline int first_epoch_at_or_below(const std::vector<double>& values, double target) {
  for (std::size_t k = 0; k < values.size(); ++k)
    if (values[k] <= target) return static_cast<int>(k) + 1;
  return 0;
}

/// The convergence plot's axes and labels (Fig. S3).
inline PlotOptions convergence_plot_options() {
  PlotOptions o;
  o.title = "validation error per epoch";
  o.x_label = "epoch";
  return o;
}

/// The plot as an RGB image; values are drawn as given (scale them first, e.g. x 1000).
inline Image convergence_plot(const std::vector<Curve>& curves,
                              const PlotOptions& o = convergence_plot_options()) {
  Results r;
  for (const auto& c : curves) {
    if (c.values.empty())
      throw std::invalid_argument("convergence_plot: the curve '" + c.name + "' has no epochs");
    MethodResult m;
    m.per_t = c.values;
    m.average = c.values.back();
    r.set(c.name, std::move(m));
  }
  return error_plot(r, o);
}

/// Writes the validation-error-per-epoch plot (Fig. S3) as PNG.
inline void write_convergence_plot(const std::filesystem::path& path,
                                   const std::vector<Curve>& curves,
                                   const PlotOptions& o = convergence_plot_options()) {
  write_png(path, convergence_plot(curves, o));
}

}  // namespace lookaround::evaluation
