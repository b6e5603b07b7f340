#!/usr/bin/env bash
# The Parquet reader test of the dataset format (docs/dataset-format.md,
# "Reading a dataset elsewhere"): pyarrow 15 (the oldest tested), the current
# pyarrow, polars and duckdb read a simulated and an imported dataset,
# including a glob over trials/*.parquet that keeps the trial id. Each reader
# set gets its own venv under $READERS_VENV_DIR (default target/readers-venv;
# reused when present). Fails loudly when any reader fails. Run from anywhere:
#   tests/readers/run.sh [path/to/comanip]
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
bin="${1:-$root/target/debug/comanip}"
py="$(command -v python3.11 || command -v python3)"
venvs="${READERS_VENV_DIR:-$root/target/readers-venv}"
work="$(mktemp -d "${TMPDIR:-/tmp}/comanip-readers.XXXXXX")"
trap 'rm -rf "$work"' EXIT

[ -x "$bin" ] || (cd "$root" && cargo build --locked --bin comanip)
"$bin" simulate --study "$root/scenarios/studies/quick.toml" --trials 3 --seed 11 --out "$work/sim" >/dev/null
# The same run in two shards, left unmerged: one glob reads them all.
for i in 0 1; do
  "$bin" simulate --study "$root/scenarios/studies/quick.toml" --trials 3 --seed 11 --shard "$i/2" --out "$work/shards/s$i" >/dev/null
done
fx="$root/dataset/tests/fixtures"
"$bin" import --mapping "$fx/kth_style/mapping.toml" --out "$work/kth" \
  "$fx/kth_style/kth01_ft1.csv" "$fx/kth_style/kth01_ft2.csv" "$fx/kth_style/kth01_mocap.csv" >/dev/null
"$bin" import --mapping "$fx/mapping.toml" --out "$work/lab" "$fx/good_small.csv" >/dev/null

venv() { # name, pip requirements...
  local dir="$venvs/$1"; shift
  if [ ! -x "$dir/bin/python" ]; then
    "$py" -m venv "$dir"
    "$dir/bin/pip" install --quiet --disable-pip-version-check "$@"
  fi
  echo "$dir/bin/python"
}
old="$(venv pyarrow15 'pyarrow==15.*' 'numpy<2')"
new="$(venv current pyarrow polars duckdb)"
"$old" "$root/tests/readers/read.py" --require pyarrow --sharded "$work/shards:$work/sim" "$work/sim" "$work/kth" "$work/lab"
"$new" "$root/tests/readers/read.py" --require pyarrow,polars,duckdb --sharded "$work/shards:$work/sim" "$work/sim" "$work/kth" "$work/lab"

# The Python recognizer of docs/scoring.md, scored by `comanip score`.
"$old" "$root/docs/examples/power_recognizer.py" "$work/sim" "$work/preds.csv"
"$bin" score --data "$work/sim" --predictions "$work/preds.csv" --json "$work/score.json" >"$work/score.txt"
grep -q "macro-F1" "$work/score.txt"
"$old" -c "import json,sys; m=json.load(open(sys.argv[1])); assert m['pipeline']['n_test_trials'] == 3, m" "$work/score.json"
echo "readers: ok"
