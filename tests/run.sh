#!/usr/bin/env bash
# The tests beyond `cargo test`, the second half of the README's test command
# (`cargo test --workspace --locked && tests/run.sh`, which `.ci/run` runs
# as written): the Parquet reader test (pyarrow 15 and current, polars,
# duckdb in venvs), the Python package's tests (a venv,
# `pip install ./python[test]`, pytest) and every command of the guide
# (docs/guide.md). Needs the debug `comanip` that `cargo test` builds,
# CPython 3.11 with pip and PyPI. Run from anywhere:
#   tests/run.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
tests/readers/run.sh target/debug/comanip
tests/python/run.sh
# Every command of docs/guide.md, in order (needs the venv made above).
tests/guide/run.sh target/debug/comanip
