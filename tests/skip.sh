# Sourced by the shell tests. skip REASON: exit 77 (ctest's SKIP_RETURN_CODE) saying why the
# test cannot run here; under CI=true (.ci/run sets it) exit 1 instead, since a tool missing on
# CI is CI's fault and a skip there would pass unseen.
skip() {
  if [[ "${CI:-}" == "true" ]]; then
    echo "FAILED: CI=true and this test cannot run: $*" >&2
    exit 1
  fi
  echo "SKIPPED: $*" >&2
  exit 77
}
