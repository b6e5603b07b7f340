#!/usr/bin/env bash
# Slurm job: merge the shards of OUT into DATASET once every array task
# succeeded (submit.sh queues it with --dependency=afterok:<array job id>).
#
#   OUT=/shared/runs/icmi23 DATASET=/shared/data/icmi23 \
#       sbatch --dependency=afterok:123456 deploy/slurm/merge.sbatch
#
#SBATCH --job-name=comanip-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=2G
#SBATCH --time=00:30:00
#SBATCH --output=comanip-merge-%j.out
set -euo pipefail
: "${OUT:?set OUT, the folder of the shards}"
: "${DATASET:?set DATASET, the merged dataset folder}"
exec "${COMANIP:-comanip}" merge --out "$DATASET" "$OUT"/shard-*
