#!/usr/bin/env bash
# Bakes the scenes a refactoring must leave byte for byte unchanged with one `radiosity` binary,
# for compare.py to set beside another's:
#   bash tests/bench/same_outputs/run.sh OLD_BIN out/old && bash tests/bench/same_outputs/run.sh NEW_BIN out/new
#   python3 tests/bench/same_outputs/compare.py out/old out/new
# Cornell box in each basis, gathering, --links all, four_sample, paged; the classroom in each
# basis and gathering at the Radiance reference's 400 points; a generated 10k building (seed 1)
# default and a 2k one (seed 3) paged, under a budget and quadratic. About an hour on 2 cores.
set -u
bin="$(realpath "$1")"; root="$2"; mkdir -p "$root"; root="$(realpath "$root")"
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
data="$repo/tests/data"; work="$root/inputs"; mkdir -p "$work"
generator="${GENERATE_BUILDING:-$repo/build/tests/generate_building}"
cut -d, -f1-6 "$data/references/classroom_work_plane_radiance_ab6.csv" > "$work/classroom_points.csv"
"$generator" --seed 1 --target-triangles 10000 --out "$work/building10k.glb" \
  --ies "$data/photometry/ies/mgf_luminar.ies" --points "$work/building10k_points.csv" > /dev/null
"$generator" --seed 3 --target-triangles 2000 --out "$work/building2k.glb" \
  --ies "$data/photometry/ies/mgf_luminar.ies" --points "$work/building2k_points.csv" > /dev/null
bake() {
  local name="$1"; shift; local t0=$SECONDS
  "$bin" bake "$@" --out "$root/$name" --threads 2 > "$root/$name.stdout" 2> "$root/$name.stderr"
  echo "$name rc=$? $((SECONDS - t0)) s"
}
cornell="$data/scenes/cornell_box.gltf" classroom="$data/scenes/classroom.glb"
bake cornell_haar "$cornell" --basis haar
bake cornell_linear "$cornell" --basis linear
bake cornell_quadratic "$cornell" --basis quadratic
bake cornell_gathering "$cornell" --solver gathering
bake cornell_paged "$cornell" --mesh-cache 1MiB
bake cornell_linksall "$cornell" --links all
bake cornell_spectral "$cornell" --spectral four_sample
for basis in haar linear quadratic; do
  bake "classroom_$basis" "$classroom" --basis "$basis" --points "$work/classroom_points.csv"
done
bake classroom_gathering "$classroom" --solver gathering --points "$work/classroom_points.csv"
bake building_haar "$work/building10k.glb" --points "$work/building10k_points.csv"
bake building2k_paged "$work/building2k.glb" --points "$work/building2k_points.csv" --mesh-cache 2MiB
bake building2k_budget "$work/building2k.glb" --points "$work/building2k_points.csv" --memory-budget 40MiB \
  --checkpoint-interval 0
bake building2k_quadratic "$work/building2k.glb" --points "$work/building2k_points.csv" --basis quadratic
