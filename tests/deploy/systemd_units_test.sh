#!/usr/bin/env bash
# deploy/systemd units pass `systemd-analyze verify` with no complaint at all (unknown keys and
# sandbox options only warn, so any output fails the test). They are verified in a scratch root
# holding the system's units, the built radiosity at /usr/local/bin, and the nightly script at
# /opt/radiosity/tests/nightly/run, as the units expect. Exits 77 without systemd-analyze (1 under CI=true).
#   systemd_units_test.sh RADIOSITY_BINARY SOURCE_DIR
set -euo pipefail
readonly radiosity="$1" source_dir="$2"
# shellcheck source=../skip.sh
source "$(dirname "${BASH_SOURCE[0]}")/../skip.sh"
command -v systemd-analyze >/dev/null || skip "systemd-analyze not installed (apt-get install systemd): cannot verify the units"
readonly root="$(mktemp -d /tmp/radiosity-units.XXXXXX)"
trap 'rm -rf "$root"' EXIT
mkdir -p "$root/usr/local/bin" "$root/etc/systemd/system" "$root/usr/lib/systemd" "$root/opt"
cp -a /lib/systemd/system "$root/usr/lib/systemd/"
cp "$radiosity" "$root/usr/local/bin/radiosity"
mkdir -p "$root/opt/radiosity/build" "$root/opt/radiosity/tests/nightly"
if [[ -x "$source_dir/tests/nightly/run" ]]; then
  cp "$source_dir/tests/nightly/run" "$root/opt/radiosity/tests/nightly/run"
else
  # tests/nightly/run comes with the stability issue; until then the nightly units are checked
  # against an executable at its path, so that everything else in them is verified.
  printf '#!/bin/sh\nexit 0\n' > "$root/opt/radiosity/tests/nightly/run"
  chmod +x "$root/opt/radiosity/tests/nightly/run"
  echo "note: tests/nightly/run is not in the checkout yet; verified against an executable at its path"
fi
status=0
for unit in radiosity.service radiosity-nightly.service radiosity-nightly.timer; do
  cp "$source_dir/deploy/systemd/$unit" "$root/etc/systemd/system/"
  if ! output="$(systemd-analyze verify --root="$root" "/etc/systemd/system/$unit" 2>&1)" || [[ -n "$output" ]]; then
    echo "FAIL: $unit: ${output:-systemd-analyze failed}" >&2
    status=1
  else
    echo "ok: $unit"
  fi
done
grep -q '^NoNewPrivileges=yes' "$source_dir/deploy/systemd/radiosity.service" &&
  grep -q '^ProtectSystem=strict' "$source_dir/deploy/systemd/radiosity.service" &&
  grep -q '^PrivateTmp=yes' "$source_dir/deploy/systemd/radiosity.service" &&
  grep -q '^User=radiosity' "$source_dir/deploy/systemd/radiosity.service" || { echo "FAIL: sandbox options missing" >&2; status=1; }
exit $status
