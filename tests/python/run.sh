#!/usr/bin/env bash
# The Python package's tests: a venv (under target/python-venv, or
# $PYTHON_VENV_DIR), `pip install ./python[test]` (maturin builds the
# extension through the PEP 517 backend of python/pyproject.toml, release
# profile), then `python -m pytest python/tests`. Works from a clean clone
# with CPython >= 3.9, PyPI and a Rust toolchain.
#
#   bash tests/python/run.sh [pytest args...]
#
# PYTHON picks the interpreter (default: python3). The Cargo build of the
# extension goes to python/target (its own workspace), kept between runs.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"
py="${PYTHON:-python3}"
venv="${PYTHON_VENV_DIR:-$root/target/python-venv}"

if [ ! -x "$venv/bin/python" ]; then
    echo "tests/python: creating the venv $venv"
    "$py" -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --upgrade pip
# Not editable: the wheel maturin builds is what a user gets (pip rebuilds
# and reinstalls a local project on every run).
echo "tests/python: pip install ./python[test] (maturin, release build)"
"$venv/bin/python" -m pip install --quiet "./python[test]"
cd "$root"
exec "$venv/bin/python" -m pytest python/tests -q "$@"
