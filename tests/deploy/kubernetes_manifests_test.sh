#!/usr/bin/env bash
# deploy/kubernetes manifests against the Kubernetes API schemas (kubernetes-validate, strict:
# no unknown fields), and what the manifests promise: the bake Job's retry, deadline and
# clean-up, a non-root server probed on /healthz, a Service that selects it, valid names.
# Exits 77 where kubernetes-validate cannot be installed (no python3-venv, no PyPI); 1 under CI=true.
#   kubernetes_manifests_test.sh SOURCE_DIR SCRATCH_DIR
set -euo pipefail
readonly source_dir="$1" scratch="$2"
readonly venv="$scratch/kubernetes-validate-venv"
# shellcheck source=../skip.sh
source "$(dirname "${BASH_SOURCE[0]}")/../skip.sh"
if [[ ! -x "$venv/bin/kubernetes-validate" ]]; then
  if ! python3 -m venv "$venv" >/dev/null 2>&1 || ! "$venv/bin/pip" install -q kubernetes-validate >/dev/null 2>&1; then
    skip "cannot install kubernetes-validate from PyPI into a venv (python3-venv, network): not checked"
  fi
fi
"$venv/bin/kubernetes-validate" --strict --kubernetes-version 1.29.0 "$source_dir"/deploy/kubernetes/*.yaml
"$venv/bin/python" - "$source_dir/deploy/kubernetes" <<'PY'
import glob, re, sys, yaml
docs = [d for f in sorted(glob.glob(sys.argv[1] + "/*.yaml")) for d in yaml.safe_load_all(open(f)) if d]
by_kind = {}
for d in docs:
    by_kind.setdefault(d["kind"], []).append(d)
    name = d["metadata"]["name"]
    assert re.fullmatch(r"[a-z0-9]([-a-z0-9]*[a-z0-9])?", name) and len(name) <= 63, f"bad name {name}"
job = by_kind["Job"][0]["spec"]
for key in ("backoffLimit", "activeDeadlineSeconds", "ttlSecondsAfterFinished"):
    assert isinstance(job.get(key), int) and job[key] >= 0, f"Job lacks {key}"
assert job["template"]["spec"]["restartPolicy"] == "Never"
deployment = by_kind["Deployment"][0]
pod = deployment["spec"]["template"]["spec"]
assert pod["securityContext"]["runAsNonRoot"] is True
container = pod["containers"][0]
assert container["readinessProbe"]["httpGet"]["path"] == "/healthz"
assert any(a.startswith("--token-file=") for a in container["args"]), "the server must require a token"
assert deployment["spec"]["replicas"] == 1 and deployment["spec"]["strategy"]["type"] == "Recreate"
labels = deployment["spec"]["template"]["metadata"]["labels"]
selector = by_kind["Service"][0]["spec"]["selector"]
assert all(labels.get(k) == v for k, v in selector.items()), "the Service selects no server pod"
print("manifest checks passed:", ", ".join(sorted(f"{k} x{len(v)}" for k, v in by_kind.items())))
PY
