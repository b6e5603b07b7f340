#!/usr/bin/env bash
# Slurm array job: one task per shard of a `comanip simulate` run.
#
#   OUT=/shared/runs/icmi23 sbatch --array=0-3 deploy/slurm/simulate.sbatch
#
# or submit.sh, which also queues the merge after every task succeeded.
# The array must be 0-(N-1) with no step: the shard count is taken from
# SLURM_ARRAY_TASK_COUNT (a `%K` concurrency limit, e.g. --array=0-99%20, is
# fine). OUT must be on a file system every node sees. Other settings
# (STUDY, TRIALS, SEED) are passed through the environment (sbatch exports
# the submitting shell's environment by default, --export=ALL).
#
#SBATCH --job-name=comanip-simulate
#SBATCH --array=0-3
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=01:00:00
#SBATCH --output=comanip-simulate-%A_%a.out
#SBATCH --requeue
set -euo pipefail
# Slurm runs a copy of this script from its spool folder: find run-shard.sh
# from the folder sbatch was called in.
deploy="${DEPLOY_DIR:-$SLURM_SUBMIT_DIR/deploy}"
exec bash "$deploy/run-shard.sh"
