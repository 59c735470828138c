"""Shared paths and helpers of the Python package's tests.

The tests run on the repository's own structures (``scenarios/``) and compare with the ``macc``
command, found as ``$MACC_BIN`` or ``target/{release,debug}/macc`` (``python/run-tests.sh``
builds it).
"""

import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = REPO / "scenarios"

# The report keys that hold times (they differ from run to run); every other key is a figure.
TIME_KEYS = {"time_s", "climb", "refinement", "candidates"}


def figures(report: dict) -> dict:
    """A report without its times and the scenario's name."""
    return {k: v for k, v in report.items() if k not in TIME_KEYS and k != "scenario"}


@pytest.fixture(scope="session")
def macc_bin() -> Path:
    """The `macc` command-line binary."""
    candidates = [os.environ.get("MACC_BIN")] if os.environ.get("MACC_BIN") else []
    candidates += [str(REPO / "target" / "release" / "macc"), str(REPO / "target" / "debug" / "macc")]
    for c in candidates:
        if c and Path(c).is_file():
            return Path(c)
    pytest.fail("the macc binary is missing: run `cargo build -p macc` or set MACC_BIN")


@pytest.fixture(scope="session")
def run_cli(macc_bin):
    """Runs `macc ARGS...` and returns the completed process (text output)."""

    def run(*args, check_codes=(0,)):
        proc = subprocess.run(
            [str(macc_bin), *map(str, args)], capture_output=True, text=True, cwd=REPO
        )
        assert proc.returncode in check_codes, (proc.returncode, proc.stderr)
        return proc

    return run
