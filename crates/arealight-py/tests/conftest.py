"""Shared fixtures: the command-line tool the values are checked against."""

import os
import pathlib
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def cli() -> str:
    """Path of the `arealight` binary: $AREALIGHT_CLI, else target/release or target/debug.

    Missing is a failure, not a skip: the comparisons are the point of the suite.
    """
    candidates = [os.environ.get("AREALIGHT_CLI")]
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    candidates += [str(target / "release" / "arealight"), str(target / "debug" / "arealight")]
    for candidate in candidates:
        if candidate and os.access(candidate, os.X_OK):
            return candidate
    found = shutil.which("arealight")
    if found:
        return found
    pytest.fail(
        "the arealight command-line tool was not found: build it with "
        "`cargo build -p arealight-cli --release` or set AREALIGHT_CLI"
    )


def run(cli: str, *args: str, stdin: str = "") -> subprocess.CompletedProcess:
    """Runs the tool, returning the finished process (output as text)."""
    return subprocess.run(
        [cli, *args], input=stdin, capture_output=True, text=True, timeout=600, check=False
    )
