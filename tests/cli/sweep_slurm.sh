#!/usr/bin/env bash
# A sweep on a real single-node Slurm cluster: munged, slurmctld and slurmd started here with a private key, socket,
# config (SLURM_CONF), state and free ports (nothing in /etc is touched), a plan over a tiny sample clip submitted
# with packaging/slurm/submit.sh (a throttled array, two tasks per index, a merge job after it), then the same plan
# run locally with GNU parallel and merged: the two tables must be equal but for the measured time columns.
# The daemons are stopped by their pids. Where they cannot start, the test fails and says why; it never skips.
#   sweep_slurm.sh PARALLAX_CLI WORKDIR SOURCE_DIR
set -euo pipefail
cli="$(realpath "$1")"
work="$2"
src="$(realpath "$3")"
rm -rf "$work" && mkdir -p "$work" && cd "$work"
work="$(pwd)"
cluster="$work/cluster"

fail() {
  echo "FAIL: $*" >&2
  for log in "$cluster"/*.log "$cluster"/*.out "$work"/plan/logs/*.out; do
    [ -f "$log" ] && { echo "--- $log" >&2; tail -n 15 "$log" >&2; }
  done
  exit 1
}

# The daemons run in the foreground as this script's children (-F, -D), so that nothing outlives the test even when
# ctest kills it at its timeout; on the way out the jobs are cancelled first, then the daemons stopped by pid.
daemon_pids=()
stop_daemons() {
  if [ -n "${SLURM_CONF:-}" ] && [ ${#daemon_pids[@]} -gt 1 ]; then
    scancel --user=root >/dev/null 2>&1 || true
    for _ in $(seq 1 50); do [ -z "$(squeue -h 2>/dev/null)" ] && break; sleep 0.2; done
  fi
  for pid in ${daemon_pids[@]+"${daemon_pids[@]}"}; do kill "$pid" 2>/dev/null || true; done
  for pid in ${daemon_pids[@]+"${daemon_pids[@]}"}; do wait "$pid" 2>/dev/null || true; done
}
trap stop_daemons EXIT

for tool in munged mungekey munge slurmctld slurmd sbatch sinfo squeue parallel python3; do
  command -v "$tool" >/dev/null || [ -x "/usr/sbin/$tool" ] ||
    fail "$tool is not installed (packaging/install-deps.sh installs slurm-wlm, munge and parallel)"
done
[ "$(id -u)" -eq 0 ] || fail "slurmd must run as root to start jobs (SlurmdUser=root); run the suite as root as CI does"
export PATH="$PATH:/usr/sbin"

# --- the cluster ------------------------------------------------------------------------------------------------
mkdir -p "$cluster/key" "$cluster/state" "$cluster/spool"
chmod 755 "$work" "$cluster"   # munged insists that the socket's folders are reachable by all
chmod 700 "$cluster/key"       # ... and that its key is readable by no one else
mungekey -c -k "$cluster/key/munge.key" || fail "mungekey could not create a key"
chmod 400 "$cluster/key/munge.key"
munged -F --key-file="$cluster/key/munge.key" --socket="$cluster/munge.sock" --pid-file="$cluster/munged.pid" \
  --log-file="$cluster/munged.log" --seed-file="$cluster/munged.seed" > "$cluster/munged.out" 2>&1 &
daemon_pids+=($!)
for _ in $(seq 1 50); do [ -S "$cluster/munge.sock" ] && break; sleep 0.1; done
kill -0 "${daemon_pids[0]}" 2>/dev/null || fail "munged did not start: $(cat "$cluster/munged.out")"
munge -S "$cluster/munge.sock" -n | unmunge -S "$cluster/munge.sock" >/dev/null || fail "munge credentials do not round-trip"

read -r ctld_port slurmd_port < <(python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')
host="$(hostname -s)"
export SLURM_CONF="$cluster/slurm.conf"
cat > "$SLURM_CONF" <<CONF
ClusterName=parallaxtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$cluster/munge.sock
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
StateSaveLocation=$cluster/state
SlurmdSpoolDir=$cluster/spool
SlurmctldLogFile=$cluster/slurmctld.log
SlurmdLogFile=$cluster/slurmd.log
SlurmctldPidFile=$cluster/slurmctld.pid
SlurmdPidFile=$cluster/slurmd.pid
ReturnToService=2
MpiDefault=none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=1000 State=UNKNOWN
PartitionName=batch Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -D > "$cluster/slurmctld.out" 2>&1 &
daemon_pids+=($!)
slurmd -D > "$cluster/slurmd.out" 2>&1 &
daemon_pids+=($!)
sleep 1
for i in 1 2; do
  kill -0 "${daemon_pids[$i]}" 2>/dev/null || fail "$( [ $i -eq 1 ] && echo slurmctld || echo slurmd ) did not start"
done
for _ in $(seq 1 60); do
  [ "$(sinfo -h -o %t 2>/dev/null)" = "idle" ] && break
  sleep 0.5
done
[ "$(sinfo -h -o %t 2>/dev/null)" = "idle" ] || fail "the node did not come up idle within 30 s (sinfo: $(sinfo -h 2>&1))"
echo "cluster: node $host idle (slurmctld port $ctld_port, slurmd port $slurmd_port)"

# --- the plan ---------------------------------------------------------------------------------------------------
"$cli" sample --out clips/a --frames 6 >/dev/null
printf 'clips:\n  - source: sample:clips/a\n' > manifest.yaml
printf 'keys:\n  census.window: {min: 5, max: 9}\n  stereo.algorithm: [census, sad]\n' > space.yaml
"$cli" sweep plan --clips manifest.yaml --space space.yaml --grid --out plan --set threshold.margin_m=4 > plan.txt || fail "sweep plan: $(cat plan.txt)"
tasks="$("$cli" sweep status plan --count)"
[ "$tasks" -eq 7 ] || fail "the plan must hold the base and 3 windows x 2 algorithms, not $tasks tasks"
cp -r plan local   # the same plan, before any result: for the local run

# --- on the cluster: 4 array indices of 2 tasks (the last holds one), 2 at a time, then the merge ------------------
PARALLAX_CLI="$cli" timeout 240 bash "$src/packaging/slurm/submit.sh" plan --throttle 2 --tasks-per-index 2 --wait > submit.txt 2>&1 ||
  fail "submit.sh --wait: $(cat submit.txt)"
cat submit.txt
grep -q "4 indices x 2" submit.txt || fail "submit.sh must pack 7 tasks into 4 indices of 2"
[ "$(find plan/results -name 'trial-*.csv' | wc -l)" -eq 7 ] || fail "every task must leave its result"
[ -s plan/trials.csv ] && [ -s plan/best.yaml ] && [ -s plan/report.md ] || fail "the merge job must write trials.csv, best.yaml, report.md"
grep -q "sweep merge: 7 of 7 tasks" plan/logs/merge-*.out || fail "the merge job's log must report 7 of 7 tasks"
[ "$(ls plan/logs/task-*.out | wc -l)" -eq 4 ] || fail "one log per array index"
for _ in $(seq 1 50); do [ -z "$(squeue -h 2>/dev/null)" ] && break; sleep 0.2; done  # COMPLETING takes a moment
[ -z "$(squeue -h 2>/dev/null)" ] || fail "jobs left in the queue: $(squeue -h)"

# --- the same plan locally, with GNU parallel (docs/tuning.md, a lab without Slurm) ---------------------------------
timeout 120 parallel -j2 "$cli" sweep task local --index {} ::: $(seq 0 $((tasks - 1))) > local.txt || fail "parallel: $(cat local.txt)"
"$cli" sweep merge local > merge.txt || fail "local merge: $(cat merge.txt)"
strip_times() { awk -F, 'NR <= 2 || NF < 3 { print; next } { NF -= 2; print }' OFS=, "$1"; }
if ! diff <(strip_times plan/trials.csv) <(strip_times local/trials.csv); then
  fail "the cluster's table differs from the local run of the same plan"
fi
cmp plan/best.yaml local/best.yaml || fail "best.yaml differs between the cluster and the local run"
# a resubmitted task is skipped
"$cli" sweep task plan --index 3 | grep -q "already done" || fail "a finished task must be skipped"
"$cli" run --source sample:clips/a --config plan/best.yaml --out run --frames 2 >/dev/null || fail "run must accept the merged best.yaml"
echo "PASS: the Slurm sweep's table equals the local run's ($tasks tasks)"
