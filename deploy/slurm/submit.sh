#!/usr/bin/env bash
# Submit a sharded run: the array job of N shards, then the merge, which
# Slurm starts only when every array task ended with exit code 0.
#
#   OUT=/shared/runs/icmi23 DATASET=/shared/data/icmi23 SHARDS=16 \
#       deploy/slurm/submit.sh
#
# Run from the repository's root (the jobs find deploy/ from SLURM_SUBMIT_DIR).
set -euo pipefail
: "${OUT:?set OUT, a shared folder for the shards}"
: "${DATASET:?set DATASET, the merged dataset folder}"
shards="${SHARDS:-4}"
here="$(cd "$(dirname "$0")" && pwd)"
array=$(sbatch --parsable --array="0-$((shards - 1))" "$here/simulate.sbatch")
array="${array%%;*}" # --parsable prints "jobid[;cluster]"
merge=$(sbatch --parsable --dependency="afterok:$array" "$here/merge.sbatch")
echo "array job $array ($shards shards into $OUT), merge job ${merge%%;*} (into $DATASET)"
