#!/bin/bash
# Merges the shards of an aqmaps-array.sbatch run once they have all
# succeeded:
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID aqmaps-merge.sbatch OUT
#
# runs `aqmaps merge OUT -o OUT/summary.json` and prints the summary: the one
# an unsharded run prints (timings aside). It refuses, naming the file, a
# missing, duplicated or foreign shard summary.
#
# Environment: AQMAPS, the aqmaps binary (default: aqmaps on PATH).
#SBATCH --job-name=aqmaps-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:10:00
#SBATCH --output=aqmaps-merge-%j.out
# #SBATCH --partition=standard
set -euo pipefail

AQMAPS="${AQMAPS:-aqmaps}"
if [ $# -ne 1 ]; then
    echo "usage: sbatch --dependency=afterok:JOBID aqmaps-merge.sbatch OUT" >&2
    exit 2
fi
echo "aqmaps-merge: job ${SLURM_JOB_ID:-none} on $(hostname): merging $1"
exec "$AQMAPS" merge "$1" -o "$1/summary.json"
