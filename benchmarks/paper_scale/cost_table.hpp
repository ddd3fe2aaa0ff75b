// The cost of a phase-2 training iteration as the work grows: view size (32x32 and 64x64, the
// same SUN360 viewgrid of 4 x 8 views declared with bigger views), T and batch.
#pragma once

#include <cstdio>
#include <lookaround/geometry/geometry.hpp>
#include <vector>

#include "step_timer.hpp"

namespace lookaround::bench {

/// SUN360's angles with 64x64 views: the encoder gains a pooling and the decoder an
/// up-convolution (Geometry::scale_steps), the model's shapes follow from the geometry.
using sun360_64 = Geometry<4, 8, 64, 64, 3, FirstAzimuthDeg<45>>;

struct CostTableOptions {
  int repeats = 2;
  nn::Precision precision = nn::Precision::fp32;
  bool views32 = true, views64 = true;
};

namespace detail {
// One view size's rows: T (4, 8) by batch (8..128), each cell's seconds per iteration and per
// episode, the episode's cost against batch 8's at the same T, and per glimpse.
template <ViewgridGeometry G>
void cost_rows(const CostTableOptions& o) {
  for (int t : {4, 8}) {
    double first = 0;
    for (int b : {8, 16, 32, 64, 128}) {
      const StepTime s = time_step<G>({.glimpses = t,
                                       .batch = b,
                                       .pieces = 0,
                                       .precision = o.precision,
                                       .warmups = 1,
                                       .repeats = o.repeats});
      const double item = s.seconds / b;
      if (b == 8) first = item;
      std::printf("| %dx%d | %d | %d | %.3f | %.2f | %.2f | %.2f |\n", G::height, G::width, t, b,
                  s.seconds, 1e3 * item, 1e3 * item / t, item / first);
      std::fflush(stdout);
    }
  }
}
}  // namespace detail

/// Prints the table, one row per cell, as each is measured.
inline void print_cost_table(const CostTableOptions& o) {
  std::printf(
      "## Measured: one phase-2 iteration (sun360 angles, SENSE and FUSE frozen, %s), 1 "
      "warm-up then the median of %d\n\n",
      o.precision == nn::Precision::bf16 ? "bf16" : "fp32", o.repeats);
  std::puts(
      "| view | T | batch | s / iteration | ms / episode | ms / episode / glimpse | episode "
      "cost vs batch 8 |");
  std::puts("|---|---:|---:|---:|---:|---:|---:|");
  if (o.views32) detail::cost_rows<sun360>(o);
  if (o.views64) detail::cost_rows<sun360_64>(o);
}

}  // namespace lookaround::bench
