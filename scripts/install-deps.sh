#!/usr/bin/env bash
# Installs what building and testing radiosity needs on Debian 12: the compiler and build tools,
# the libraries (see docs/development.md, "Which library does what"), Node.js with three.js for
# the viewer (viewer/, built into share/radiosity/viewer) and, for the tests, the glTF validator
# and the browser test's puppeteer-core and chromium. Safe to run again: apt-get runs only when a
# package is missing, npm only when a folder's package-lock.json changed since its last install.
set -euo pipefail

readonly repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# --build-only: what building the `radiosity` command needs (three.js for its viewer included),
# nothing for the tests (the container image, deploy/Dockerfile).
build_only=false
[[ "${1:-}" == "--build-only" ]] && build_only=true
readonly build_packages=(
  g++ cmake ninja-build pkg-config
  libembree-dev libopenvdb-dev libboost-iostreams-dev libopenexr-dev libtinygltf-dev
  libsqlite3-dev libglm-dev libcpp-httplib-dev nlohmann-json3-dev libtbb-dev libstb-dev
)
readonly test_packages=(
  libgtest-dev libbenchmark-dev
  # for the tests of jobs/ and deploy/: a single-node Slurm cluster, systemd-analyze, buildah,
  # and Python for the Kubernetes manifest check
  slurm-wlm munge systemd buildah debootstrap python3 python3-venv curl
  # deploy/nginx's test: nginx in front of the server, with a certificate made by openssl
  nginx-light openssl
  # the viewer's browser test (tests/browser): headless Chromium, driven by puppeteer-core
  chromium
)
packages=("${build_packages[@]}")
$build_only || packages+=("${test_packages[@]}")
# Node.js from another source (e.g. NodeSource's nodejs, which bundles npm and conflicts with
# Debian's npm package) is fine: the Debian packages are installed only when node or npm is missing.
readonly node_packages=(nodejs npm)

as_root() {
  if [[ "$(id -u)" -eq 0 ]]; then
    "$@"
  elif command -v sudo >/dev/null; then
    sudo "$@"
  else
    echo "install-deps.sh: run as root (or install sudo) to install: ${missing[*]}" >&2
    exit 1
  fi
}

is_installed() {
  dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"
}

missing=()
for package in "${packages[@]}"; do
  is_installed "$package" || missing+=("$package")
done
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  missing+=("${node_packages[@]}")
fi

if ((${#missing[@]} > 0)); then
  echo "install-deps.sh: installing ${missing[*]}"
  as_root apt-get update
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}"
else
  echo "install-deps.sh: all Debian packages present"
fi

# `npm ci` in a folder whose package-lock.json differs from the one its last install recorded.
npm_install_in() {
  local dir="$1" stamp="$1/node_modules/.radiosity-installed-lock"
  if [[ -f "$stamp" ]] && cmp -s "$dir/package-lock.json" "$stamp"; then
    echo "install-deps.sh: $dir/node_modules up to date"
  else
    echo "install-deps.sh: npm ci in $dir"
    (cd "$dir" && npm ci --no-audit --no-fund)
    cp "$dir/package-lock.json" "$stamp"
  fi
}

npm_install_in "$repo_root/viewer"
$build_only || npm_install_in "$repo_root/tests/tools"
