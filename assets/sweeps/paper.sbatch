#!/bin/bash
# The paper's experiment as a Slurm job array of 4 shards, then the merge (docs/SWEEPS.md).
# Submit from the repository's top folder, where the shared file system holds the binary,
# assets/ and maps/ (Slurm opens the --output logs before the script runs, so their folder
# must exist):
#
#     mkdir -p out/paper-shards
#     jobid=$(sbatch --parsable assets/sweeps/paper.sbatch); jobid=${jobid%%;*}
#     sbatch --dependency=afterok:${jobid} --kill-on-invalid-dep=yes --wrap \
#         "target/release/habitbot experiment merge --out out/paper out/paper-shards/shard-*"
#
# The merge starts when every task has succeeded, and is cancelled if one fails.
# Each array task runs one shard: habitbot takes SLURM_ARRAY_TASK_ID as its index, and --shards
# says how many there are (so that a task resubmitted alone, `sbatch --array=<its index> ...`,
# still runs its own shard). Shards already done are skipped: resubmitting the array is safe too;
# submit the merge again after it. Another experiment, or another count, from the environment
# (the array's range must be 0 … SHARDS − 1):
#
#     sbatch --array=0-99%50 --export=ALL,CONFIG=assets/experiments/study.toml,SHARDS=100,OUT=out/study-shards \
#         --output=out/study-shards/slurm-%A_%a.log assets/sweeps/paper.sbatch
#SBATCH --job-name=habitbot-paper
#SBATCH --array=0-3
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
#SBATCH --output=out/paper-shards/slurm-%A_%a.log

set -euo pipefail
HABITBOT=${HABITBOT:-target/release/habitbot}
CONFIG=${CONFIG:-assets/experiments/paper.toml}
SHARDS=${SHARDS:-4}
OUT=${OUT:-out/paper-shards}
# rayon takes the cores Slurm gave the task.
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-2}
"$HABITBOT" experiment --config "$CONFIG" --shards "$SHARDS" --out "$OUT/shard-${SLURM_ARRAY_TASK_ID}"
