#!/bin/bash
# The paper's protocol (configs/paper.toml) as a Slurm job array: each task runs one of N
# shards (`glance experiment --shard K/N`) into its own folder on a shared filesystem, and a
# job that waits for all of them merges the shards into Table I, the study and report.md.
#
#   sbatch deploy/slurm/paper.sbatch              # 8 shards (the --array below)
#   sbatch --array=1-16 deploy/slurm/paper.sbatch # 16 shards
#
# Every trial's seed comes from the plan, so the merged tables are the same bytes as one
# unsharded run. A task that is preempted or times out resumes where it stopped when it is run
# again (`scontrol requeue`): finished trials are kept. Set GLANCE_BIN to the folder of the
# release binaries (`make build`) and EXPERIMENT to the shared output folder.
#SBATCH --job-name=glance-paper
#SBATCH --array=1-8
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=02:00:00
#SBATCH --output=glance-paper-%A_%a.log
set -euo pipefail

GLANCE_BIN=${GLANCE_BIN:-$PWD/target/release}
EXPERIMENT=${EXPERIMENT:-$PWD/experiments/paper-$SLURM_ARRAY_JOB_ID}
CONFIG=${CONFIG:-$PWD/configs/paper.toml}
export PATH="$GLANCE_BIN:$PATH"

count=$SLURM_ARRAY_TASK_COUNT
shard=$SLURM_ARRAY_TASK_ID
mkdir -p "$EXPERIMENT"
# One pipeline per core the task has; the instance keeps tasks that share a node apart.
glance experiment "$CONFIG" --shard "$shard/$count" --lanes "$SLURM_CPUS_PER_TASK" \
    --instance "glance-$SLURM_ARRAY_JOB_ID-$shard" --out "$EXPERIMENT/shard-$shard"

# The first task queues the merge once, to run after every task of the array has succeeded.
if [ "$shard" = "$SLURM_ARRAY_TASK_MIN" ] && [ ! -e "$EXPERIMENT/.merge-queued" ]; then
    touch "$EXPERIMENT/.merge-queued"
    sbatch --dependency="afterok:$SLURM_ARRAY_JOB_ID" --job-name=glance-paper-merge \
        --cpus-per-task=1 --time=00:15:00 --output="$EXPERIMENT/merge.log" \
        --wrap="$GLANCE_BIN/glance experiment merge '$EXPERIMENT/merged' '$EXPERIMENT'/shard-*"
fi
