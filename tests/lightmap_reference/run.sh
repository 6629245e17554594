#!/usr/bin/env bash
# Runs a lightmap-reference script in a venv with the pinned packages of requirements.txt
# (Radiance from PyPI as pyradiance, OpenEXR, numpy): run.sh VENV_DIR SCRIPT.py [ARGS...]
# The venv is made on first use and remade when requirements.txt changes. Exits 77 (ctest's
# skip) when it cannot be made here: no python3-venv, or no PyPI.
set -euo pipefail
readonly venv="$1"
shift
readonly here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
readonly requirements="$here/requirements.txt"
if ! cmp -s "$requirements" "$venv/requirements.txt" 2>/dev/null; then
  rm -rf "$venv"
  if ! python3 -m venv "$venv" >/dev/null 2>&1 ||
     ! "$venv/bin/pip" install -q -r "$requirements" >"$venv.pip.log" 2>&1; then
    echo "cannot install $requirements into a venv (python3-venv, PyPI): not checked; see $venv.pip.log" >&2
    exit 77
  fi
  cp "$requirements" "$venv/requirements.txt"
fi
exec "$venv/bin/python" "$@"
