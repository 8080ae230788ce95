#!/bin/bash
# The paper's experiment as a Slurm job array of 4 shards, then the merge (docs/SWEEPS.md).
# Submit from the repository's top folder, where the shared file system holds the binary,
# assets/ and maps/ (Slurm opens the --output logs before the script runs, so their folder
# must exist):
#
#     mkdir -p out/paper-shards && sbatch assets/sweeps/paper.sbatch
#
# Each array task runs one shard: habitbot takes SLURM_ARRAY_TASK_ID as its index, and --shards
# says how many there are (so that a task resubmitted alone, `sbatch --array=<its index> ...`,
# still runs its own shard). Shards already done are skipped: resubmitting the array is safe too.
# After a resubmission, submit the merge again (an afterok merge never starts once a task failed).
#SBATCH --job-name=habitbot-paper
#SBATCH --array=0-3
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
#SBATCH --output=out/paper-shards/slurm-%A_%a.log

set -euo pipefail
HABITBOT=${HABITBOT:-target/release/habitbot}
# rayon takes the cores Slurm gave the task.
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-2}
"$HABITBOT" experiment --config assets/experiments/paper.toml \
    --shards 4 --out "out/paper-shards/shard-${SLURM_ARRAY_TASK_ID}"

# The merge is a job of its own, started when every task of the array has succeeded:
#
#     jobid=$(sbatch --parsable assets/sweeps/paper.sbatch)
#     sbatch --dependency=afterok:${jobid} --wrap \
#         "target/release/habitbot experiment merge --out out/paper out/paper-shards/shard-*"
