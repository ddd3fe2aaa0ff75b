#!/usr/bin/env bash
# Installs what benchmarks/compare_pytorch.py needs on Debian 12 besides scripts/setup-debian.sh:
# PyTorch and an optimised BLAS for it. Without libopenblas0-pthread Debian's python3-torch runs
# on the reference BLAS, ~10x slower, and no comparison against it means anything.
set -euo pipefail
cd "$(dirname "$0")/.."
# python3-torch: the comparison's other side; libopenblas0-pthread: the BLAS it should run with.
bash scripts/setup-debian.sh python3-torch libopenblas0-pthread
# libopenblas0-pthread registers itself as libblas.so.3 with a higher priority than the
# reference BLAS; say which one is selected.
update-alternatives --query libblas.so.3-x86_64-linux-gnu 2>/dev/null | grep '^Value:' || true
