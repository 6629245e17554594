#!/usr/bin/env bash
# Bakes examples/cornell_box.gltf through a job spec (texel_density, lightmap_checker) and runs
# the three.js recipe test (three_lightmap.mjs) on the result.
# Usage: three_lightmap_test.sh RADIOSITY SOURCE_DIR WORK_DIR. Exit 77 (skipped) when three is
# not installed, except under CI=true, where a missing tool is a failure.
set -euo pipefail
radiosity=$1
source_dir=$2
work=$3/three_lightmap
rm -rf "$work"
mkdir -p "$work"
cat > "$work/job.json" <<'JSON'
{"texel_density": 100, "lightmap_checker": true, "residual": 0.05, "threads": 2}
JSON
"$radiosity" bake "$source_dir/examples/cornell_box.gltf" --out "$work/bake" --config "$work/job.json" > "$work/bake.log" 2>&1 ||
  { cat "$work/bake.log"; exit 1; }
for f in scene.glb lightmaps/page_000.exr lightmaps/page_000.rgbm.png lightmaps/checker_000.png; do
  [[ -f "$work/bake/$f" ]] || { echo "the bake wrote no $f"; exit 1; }
done
rc=0
node "$source_dir/tests/tools/three_lightmap.mjs" "$work/bake" || rc=$?
if [[ $rc -eq 77 && "${CI:-}" == "true" ]]; then
  echo "three missing on CI: run npm install in tests/tools"
  exit 1
fi
exit $rc
