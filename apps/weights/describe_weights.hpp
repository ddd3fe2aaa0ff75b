// What lookaround_weights and lookaround_inspect print about a weights file (safetensors or a
// native checkpoint), and the geometries the programs build models for.
#pragma once

#include <cstdio>
#include <filesystem>
#include <lookaround/adapters/model_weights.hpp>
#include <string>

namespace lookaround::apps {

/// Calls f.template operator()<G, A>() for the named geometry and action space the predicate
/// accepts first; false when none does.
template <class Pred, class F>
bool with_known_model(Pred&& accept, F&& f) {
  bool done = false;
  auto one = [&]<class G, class A>() {
    if (!done && accept.template operator()<G, A>()) {
      f.template operator()<G, A>();
      done = true;
    }
  };
  auto both = [&]<class G>() {
    one.template operator()<G, paper_actions>();
    one.template operator()<G, published_code_actions>();
  };
  both.template operator()<sun360>();
  both.template operator()<modelnet>();
  both.template operator()<sun360_16>();
  both.template operator()<modelnet_16>();
  return done;
}

inline std::string megabytes(std::uint64_t bytes) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f MB", static_cast<double>(bytes) / 1e6);
  return b;
}

inline void describe_safetensors(const std::filesystem::path& path,
                                 const adapters::WeightsOptions& o) {
  const adapters::SafetensorsFile f(path);
  const auto& v = f.view();
  std::printf("%s: safetensors, %zu tensors, %s\n", path.string().c_str(), v.tensors.size(),
              megabytes(f.size()).c_str());
  for (const auto& [k, val] : v.metadata)
    std::printf("  metadata %s = %s\n", k.c_str(), val.c_str());
  const auto l = adapters::layout_of(v, o);
  if (!l.channels) {
    std::printf("  not the published look-around network (no sense_im.0.weight)\n");
  } else {
    for (const auto& n : l.notes()) std::printf("  network: %s\n", n.c_str());
    std::printf("  geometry: %s\n", l.describe_geometry().c_str());
    const auto fits = l.known_fits();
    if (fits.empty()) std::printf("  fits none of sun360, modelnet, sun360_16, modelnet_16\n");
    for (const auto& fit : fits) std::printf("  fits %s\n", fit.c_str());
  }
  for (const auto& t : v.tensors)
    std::printf("  %-36s %-5s %s\n", t.name.c_str(), t.dtype.c_str(), t.shape_string().c_str());
}

inline void describe_checkpoint(const std::filesystem::path& path) {
  const auto shape = adapters::peek_checkpoint_shape(path);
  std::printf("%s: lookaround checkpoint for %s, %s\n", path.string().c_str(),
              shape.describe().c_str(), megabytes(std::filesystem::file_size(path)).c_str());
  auto show = [&](const auto& ck) {
    std::size_t adam = 0;
    for (const auto& [k, val] : ck.meta) {
      if (k.starts_with("adam."))
        ++adam;
      else if (k == "rng")
        std::printf("  meta rng = (random generator state)\n");
      else
        std::printf("  meta %s = %s\n", k.c_str(), val.c_str());
    }
    if (adam) std::printf("  optimizer state: %zu entries\n", adam);
    for (const auto& [name, t] : ck.tensors)
      if (!name.starts_with("adam."))
        std::printf("  %-36s %ldx%ld\n", name.c_str(), static_cast<long>(t.rows()),
                    static_cast<long>(t.cols()));
  };
  if (shape.scalar_bytes == 8)
    show(model::load_checkpoint<double>(path, shape));
  else
    show(model::load_checkpoint<float>(path, shape));
  bool known = with_known_model(
      [&]<class G, class A>() {
        return model::checkpoint_shape<G, A, float>() == shape ||
               model::checkpoint_shape<G, A, double>() == shape;
      },
      [&]<class G, class A>() {
        std::printf("  fits %s\n", G::elevations == 4
                                       ? (G::height == 32 ? "sun360" : "sun360_16")
                                       : (G::height == 32 ? "modelnet" : "modelnet_16"));
      });
  if (!known) std::printf("  fits none of sun360, modelnet, sun360_16, modelnet_16\n");
}

}  // namespace lookaround::apps
