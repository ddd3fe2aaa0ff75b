#!/usr/bin/env bash
# ctest onnx.runtime: the ONNX export checked by a real runtime. For a sun360 and a modelnet
# model, test_adapters "[onnx]" records the C++ Agent's episodes (batch 1 and 8, 8 glimpses);
# lookaround_weights export-onnx writes both parts (onnx.checker accepts each); ONNX Runtime
# (npm onnxruntime-node) runs them and tools/weights/check_onnx.js compares logits, value,
# state (and prediction) at every glimpse to 1e-5 relative. Then damaged and foreign files given
# to each tool must be refused by name. Skips (77) without python3-onnx, node or npm.
set -euo pipefail
build=$(cd "${1:?usage: onnx_check.sh BUILD}" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
py=${LOOKAROUND_PYTHON:-/usr/bin/python3}
weights=$build/apps/weights/lookaround_weights
skip() {  # CI installs what this needs (.ci/run): there a skip would hide a failure
  if [ "${CI:-}" = true ]; then echo "onnx_check: $1 (CI=true: failing, not skipping)"; exit 1; fi
  echo "onnx_check: skipped: $1"
  exit 77
}
"$py" -c "import onnx" 2>/dev/null || skip "$py has no onnx module (apt-get install python3-onnx)"
command -v node >/dev/null || skip "no node (apt-get install nodejs npm)"
[ -x "$weights" ] && [ -x "$build/tests/adapters/test_adapters" ] ||
  skip "lookaround_weights or test_adapters not built in $build"
bash "$here/../../scripts/onnxruntime.sh" "$build" || skip "onnxruntime-node could not be installed"
export NODE_PATH="$build/onnxruntime/node_modules"

out=$build/tests/adapters/onnx
"$build/tests/adapters/test_adapters" "[onnx]"
for m in sun360 modelnet; do
  for part in act step; do
    "$weights" export-onnx "$out/$m.safetensors" "$out/${m}_$part.onnx" --part "$part"
    node "$here/check_onnx.js" "$out/${m}_$part.onnx" "$out/${m}_episode_b1.safetensors" \
      "$out/${m}_episode_b8.safetensors"
  done
done
"$py" "$here/export_onnx.py" --check "$out/sun360_step.onnx"

# Damaged and foreign inputs: each tool names the problem (exit 1), none crashes.
refused() {  # refused PATTERN COMMAND...: the command fails and its message has PATTERN
  local pattern=$1 msg rc=0
  shift
  msg=$("$@" 2>&1) || rc=$?
  if [ "$rc" -ne 1 ] || ! grep -qF -- "$pattern" <<<"$msg"; then
    echo "onnx_check: expected exit 1 and '$pattern' from: $*"; echo "got exit $rc: $msg"; exit 1
  fi
  echo "refused as expected: $(head -c 160 <<<"$msg" | head -1)"
}
head -c 100000 "$out/sun360_act.onnx" >"$out/damaged.onnx"
head -c 5000 "$out/sun360.safetensors" >"$out/damaged.safetensors"
refused "an ONNX model, not safetensors" "$weights" export-onnx "$out/sun360_act.onnx" "$out/x.onnx"
refused "an ONNX model, not safetensors" "$weights" import "$out/sun360_act.onnx" "$out/x.ckpt"
refused "damaged.safetensors: safetensors: " "$weights" export-onnx "$out/damaged.safetensors" \
  "$out/x.onnx"
refused "not a safetensors file" "$py" "$here/export_onnx.py" "$out/damaged.safetensors" "$out/x.onnx"
refused "not a safetensors file" "$py" "$here/export_onnx.py" "$out/sun360_act.onnx" "$out/x.onnx"
refused "not an ONNX model" "$py" "$here/export_onnx.py" --check "$out/damaged.onnx"
refused "not an ONNX model" "$py" "$here/export_onnx.py" --check "$out/sun360.safetensors"
refused "ONNX Runtime cannot load it" node "$here/check_onnx.js" "$out/damaged.onnx" \
  "$out/sun360_episode_b1.safetensors"
refused "ONNX Runtime cannot load it" node "$here/check_onnx.js" "$out/sun360.safetensors" \
  "$out/sun360_episode_b1.safetensors"
refused "not a safetensors file" node "$here/check_onnx.js" "$out/sun360_act.onnx" \
  "$out/damaged.safetensors"
[ ! -e "$out/x.onnx" ] || { echo "onnx_check: a refused export left $out/x.onnx"; exit 1; }
echo "onnx_check: passed"
