#!/usr/bin/env bash
# A real single-node Slurm on this machine, running the 731 real days as a
# 4-task job array plus the merge job, checked against one unsharded run.
#
#   sudo bash deploy/slurm/test-local.sh
#
# As root it installs Debian's slurm-wlm and munge if they are missing
# (apt-get; daemons are not started by the packages), generates a munge key
# and a slurm.conf in a temporary directory (this host as SlurmctldHost and
# as the one node, CPUs=2, proctrack/linuxproc, task/none, no accounting),
# starts munged, slurmctld and slurmd, submits aqmaps-array.sbatch for
# 2020-01-01..2021-12-31 from 55.944425,-3.188396 in 4 shards and
# aqmaps-merge.sbatch with --dependency=afterok, waits, and checks that
#   - every task's output file aqmaps-shard-JOBID_K.out names the array's
#     job ID and its SLURM_ARRAY_TASK_ID K,
#   - the merged summary equals an unsharded `aqmaps batch` run's (timings
#     aside), and every flight file is byte-identical.
# Exits 0 only then. The cluster is always shut down (trap), and the
# temporary directory removed unless KEEP=1.
#
# Environment: AQMAPS (the binary; default: cargo build --release and use
# target/release/aqmaps), DATA (default ../shared/webserver beside the
# repository), SHARDS (default 4), FROM / TO (default the two real years),
# KEEP=1 to keep the temporary directory. Two 731-day batches: about 3
# minutes on two free cores; not part of `cargo test` or CI.
set -euo pipefail

repo="$(cd "$(dirname "$0")/../.." && pwd)"
DATA="${DATA:-$repo/../shared/webserver}"
SHARDS="${SHARDS:-4}"
FROM="${FROM:-2020-01-01}"
TO="${TO:-2021-12-31}"
START="55.944425,-3.188396"
t_begin=$(date +%s)

say() { echo "test-local: $*"; }
die() { echo "test-local: FAIL: $*" >&2; exit 1; }

[ "$(id -u)" = 0 ] || die "run as root (it installs packages and starts Slurm's daemons)"
[ -d "$DATA/maps" ] || die "no real data in $DATA (set DATA=...)"
DATA="$(cd "$DATA" && pwd)"

# --- packages --------------------------------------------------------------
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null \
    || ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
    say "installing slurm-wlm and munge (apt-get)"
    # Keep the packages from starting their own daemons.
    made_policy=0
    if [ ! -e /usr/sbin/policy-rc.d ]; then
        printf '#!/bin/sh\nexit 101\n' > /usr/sbin/policy-rc.d
        chmod +x /usr/sbin/policy-rc.d
        made_policy=1
    fi
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
    if [ "$made_policy" = 1 ]; then rm -f /usr/sbin/policy-rc.d; fi
fi
say "$(slurmctld -V), $(munged --version 2>&1 | head -n1)"

# --- the binary ------------------------------------------------------------
if [ -z "${AQMAPS:-}" ]; then
    say "building aqmaps (release)"
    (cd "$repo" && cargo build --release --quiet)
    AQMAPS="$repo/target/release/aqmaps"
fi
AQMAPS="$(cd "$(dirname "$AQMAPS")" && pwd)/$(basename "$AQMAPS")"
export AQMAPS

# --- a private cluster -----------------------------------------------------
T="$(mktemp -d /tmp/aqmaps-slurm.XXXXXX)"
chmod 755 "$T"
pids=()
jobs_submitted=()
cleanup() {
    local rc=$?
    set +e
    if [ "${#jobs_submitted[@]}" -gt 0 ] && [ -f "$T/slurm.conf" ]; then
        SLURM_CONF="$T/slurm.conf" scancel "${jobs_submitted[@]}" 2>/dev/null
    fi
    for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
        kill "${pids[$i]}" 2>/dev/null
    done
    for pid in "${pids[@]}"; do
        wait "$pid" 2>/dev/null
    done
    if [ "$rc" -ne 0 ]; then
        for log in "$T"/slurmctld.log "$T"/slurmd.log "$T"/munged.log; do
            [ -f "$log" ] && { echo "--- last lines of $log"; tail -n 15 "$log"; }
        done
    fi
    if [ "${KEEP:-0}" = 1 ]; then
        say "kept $T"
    else
        rm -rf "$T"
    fi
    say "cluster stopped; $(( $(date +%s) - t_begin )) s in all; exit $rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

mkdir -p "$T/munge" "$T/state" "$T/spool" "$T/logs" "$T/out" "$T/single"
chmod 700 "$T/munge"
dd if=/dev/urandom of="$T/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$T/munge/munge.key"
munged --force --key-file="$T/munge/munge.key" --socket="$T/munge/munge.socket" \
    --pid-file="$T/munge/munged.pid" --log-file="$T/munged.log" \
    --seed-file="$T/munge/munged.seed" --foreground > "$T/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 50); do [ -S "$T/munge/munge.socket" ] && break; sleep 0.1; done
[ -S "$T/munge/munge.socket" ] || die "munged did not start"
munge --socket="$T/munge/munge.socket" -n | unmunge --socket="$T/munge/munge.socket" >/dev/null \
    || die "munge cannot encode and decode a credential"

host="$(hostname -s)"
port=$(( 20000 + RANDOM % 20000 ))
cat > "$T/slurm.conf" <<CONF
ClusterName=aqmapstest
SlurmctldHost=${host}(127.0.0.1)
SlurmctldPort=${port}
SlurmdPort=$(( port + 1 ))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$T/munge/munge.socket
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
ReturnToService=2
SlurmdParameters=config_overrides
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MinJobAge=600
NodeName=${host} NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=local Nodes=${host} Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$T/slurm.conf"
slurmctld -D -i -f "$SLURM_CONF" > "$T/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" -N "$host" > "$T/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 100); do
    state="$(sinfo -h -N -o '%t' 2>/dev/null | head -n1 || true)"
    [ "$state" = idle ] && break
    sleep 0.2
done
[ "${state:-}" = idle ] || die "the node did not come up idle (state: ${state:-none})"
say "Slurm is up: controller and node ${host} (2 CPUs), port ${port}"

# --- the array and the merge ---------------------------------------------
t0=$(date +%s)
array=$(cd "$T/logs" && sbatch --parsable --array="1-${SHARDS}" \
    "$repo/deploy/slurm/aqmaps-array.sbatch" "$T/out" \
    --from "$FROM" --to "$TO" --start "$START" --data "$DATA")
array="${array%%;*}"
jobs_submitted+=("$array")
say "submitted array job ${array} (tasks 1-${SHARDS})"
merge_out=$(cd "$T/logs" && timeout 3600 sbatch --parsable --wait --kill-on-invalid-dep=yes \
    --dependency="afterok:${array}" "$repo/deploy/slurm/aqmaps-merge.sbatch" "$T/out") \
    || die "the merge job failed or never ran (did a shard fail?): $(ls "$T/logs")"
merge_job="${merge_out%%;*}"
t1=$(date +%s)
say "array ${array} and merge job ${merge_job} finished in $(( t1 - t0 )) s"

for k in $(seq "$SHARDS"); do
    f="$T/logs/aqmaps-shard-${array}_${k}.out"
    [ -f "$f" ] || die "no output file $f"
    grep -q "job ${array} task ${k} of ${SHARDS} " "$f" \
        || die "$f does not name job ${array} task ${k}: $(head -n1 "$f")"
    say "$(basename "$f"): $(head -n1 "$f")"
done
grep -h "^aqmaps-merge:\|^flights\|^legal\|^complete\|^moves" "$T/logs/aqmaps-merge-${merge_job}.out" \
    | sed 's/^/test-local:   /' || true
[ -f "$T/out/summary.json" ] || die "the merge job wrote no summary.json"

# --- one unsharded run ----------------------------------------------------
say "one unsharded run of the same batch"
"$AQMAPS" batch --from "$FROM" --to "$TO" --start "$START" --data "$DATA" \
    --out "$T/single" --json > "$T/single.json"
t2=$(date +%s)
say "unsharded run: $(( t2 - t1 )) s"

python3 - "$T/single.json" "$T/out/summary.json" <<'PY'
import json, sys
TIMINGS = {"wall_seconds", "mean_plan_seconds", "median_plan_seconds", "max_plan_seconds", "mean_bound_seconds"}
def untimed(path):
    with open(path) as f:
        v = json.load(f)
    for k in TIMINGS:
        v.pop(k, None)
    for r in v["per_flight"]:
        r.pop("plan_seconds", None)
        r.pop("bound_seconds", None)
    return v
a, b = untimed(sys.argv[1]), untimed(sys.argv[2])
if a != b:
    keys = [k for k in a if a.get(k) != b.get(k)]
    sys.exit(f"test-local: FAIL: merged summary differs from the unsharded one in {keys}")
print(f"test-local: merged summary equals the unsharded one: {a['flights']} flights, "
      f"{a['legal']} legal, {a['complete']} complete, mean {a['mean_moves']:.2f} moves, "
      f"median {a['median_moves']}, p95 {a['p95_moves']}, max {a['max_moves']}")
PY
diff -r -q -x 'summary*.json' -x batch-inputs.json "$T/single" "$T/out" >/dev/null \
    || die "flight files differ between the shards and the unsharded run"
say "all $(ls "$T/single" | wc -l) flight files are byte-identical"
say "PASS"
