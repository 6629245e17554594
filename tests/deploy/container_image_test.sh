#!/usr/bin/env bash
# deploy/Dockerfile builds with Debian's buildah (chroot isolation, vfs storage: no daemon, no
# privileges beyond root) and `radiosity --help` runs inside the image, as its non-root user.
# The debian:12 base comes from a registry when one answers, otherwise from debootstrap and a
# Debian mirror. Exits 77, saying why, where this machine cannot build images (1 under CI=true).
#   container_image_test.sh SOURCE_DIR SCRATCH_DIR
set -euo pipefail
readonly source_dir="$1" scratch="$2"
readonly base="docker.io/library/debian:12" image="localhost/radiosity:test"
# shellcheck source=../skip.sh
source "$(dirname "${BASH_SOURCE[0]}")/../skip.sh"

command -v buildah >/dev/null || skip "this machine cannot build images: buildah is not installed (apt-get install buildah)"
[[ "$(id -u)" -eq 0 ]] || skip "this machine cannot build images: buildah with chroot isolation and vfs storage needs root here"
bah=(buildah --storage-driver vfs)

if ! "${bah[@]}" inspect --type image "$base" >/dev/null 2>&1; then
  if ! pull_error="$(timeout 60 "${bah[@]}" pull -q "$base" 2>&1)"; then
    echo "no registry answers ($(echo "$pull_error" | tail -n 1)); building $base with debootstrap"
    command -v debootstrap >/dev/null || skip "this machine cannot build images: cannot pull $base and debootstrap is not installed"
    rootfs="$scratch/debian12-rootfs"
    rm -rf "$rootfs"
    debootstrap --variant=minbase bookworm "$rootfs" http://deb.debian.org/debian >"$scratch/debootstrap.log" 2>&1 ||
      skip "this machine cannot build images: cannot pull $base, and debootstrap cannot reach a Debian mirror (see $scratch/debootstrap.log)"
    ctr="$("${bah[@]}" from scratch)"
    mnt="$("${bah[@]}" mount "$ctr")"
    cp -a "$rootfs/." "$mnt/"
    "${bah[@]}" umount "$ctr" >/dev/null
    "${bah[@]}" commit -q "$ctr" "$base" >/dev/null
    "${bah[@]}" rm "$ctr" >/dev/null
    rm -rf "$rootfs"
  fi
fi

# A host that trusts more than Debian's roots (a TLS-intercepting proxy's CA) lends its bundle to
# the build's npm; the image keeps none of it.
ca_bundle=/etc/ssl/certs/ca-certificates.crt
ca_args=()
[[ -r "$ca_bundle" ]] && ca_args=(-v "$ca_bundle:/run/host-ca.crt:ro" --build-arg NODE_EXTRA_CA_CERTS=/run/host-ca.crt)

echo "building $image from deploy/Dockerfile"
"${bah[@]}" bud --isolation chroot --pull=false --layers=false -q "${ca_args[@]}" -f "$source_dir/deploy/Dockerfile" -t "$image" "$source_dir" \
  >"$scratch/image-build.log" 2>&1 || { tail -n 40 "$scratch/image-build.log" >&2; echo "FAIL: the image does not build" >&2; exit 1; }

ctr="$("${bah[@]}" from "$image")"
trap '"${bah[@]}" rm "$ctr" >/dev/null 2>&1 || true' EXIT
help="$("${bah[@]}" run --isolation chroot "$ctr" -- radiosity --help)"
[[ "$help" == usage:\ radiosity* ]] || { echo "FAIL: radiosity --help in the image printed: $help" >&2; exit 1; }
user="$("${bah[@]}" run --isolation chroot "$ctr" -- id -u)"
[[ "$user" == "10001" ]] || { echo "FAIL: the image runs as uid $user, not the radiosity user 10001" >&2; exit 1; }
echo "ok: the image builds; 'radiosity --help' runs in it as uid $user"
