#!/usr/bin/env bash
# Installs ONNX Runtime for Node (npm onnxruntime-node, its CPU binary inside the package) under
# BUILD/onnxruntime, once: what tools/weights/check_onnx.js runs exported policies with.
# --ignore-scripts: its install script fetches CUDA files from outside, which is neither needed
# nor reachable here (DESIGN.md §13). Nothing is committed: the folder is under the build tree.
#   bash scripts/onnxruntime.sh BUILD      then NODE_PATH=BUILD/onnxruntime/node_modules
set -euo pipefail
build=${1:?usage: scripts/onnxruntime.sh BUILD}
version=1.30.0
dir="$build/onnxruntime"
if [ -f "$dir/node_modules/onnxruntime-node/package.json" ] &&
   grep -q "\"version\": \"$version\"" "$dir/node_modules/onnxruntime-node/package.json"; then
  exit 0
fi
command -v npm >/dev/null || { echo "onnxruntime.sh: npm not found (apt-get install npm)" >&2; exit 1; }
mkdir -p "$dir"
echo "onnxruntime.sh: npm install --ignore-scripts onnxruntime-node@$version into $dir"
npm install --ignore-scripts --no-audit --no-fund --loglevel=error --prefix "$dir" \
  "onnxruntime-node@$version"
