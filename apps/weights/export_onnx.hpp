// lookaround_weights export-onnx: a checkpoint or safetensors file -> an ONNX model of the deployed
// policy. The weights are read and checked here (every variant the importer maps), written as
// lookaround's own safetensors export, and handed to tools/weights/export_onnx.py, which builds
// the graph with python3-onnx (a maintained ONNX library) and runs onnx.checker on it.
#pragma once

#include <spawn.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "describe_weights.hpp"

extern char** environ;

namespace lookaround::apps {

/// True when a file starts as an ONNX ModelProto does: ir_version (field 1, a small varint), then
/// producer_name, producer_version, domain, graph or opset_import.
inline bool looks_like_onnx(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char b[3] = {};
  in.read(reinterpret_cast<char*>(b), 3);
  return in && b[0] == 0x08 && b[1] >= 1 && b[1] <= 30 &&
         (b[2] == 0x12 || b[2] == 0x1a || b[2] == 0x22 || b[2] == 0x3a || b[2] == 0x42);
}

inline void refuse_onnx_input(const std::filesystem::path& path) {
  if (looks_like_onnx(path))
    throw std::runtime_error(path.string() +
                             ": an ONNX model, not safetensors or a lookaround checkpoint "
                             "(lookaround writes ONNX with export-onnx; it reads neither back)");
}

/// The exporter script: $LOOKAROUND_EXPORT_ONNX, the source tree's, or the installed copy.
inline std::filesystem::path export_onnx_script() {
  if (const char* e = std::getenv("LOOKAROUND_EXPORT_ONNX")) return e;
  for (const char* p : {LOOKAROUND_SOURCE_TOOLS "/weights/export_onnx.py",
                        LOOKAROUND_INSTALLED_TOOLS "/weights/export_onnx.py"})
    if (std::filesystem::exists(p)) return p;
  throw std::runtime_error(
      "export-onnx: tools/weights/export_onnx.py not found (set LOOKAROUND_EXPORT_ONNX)");
}

/// Writes `in`'s policy as ONNX; part "act" (one glimpse: logits, value, state) or "step" (the
/// same plus DECODE's prediction).
inline void export_onnx(const std::filesystem::path& in, const std::filesystem::path& out,
                        const std::string& part, const adapters::WeightsOptions& o) {
  if (!LOOKAROUND_HAVE_ONNX)
    throw std::runtime_error("export-onnx: built with LOOKAROUND_WITH_ONNX=OFF");
  refuse_onnx_input(in);
  const std::filesystem::path tmp = out.string() + ".weights.tmp";
  if (adapters::is_native_checkpoint(in)) {
    const auto shape = adapters::peek_checkpoint_shape(in);
    if (!with_known_model(
            [&]<class G, class A>() { return model::checkpoint_shape<G, A, float>() == shape; },
            [&]<class G, class A>() { adapters::export_safetensors<G, A>(in, tmp); }))
      throw std::runtime_error(in.string() + ": a checkpoint for " + shape.describe() +
                               ", which none of sun360, modelnet, sun360_16, modelnet_16 fits");
  } else {
    const auto l = adapters::weights_layout(in, o);
    if (!l.channels)
      throw std::runtime_error(in.string() +
                               ": not the published look-around network (no sense_im.0.weight)");
    if (!with_known_model([&]<class G, class A>() { return l.template fits<G, A>(); },
                          [&]<class G, class A>() {
                            model::LookAroundModel<G, A, float> m(adapters::options_for(l));
                            const auto w = adapters::load_model_weights(m, in, o);
                            adapters::save_safetensors(m, tmp, w.metadata);
                          }))
      throw std::runtime_error(in.string() + ": a network for " + l.describe_geometry() +
                               ", which none of sun360, modelnet, sun360_16, modelnet_16 fits");
  }
  const char* python = std::getenv("LOOKAROUND_PYTHON");
  std::vector<std::string> args = {python ? python : "/usr/bin/python3",
                                   export_onnx_script().string(),
                                   tmp.string(),
                                   out.string(),
                                   "--part",
                                   part};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  int status = 0;
  const int spawned = posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ);
  if (spawned == 0) waitpid(pid, &status, 0);
  std::filesystem::remove(tmp);
  if (spawned != 0)
    throw std::runtime_error("export-onnx: cannot run " + args[0] +
                             " (set LOOKAROUND_PYTHON to a python3 with python3-onnx)");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("export-onnx: " + args[1] + " failed (its message is above)");
}

}  // namespace lookaround::apps
