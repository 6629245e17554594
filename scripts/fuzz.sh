#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang and runs each for a bounded time
# (FUZZ_SECONDS, 20 by default; as many at once as there are cores) from its committed seed
# corpus in tests/fuzz/corpus/<target>, with the dictionary tests/fuzz/<target>.dict where there is one.
# New inputs go to a scratch corpus under build-fuzz/, never into the committed one. Exits
# non-zero when a target crashes; libFuzzer then leaves the crashing input in build-fuzz/.
#
#   bash scripts/fuzz.sh [TARGET...]
set -euo pipefail

readonly repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
readonly build_dir="$repo_root/build-fuzz"
readonly seconds="${FUZZ_SECONDS:-20}"
find_clang() { command -v clang++-14 || command -v clang++ || true; }
if [[ -z "$(find_clang)" && "$(id -u)" -eq 0 ]]; then
  # Only the fuzz build needs clang, so install-deps.sh leaves it out.
  apt-get update
  DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends clang-14 libclang-rt-14-dev
fi
readonly clang="$(find_clang)"
if [[ -z "$clang" ]]; then
  echo "fuzz.sh: clang++ not found (as root: apt-get install clang-14 libclang-rt-14-dev)" >&2
  exit 1
fi

cmake -S "$repo_root" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER="$clang" -DRADIOSITY_FUZZ=ON >/dev/null
cmake --build "$build_dir" --parallel "$(nproc)"

targets=("$@")
if ((${#targets[@]} == 0)); then
  for source in "$repo_root"/tests/fuzz/*_fuzz.cpp; do
    targets+=("$(basename "$source" .cpp)")
  done
fi

# Runs one target; its output goes to build-fuzz/TARGET.log and its exit status to TARGET.rc.
fuzz_one() {
  local target="$1" status=0
  local seeds="$repo_root/tests/fuzz/corpus/${target%_fuzz}"
  local scratch="$build_dir/corpus/${target%_fuzz}"
  local dict="$repo_root/tests/fuzz/${target%_fuzz}.dict" options=()
  [[ -f "$dict" ]] && options+=("-dict=$dict")
  mkdir -p "$scratch"
  echo "fuzz.sh: $target for ${seconds} s from $seeds"
  (cd "$build_dir" && "./tests/fuzz/$target" -max_total_time="$seconds" -rss_limit_mb=2048 \
      -timeout=10 -print_final_stats=1 "${options[@]}" "$scratch" "$seeds") >"$build_dir/$target.log" 2>&1 || status=$?
  echo "$status" >"$build_dir/$target.rc"
}

# A libFuzzer process is one thread: the targets run side by side, one per core.
readonly cores="$(nproc)"
running=0
for target in "${targets[@]}"; do
  if ((running >= cores)); then
    wait -n
    running=$((running - 1))
  fi
  rm -f "$build_dir/$target.rc"
  fuzz_one "$target" &
  running=$((running + 1))
done
wait

failed=0
for target in "${targets[@]}"; do
  log="$build_dir/$target.log"
  if [[ "$(cat "$build_dir/$target.rc" 2>/dev/null)" != 0 ]]; then
    tail -n 60 "$log" >&2
    echo "fuzz.sh: $target failed (the input is in $build_dir, crash-*/timeout-*/oom-*)" >&2
    failed=1
    continue
  fi
  echo "fuzz.sh: $target"
  grep -E "^(stat::number_of_executed_units|stat::peak_rss_mb|Done)" "$log" || tail -n 3 "$log"
done
((failed == 0)) || exit 1
echo "fuzz.sh: all targets ran without a crash"
