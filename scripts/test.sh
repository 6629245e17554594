#!/usr/bin/env bash
# Installs, builds (Release, -Werror) and runs every test in build/ but the container image
# build (label "container", about 10 minutes on 2 cores: `ctest --test-dir build -L container`).
set -euo pipefail

readonly repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo_root"

bash scripts/install-deps.sh
bash scripts/build.sh
echo "test.sh: installed and built in ${SECONDS} s"
ctest --test-dir build --output-on-failure -j2 -LE container
