#!/usr/bin/env bash
# Installs what lookaround needs to build, test and run its examples on Debian 12.
# Runs apt-get directly as root, through sudo otherwise.
set -euo pipefail
packages=(
  cmake g++ make              # the toolchain
  libeigen3-dev               # the one dependency of the library
  catch2                      # tests
  libcli11-dev                # the example programs' flags (header-only)
  libstb-dev                  # PNG/JPEG out (examples, data tools)
  libpng-dev libjpeg62-turbo-dev  # PNG/JPEG in: decoders maintained for hostile files
  clang libclang-rt-14-dev    # the clang build and the libFuzzer targets (fuzz/, scripts/fuzz.sh)
  libhdf5-dev                 # the optional HDF5 dataset adapter (tested when present)
  libopencv-dev               # the optional OpenCV adapter (LOOKAROUND_WITH_OPENCV)
  libopenmpi-dev openmpi-bin  # the optional MPI adapter (LOOKAROUND_WITH_MPI)
  nlohmann-json3-dev          # JSON for the safetensors weights adapter (LOOKAROUND_WITH_SAFETENSORS)
  python3-dev python3-numpy pybind11-dev python3-pytest  # the Python module and its tests
  libbenchmark-dev            # benchmarks (optional)
  "$@"                        # extra packages a caller asks for (scripts/setup-benchmarks.sh)
)
as_root=()
[ "$(id -u)" -eq 0 ] || as_root=(sudo)
export DEBIAN_FRONTEND=noninteractive
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup-debian: installing ${missing[*]}"
  "${as_root[@]}" apt-get update -qq
  "${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup-debian: all packages present"
fi
