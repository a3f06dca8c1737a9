"""Shared helpers: the repository root and the texfrac command line to compare against."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]


def texfrac_binary() -> Path:
    """The command line: $TEXFRAC, or the workspace's release build."""
    path = Path(os.environ.get("TEXFRAC", REPO / "target" / "release" / "texfrac"))
    if not path.exists():
        pytest.fail(f"{path} not found: build it with `cargo build --release` or set TEXFRAC")
    return path


def run_cli(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    """Runs `texfrac ARGS` from the repository root, capturing its output as text."""
    done = subprocess.run(
        [str(texfrac_binary()), *args], capture_output=True, text=True, cwd=REPO
    )
    if check and done.returncode != 0:
        pytest.fail(f"texfrac {' '.join(args)} failed ({done.returncode}): {done.stderr}")
    return done
