#!/usr/bin/env bash
# Installs what benchmarks/compare_pytorch.py needs on Debian 12 besides scripts/setup-debian.sh:
# PyTorch and an optimised BLAS for it. Without libopenblas0-pthread Debian's python3-torch runs
# on the reference BLAS, ~10x slower, and no comparison against it means anything.
set -euo pipefail
packages=(
  python3-torch            # the comparison's other side
  libopenblas0-pthread     # the BLAS PyTorch should run with (via libblas.so.3 alternatives)
  libbenchmark-dev         # Google Benchmark, for benchmarks/layers
)
as_root=()
[ "$(id -u)" -eq 0 ] || as_root=(sudo)
export DEBIAN_FRONTEND=noninteractive
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup-benchmarks: installing ${missing[*]}"
  "${as_root[@]}" apt-get update -qq
  "${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup-benchmarks: all packages present"
fi
# libopenblas0-pthread registers itself as libblas.so.3 with a higher priority than the
# reference BLAS; say which one is selected.
update-alternatives --query libblas.so.3-x86_64-linux-gnu 2>/dev/null | grep '^Value:' || true
