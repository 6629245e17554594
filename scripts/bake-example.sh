#!/usr/bin/env bash
# From a fresh Debian 12 machine to a baked Cornell box: installs, builds, bakes into
# out/cornell_box and says where the results are.
set -euo pipefail

readonly repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo_root"

bash scripts/install-deps.sh
bash scripts/build.sh
build/service/radiosity bake examples/cornell_box.gltf --out out/cornell_box

cat <<DONE

Results in $repo_root/out/cornell_box:
  scene.glb               the scene with TEXCOORD_1 and lightmap references (open in any glTF viewer)
  lightmaps/page_000.exr  HDR lightmap page(s): irradiance in lux, linear Rec.709
  report.json             counts, plan, convergence series, timings, peak memory
  convergence.svg         unshot fraction against time
  preview.png             a tone-mapped view from the scene camera
Illuminance at points:  build/service/radiosity illuminance out/cornell_box --points FILE.csv
DONE
