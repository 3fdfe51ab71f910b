#!/bin/bash
# Written by `grancasimir validate --slurm`: merges the shards into DIR's report once every task
# of the array succeeded (submitted with --dependency=afterok:<array job id>).
#SBATCH --job-name=gc-merge
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=/work/shards/data/validation/slurm-demo/run/slurm/merge.out
set -euo pipefail
exec '/work/shards/target/release/grancasimir' validate --merge '/work/shards/data/validation/slurm-demo/run'
