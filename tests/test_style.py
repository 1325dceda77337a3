"""The code stays as the house rules say: ruff clean and formatted, mypy clean."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(args, cwd=ROOT, capture_output=True, text=True)


@pytest.mark.parametrize("args", [("check", "."), ("format", "--check", ".")], ids=str)
def test_ruff(args):
    ruff = shutil.which("ruff") or str(Path(sys.executable).parent / "ruff")
    proc = run(ruff, *args)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_mypy():
    proc = run(sys.executable, "-m", "mypy", "--ignore-missing-imports", "robosim_cli")
    assert proc.returncode == 0, proc.stdout + proc.stderr
