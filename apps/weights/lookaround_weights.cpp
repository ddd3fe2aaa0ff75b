// lookaround_weights: weights between PyTorch and lookaround. inspect a safetensors file or a
// checkpoint, import safetensors (the published network's state_dict) into a native checkpoint,
// export a checkpoint to safetensors that PyTorch's load_state_dict(strict=True) takes, export the
// deployed policy as an ONNX model (through tools/weights/export_onnx.py and python3-onnx).
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "describe_weights.hpp"
#include "export_onnx.hpp"

using namespace lookaround;
namespace fs = std::filesystem;

namespace {
const char* usage =
    "usage: lookaround_weights inspect FILE [--strip-prefix P]\n"
    "       lookaround_weights import IN.safetensors OUT.ckpt [--strip-prefix P]\n"
    "       lookaround_weights export IN.ckpt OUT.safetensors\n"
    "       lookaround_weights export-onnx IN OUT.onnx [--part act|step] [--strip-prefix P]\n"
    "\n"
    "inspect  names, dtypes and shapes of a safetensors file or a lookaround checkpoint, the\n"
    "         variant of the published network it holds and the geometries it fits\n"
    "import   a safetensors file of the published network (tools/weights/convert_published.py\n"
    "         makes one from a published .net/.pth) -> a lookaround checkpoint; the geometry\n"
    "         (sun360, modelnet, sun360_16, modelnet_16; 5x5 or 3x5 actions) follows from the\n"
    "         shapes; ACT/critic without the time input, an LSTM named lstm.* and a decoder on h\n"
    "         (recorded as __metadata__ normalize_decoder_input=false) are mapped\n"
    "export   a lookaround checkpoint -> safetensors under the published names and shapes\n"
    "export-onnx  a checkpoint or safetensors file -> ONNX (opset 13, dynamic batch), built by\n"
    "         tools/weights/export_onnx.py with python3-onnx and checked by onnx.checker:\n"
    "         --part act (default): view, proprioception, time, h, c in; logits, probabilities,\n"
    "         value, h_out, c_out out; --part step adds the prediction (DECODE)\n"
    "\n"
    "  --strip-prefix P   remove P from every tensor name first (module. is removed unasked)\n"
    "  environment: LOOKAROUND_PYTHON (default /usr/bin/python3), LOOKAROUND_EXPORT_ONNX\n"
    "\n"
    "exit status: 0 done, 1 error (the message names the tensor or field), 2 bad command line\n";

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

int run(int argc, char** argv) {
  std::vector<std::string> args;
  adapters::WeightsOptions o;
  std::string part = "act";
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--help" || a == "-h") {
      std::fputs(usage, stdout);
      return 0;
    }
    if (a == "--strip-prefix") {
      if (k + 1 >= argc) throw UsageError("--strip-prefix needs a value");
      o.strip_prefix = argv[++k];
    } else if (a == "--part") {
      if (k + 1 >= argc) throw UsageError("--part needs act or step");
      part = argv[++k];
      if (part != "act" && part != "step") throw UsageError("--part is act or step, not " + part);
    } else if (a.starts_with("--")) {
      throw UsageError("unknown option " + a);
    } else {
      args.push_back(a);
    }
  }
  if (args.empty()) throw UsageError("no command");
  const std::string cmd = args[0];
  if (args.size() >= 2 && cmd != "export-onnx") apps::refuse_onnx_input(args[1]);
  if (cmd == "export-onnx" && args.size() == 3) {
    apps::export_onnx(args[1], args[2], part, o);
    return 0;
  }
  if (cmd == "inspect" && args.size() == 2) {
    if (adapters::is_native_checkpoint(args[1]))
      apps::describe_checkpoint(args[1]);
    else
      apps::describe_safetensors(args[1], o);
    return 0;
  }
  if (cmd == "import" && args.size() == 3) {
    const auto l = adapters::weights_layout(args[1], o);
    if (!l.channels)
      throw std::runtime_error(args[1] +
                               ": not the published look-around network (no sense_im.0.weight)");
    const bool ok = apps::with_known_model(
        [&]<class G, class A>() { return l.template fits<G, A>(); },
        [&]<class G, class A>() {
          for (const auto& n : adapters::import_safetensors<G, A>(args[1], args[2], o))
            std::printf("%s\n", n.c_str());
        });
    if (!ok)
      throw std::runtime_error(args[1] + ": a network for " + l.describe_geometry() +
                               ", which none of sun360, modelnet, sun360_16, modelnet_16 fits");
    std::printf("wrote %s\n", args[2].c_str());
    return 0;
  }
  if (cmd == "export" && args.size() == 3) {
    const auto shape = adapters::peek_checkpoint_shape(args[1]);
    const bool ok = apps::with_known_model(
        [&]<class G, class A>() { return model::checkpoint_shape<G, A, float>() == shape; },
        [&]<class G, class A>() { adapters::export_safetensors<G, A>(args[1], args[2]); });
    if (!ok)
      throw std::runtime_error(
          args[1] + ": a checkpoint for " + shape.describe() +
          ", which none of sun360, modelnet, sun360_16, modelnet_16 (float) fits");
    std::printf("wrote %s\n", args[2].c_str());
    return 0;
  }
  throw UsageError("bad command line for '" + cmd + "'");
}
}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "lookaround_weights: %s\n\n%s", e.what(), usage);
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lookaround_weights: %s\n", e.what());
    return 1;
  }
}
