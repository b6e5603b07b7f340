#!/usr/bin/env bash
# One shard of a sharded `comanip simulate` run, as a cluster engine starts it.
#
# The shard index comes from the engine:
#   Slurm array job        SLURM_ARRAY_TASK_ID   (with --array=0-(N-1))
#   Kubernetes Indexed Job JOB_COMPLETION_INDEX  (0 .. completions-1)
# and the shard count from SHARDS, else Slurm's SLURM_ARRAY_TASK_COUNT.
#
# Writes OUT/shard-<index> (a dataset plus shard.json). A shard that is
# already complete (its shard.json is there: simulate renames the folder into
# place only when it is whole) is left alone, so a requeued or retried task
# does not redo or clobber it. Then `comanip merge --out DATASET OUT/shard-*`.
#
# Settings (environment):
#   OUT       shared folder of the run's shards (required)
#   STUDY     study file (default: the built-in icmi23 study)
#   TRIALS    simulate only the first TRIALS trials (default: the whole study)
#   SEED      study seed override (default: the study's)
#   JOBS      worker threads (default: SLURM_CPUS_PER_TASK, else all cores)
#   COMANIP   the comanip binary (default: `comanip` on PATH)
set -euo pipefail

index="${SLURM_ARRAY_TASK_ID:-${JOB_COMPLETION_INDEX:-}}"
count="${SHARDS:-${SLURM_ARRAY_TASK_COUNT:-}}"
if [[ -z "$index" ]]; then
    echo "run-shard.sh: no shard index: set SLURM_ARRAY_TASK_ID (Slurm array job) or JOB_COMPLETION_INDEX (Kubernetes Indexed Job)" >&2
    exit 2
fi
if [[ -z "$count" ]]; then
    echo "run-shard.sh: no shard count: set SHARDS (or run as a Slurm array job, which sets SLURM_ARRAY_TASK_COUNT)" >&2
    exit 2
fi
if [[ -z "${OUT:-}" ]]; then
    echo "run-shard.sh: OUT is not set: the shared folder that receives OUT/shard-<index>" >&2
    exit 2
fi

dir="$OUT/shard-$index"
if [[ -f "$dir/shard.json" ]]; then
    echo "run-shard.sh: $dir is already complete; nothing to do"
    exit 0
fi

args=(simulate --shard "$index/$count" --out "$dir")
[[ -n "${STUDY:-}" ]] && args+=(--study "$STUDY")
[[ -n "${TRIALS:-}" ]] && args+=(--trials "$TRIALS")
[[ -n "${SEED:-}" ]] && args+=(--seed "$SEED")
jobs="${JOBS:-${SLURM_CPUS_PER_TASK:-}}"
[[ -n "$jobs" ]] && args+=(--jobs "$jobs")

mkdir -p "$OUT"
exec "${COMANIP:-comanip}" "${args[@]}"
