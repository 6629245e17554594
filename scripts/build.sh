#!/usr/bin/env bash
# Configures and builds radiosity into build/ (Release, warnings are errors).
# Extra arguments go to cmake, e.g. bash scripts/build.sh -DRADIOSITY_BENCHMARKS=OFF
set -euo pipefail

readonly repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
readonly build_dir="${RADIOSITY_BUILD_DIR:-$repo_root/build}"
readonly jobs="${RADIOSITY_JOBS:-2}"

cmake -S "$repo_root" -B "$build_dir" -G Ninja \
  -DCMAKE_BUILD_TYPE=Release -DRADIOSITY_WERROR=ON "$@"
ninja -C "$build_dir" -j "$jobs"
