#!/usr/bin/env bash
# Builds the Python package `macc` and runs its tests on a bare machine: a fresh virtual
# environment (target/python-venv), maturin, pytest, numpy and networkx from PyPI, the abi3 wheel
# built by maturin (release profile) and installed, the `macc` command the tests compare with,
# then `pytest python/tests`. Extra arguments go to pytest. PYTHON picks the interpreter
# (default python3, >= 3.9).
set -euo pipefail
cd "$(dirname "$0")/.."

PYTHON=${PYTHON:-python3}
VENV=target/python-venv
if ! "$PYTHON" -c 'import sys; sys.exit(sys.version_info < (3, 9))'; then
  echo "ERROR: $PYTHON is older than Python 3.9 (set PYTHON to a newer interpreter)" >&2
  exit 1
fi
if ! "$PYTHON" -m venv --help >/dev/null 2>&1; then
  echo "ERROR: $PYTHON has no venv module (on Debian: apt-get install python3-venv)" >&2
  exit 1
fi
rm -rf "$VENV"
"$PYTHON" -m venv "$VENV"
"$VENV/bin/python" -m pip install --quiet --upgrade pip
"$VENV/bin/python" -m pip install --quiet "maturin>=1.9.4,<2" pytest numpy networkx

rm -f target/wheels/macc-*.whl
"$VENV/bin/maturin" build --release --locked --interpreter "$VENV/bin/python" --out target/wheels
"$VENV/bin/python" -m pip install --quiet --force-reinstall target/wheels/macc-*.whl

# The tests replay plans with the command line's `macc validate` and compare reports with
# `macc solve`.
cargo build --locked -p macc
MACC_BIN="$PWD/target/debug/macc" "$VENV/bin/python" -m pytest python/tests "$@"
