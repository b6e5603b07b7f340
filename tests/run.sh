#!/usr/bin/env bash
# The whole test suite, as the README gives it and `.ci/run` calls it:
# the Rust workspace's tests, the Parquet reader test (pyarrow 15 and
# current, polars, duckdb in venvs) and the Python package's tests (a venv,
# `pip install ./python[test]`, pytest) and every command of the guide
# (docs/guide.md). Needs a Rust toolchain, CPython
# 3.11 with pip and PyPI. Run from anywhere:
#   tests/run.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
cargo test --workspace --locked
tests/readers/run.sh target/debug/comanip
tests/python/run.sh
# Every command of docs/guide.md, in order (needs the venv made above).
tests/guide/run.sh target/debug/comanip
