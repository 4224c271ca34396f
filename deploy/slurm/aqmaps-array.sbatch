#!/bin/bash
# One shard of an aqmaps batch per Slurm array task.
#
#   sbatch [--array=1-N] [--partition=P] aqmaps-array.sbatch OUT BATCH-ARGS...
#
# Array task K of N runs
#
#   aqmaps batch BATCH-ARGS... --out OUT --shard K/N --resume --jobs $SLURM_CPUS_PER_TASK
#
# so the shards together plan every (day, start) pair (or every world of a
# --worlds list) exactly once, each writing OUT/summary-K-of-N.json. OUT must
# be on a file system every node shares. A task that is requeued (node
# failure, preemption: --requeue) or resubmitted resumes: the flights or
# worlds already written and passing the checker are not planned again. When
# every task has succeeded, aqmaps-merge.sbatch (submitted with
# --dependency=afterok:JOBID) merges the shards. The array must be 1-N.
#
# Environment: AQMAPS, the aqmaps binary (default: aqmaps on PATH).
# See README.md, "Running on a cluster".
#SBATCH --job-name=aqmaps-shard
#SBATCH --array=1-4
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --requeue
#SBATCH --output=aqmaps-shard-%A_%a.out
# On a real cluster, name your partition, e.g.:
# #SBATCH --partition=standard
set -euo pipefail

AQMAPS="${AQMAPS:-aqmaps}"
if [ $# -lt 2 ]; then
    echo "usage: sbatch aqmaps-array.sbatch OUT BATCH-ARGS..." >&2
    exit 2
fi
out="$1"
shift
: "${SLURM_ARRAY_TASK_ID:?not running as a Slurm array task (submit with sbatch --array=1-N)}"
if [ "${SLURM_ARRAY_TASK_MIN:-1}" != 1 ]; then
    echo "aqmaps-array: the array must be 1-N, this one starts at ${SLURM_ARRAY_TASK_MIN}" >&2
    exit 2
fi
k="$SLURM_ARRAY_TASK_ID"
n="$SLURM_ARRAY_TASK_COUNT"
echo "aqmaps-array: job ${SLURM_ARRAY_JOB_ID} task ${k} of ${n} (job id ${SLURM_JOB_ID}," \
    "restart ${SLURM_RESTART_COUNT:-0}) on $(hostname) with ${SLURM_CPUS_PER_TASK:-1} CPUs"
mkdir -p "$out"
rc=0
"$AQMAPS" batch "$@" --out "$out" --shard "$k/$n" --resume --jobs "${SLURM_CPUS_PER_TASK:-1}" || rc=$?
summary="$out/summary-$k-of-$n.json"
# 1 (a flight or world failed) and 4 (unreachable sensors) still mean the
# shard finished and wrote its summary: the merge reports those rows. Any
# other failure, or no summary, fails the task (and so the merge's afterok).
if { [ "$rc" -ne 0 ] && [ "$rc" -ne 1 ] && [ "$rc" -ne 4 ]; } || [ ! -f "$summary" ]; then
    echo "aqmaps-array: job ${SLURM_ARRAY_JOB_ID} task ${k}: aqmaps exited ${rc}, no ${summary}" >&2
    exit "$(( rc == 0 ? 1 : rc ))"
fi
echo "aqmaps-array: job ${SLURM_ARRAY_JOB_ID} task ${k}: wrote ${summary} (aqmaps exit ${rc})"
