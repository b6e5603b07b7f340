#!/usr/bin/env bash
# Runs every code block of docs/guide.md in order, so the guide cannot rot:
# ```sh blocks in bash (with -euo pipefail) with the comanip binary on the
# PATH, ```python blocks in the Python package's venv (the one
# tests/python/run.sh makes: target/python-venv, or $PYTHON_VENV_DIR), all in
# one scratch folder that links the repository's scenarios/, docs/ and
# dataset/. ```text blocks are shown, not run. Fails on the first block
# that fails, naming its line in the guide.
#   tests/guide/run.sh [path/to/comanip]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="${1:-$root/target/debug/comanip}"
venv="${PYTHON_VENV_DIR:-$root/target/python-venv}"
[ -x "$bin" ] || (cd "$root" && cargo build --locked --bin comanip)
if [ ! -x "$venv/bin/python" ]; then
    echo "tests/guide: no Python venv at $venv (run tests/python/run.sh first)" >&2
    exit 1
fi
work="$(mktemp -d "${TMPDIR:-/tmp}/comanip-guide.XXXXXX")"
trap 'rm -rf "$work"' EXIT
for d in scenarios docs dataset; do ln -s "$root/$d" "$work/$d"; done
mkdir "$work/bin"
ln -s "$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")" "$work/bin/comanip"
cd "$work"
PATH="$work/bin:$venv/bin:$PATH" "$venv/bin/python" "$root/tests/guide/run_blocks.py" "$root/docs/guide.md"
