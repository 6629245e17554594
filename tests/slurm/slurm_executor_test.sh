#!/usr/bin/env bash
# End to end with a real single-node Slurm cluster (cluster.sh): `radiosity serve --executor
# slurm` bakes three jobs through sbatch, cancels a fourth with scancel, keeps a fifth through a
# server SIGKILL and restart, and reports a job Slurm killed for exceeding --mem as failed with
# that reason. Exits 77 (skipped, with the reason on
# stderr) where this machine cannot run Slurm: not root, or slurm-wlm/munge not installed.
#   slurm_executor_test.sh RADIOSITY_BINARY SOURCE_DIR SHARED_DATA
set -euo pipefail

readonly radiosity="$1" source_dir="$2" test_data="$3"
readonly work="$(mktemp -d /tmp/radiosity-slurm-test.XXXXXX)"
server_pid=""

cleanup() {
  [[ -n "$server_pid" ]] && kill "$server_pid" 2>/dev/null || true
  bash "$source_dir/tests/slurm/cluster.sh" stop "$work/cluster" || true
}
trap cleanup EXIT

fail() {
  echo "FAIL: $*" >&2
  echo "--- squeue" >&2; squeue -a -o "%i %T %r %M %m" >&2 || true
  echo "--- server log" >&2; tail -n 30 "$work/server.err" >&2 || true
  echo "--- slurmctld log" >&2; tail -n 20 "$work/cluster/log/slurmctld.log" >&2 || true
  exit 1
}

set +e
conf_line="$(bash "$source_dir/tests/slurm/cluster.sh" start "$work/cluster")"
status=$?
set -e
if ((status == 77)); then exit 77; fi
((status == 0)) || fail "the Slurm cluster did not start"
export "$conf_line"

# A command of this script that fails outside a condition (a status call in an assignment) says so,
# with the logs (no errtrace: a failed poll inside a $(...) only leaves the value empty).
trap 'fail "line $LINENO: \"$BASH_COMMAND\" exited $?"' ERR

head -c 32 /dev/urandom | base64 > "$work/token"
"$radiosity" serve --data "$work/data" --listen 127.0.0.1:0 --token-file "$work/token" --executor slurm \
  > "$work/server.out" 2> "$work/server.err" &
server_pid=$!
for _ in $(seq 1 300); do grep -q "^listening on " "$work/server.out" 2>/dev/null && break; sleep 0.1; done
url="$(sed -n 's/^listening on //p' "$work/server.out")"
[[ -n "$url" ]] || fail "the server did not start"
client=(--server "$url" --token-file "$work/token")
cornell="$source_dir/examples/cornell_box.gltf"

job_field() {  # job_field ID FIELD
  "$radiosity" status "$1" --json "${client[@]}" | python3 -c "import json,sys; print(json.load(sys.stdin).get('$2', ''))"
}

echo "== three bakes through sbatch"
pids=()
for i in 1 2 3; do
  "$radiosity" submit "$cornell" --wait "${client[@]}" > "$work/submit$i.out" 2> "$work/submit$i.err" &
  pids+=($!)
done
for i in 1 2 3; do
  wait "${pids[$((i - 1))]}" || fail "bake $i: $(cat "$work/submit$i.err")"
  id="$(head -n 1 "$work/submit$i.out")"
  "$radiosity" fetch "$id" --out "$work/fetched$i" "${client[@]}" > /dev/null
  [[ -s "$work/fetched$i/scene.glb" && -s "$work/fetched$i/lightmaps/page_000.exr" ]] || fail "bake $i: outputs missing"
  ref="$(job_field "$id" executor_ref)"
  [[ "$ref" =~ ^[0-9]+$ ]] || fail "bake $i has no Slurm job id ($ref)"
  echo "bake $i: job $id was Slurm job $ref, succeeded, fetched"
done

echo "== a fourth bake cancelled with scancel"
echo '{"oracle_tolerance": 1e-5, "residual": 0.001}' > "$work/slow.json"
slow="$("$radiosity" submit "$cornell" --spec "$work/slow.json" "${client[@]}")"
for _ in $(seq 1 600); do [[ "$(job_field "$slow" state)" == "running" ]] && break; sleep 0.2; done
[[ "$(job_field "$slow" state)" == "running" ]] ||
  fail "the slow bake never ran: $("$radiosity" status "$slow" --json "${client[@]}"); squeue: $(squeue 2>&1)"
slurm_id="$(job_field "$slow" executor_ref)"
"$radiosity" cancel "$slow" "${client[@]}" > /dev/null
for _ in $(seq 1 300); do [[ "$(job_field "$slow" state)" == "cancelled" ]] && break; sleep 0.2; done
[[ "$(job_field "$slow" state)" == "cancelled" ]] || fail "cancel did not end the job: $(job_field "$slow" state)"
[[ -z "$(squeue -h -j "$slurm_id" -o %T 2>/dev/null | grep -E 'RUNNING|PENDING')" ]] || fail "Slurm job $slurm_id still runs"
echo "cancelled: job $slow (Slurm job $slurm_id) is gone from the queue"

echo "== a server restart keeps a job that runs in Slurm"
restart="$("$radiosity" submit "$cornell" "${client[@]}")"
for _ in $(seq 1 300); do [[ -n "$(job_field "$restart" executor_ref)" ]] && break; sleep 0.2; done
restart_ref="$(job_field "$restart" executor_ref)"
[[ -n "$restart_ref" ]] || fail "the job was never handed to Slurm"
kill -9 "$server_pid"
wait "$server_pid" 2>/dev/null || true
"$radiosity" serve --data "$work/data" --listen 127.0.0.1:0 --token-file "$work/token" --executor slurm \
  > "$work/server.out" 2>> "$work/server.err" &
server_pid=$!
for _ in $(seq 1 300); do grep -q "^listening on " "$work/server.out" 2>/dev/null && break; sleep 0.1; done
url="$(sed -n 's/^listening on //p' "$work/server.out")"
client=(--server "$url" --token-file "$work/token")
for _ in $(seq 1 600); do [[ "$(job_field "$restart" state)" == "succeeded" ]] && break; sleep 0.2; done
[[ "$(job_field "$restart" state)" == "succeeded" ]] ||
  fail "after the restart the job is $("$radiosity" status "$restart" --json "${client[@]}")"
[[ "$(job_field "$restart" executor_ref)" == "$restart_ref" && "$(job_field "$restart" attempts)" == "1" ]] ||
  fail "the restarted server submitted the job again ($(job_field "$restart" executor_ref), attempts $(job_field "$restart" attempts))"
echo "restart: job $restart kept Slurm job $restart_ref through a server SIGKILL and succeeded on its first attempt"

echo "== a bake over its --mem is killed by Slurm and reported"
echo '{"limits": {"memory_mib": 20}}' > "$work/small.json"
if "$radiosity" submit "$test_data/scenes/classroom.glb" --spec "$work/small.json" --wait "${client[@]}" \
     > "$work/oom.out" 2> "$work/oom.err"; then
  fail "a bake over its memory limit succeeded"
fi
oom="$(head -n 1 "$work/oom.out")"
message="$(job_field "$oom" message)"
[[ "$(job_field "$oom" state)" == "failed" ]] || fail "the over-memory job is $(job_field "$oom" state)"
[[ "$message" == *"exceeding its memory limit"* ]] || fail "the message does not say why: $message"
echo "failed as it should: $message"

curl -sf -H "Authorization: Bearer $(cat "$work/token")" "$url/metrics" | grep -q 'radiosity_executor_queue_depth{executor="slurm"}' \
  || fail "/metrics lacks the executor's queue depth"
echo "PASS"
