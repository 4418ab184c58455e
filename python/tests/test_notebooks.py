"""validation/notebooks/*.py (plain Python with `# %%` cells) run as scripts:
each asserts its own claims (the seed paper's figure against the analytic
solution and validation/paper/README.md)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from conftest import REPO

NOTEBOOKS = sorted((REPO / "validation" / "notebooks").glob("*.py"))


def test_there_are_notebooks():
    assert NOTEBOOKS


@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_runs_and_its_checks_pass(notebook, tmp_path):
    text = notebook.read_text()
    assert text.count("# %%") >= 2, "cells are marked with # %%"
    done = subprocess.run(
        [sys.executable, str(notebook)],
        cwd=REPO,
        env={**os.environ, "BITBOUNCE_FIGURES": str(tmp_path), "MPLBACKEND": "Agg"},
        capture_output=True,
        text=True,
        stdin=subprocess.DEVNULL,
        timeout=600,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return
    assert list(tmp_path.glob("*.png")), "the figure is drawn when matplotlib is installed"
