"""Shared fixtures: the repository, the CLI binary the package is compared
with (``BITBOUNCE_BIN``, else target/release/bitbounce), and small configs."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
CONFIGS = REPO / "configs"


def cli_binary() -> Path:
    binary = Path(os.environ.get("BITBOUNCE_BIN", REPO / "target" / "release" / "bitbounce"))
    if not binary.is_absolute():
        binary = REPO / binary
    if not binary.is_file():
        pytest.fail(f"the CLI {binary} is not built: cargo build --release -p bitbounce (make python-test does)")
    return binary


@pytest.fixture(scope="session")
def bin_path() -> Path:
    return cli_binary()


def cli(*args: object, cwd: Path | None = None, check: bool = True) -> subprocess.CompletedProcess:
    """Runs the CLI; `check`: fail the test on a non-zero exit."""
    done = subprocess.run(
        [str(cli_binary()), *map(str, args)],
        cwd=cwd,
        capture_output=True,
        text=True,
        stdin=subprocess.DEVNULL,
        timeout=300,
    )
    if check and done.returncode != 0:
        pytest.fail(f"bitbounce {' '.join(map(str, args))} exited {done.returncode}: {done.stderr}")
    return done


def set_args(overrides: dict) -> list:
    """`--set K=V` arguments of an overrides dict (values as bitbounce.load writes them)."""
    from bitbounce import _value_text

    out = []
    for key, value in overrides.items():
        out += ["--set", f"{key}={_value_text(value)}"]
    return out
