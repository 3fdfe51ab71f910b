#!/bin/bash
# Written by `grancasimir validate --slurm` (docs/md-engine.md, "Sharded runs and Slurm"): one
# task per shard; a requeued or preempted task continues its shard from its checkpoints.
#SBATCH --job-name=gc-validate
#SBATCH --array=1-4
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=/work/shards/data/validation/slurm-demo/run/slurm/shard-%a.out
set -euo pipefail
export RAYON_NUM_THREADS="${SLURM_CPUS_PER_TASK:-1}"
echo "$(date -u '+%F %T') task $SLURM_ARRAY_TASK_ID of job ${SLURM_ARRAY_JOB_ID:-?} on $(hostname -s) (restart ${SLURM_RESTART_COUNT:-0})"
exec '/work/shards/target/release/grancasimir' validate --resume '/work/shards/data/validation/slurm-demo/run' --shard "$SLURM_ARRAY_TASK_ID/4"
