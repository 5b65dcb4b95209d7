"""Shared helpers of the runner's tests: the ``experiments`` command as a user runs it, and the
small selfcheck sweep every test runs (9 jobs of about 5 ms each)."""
from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest



@pytest.fixture(scope="session")
def experiments_command() -> str:
    """The installed console script, found on PATH as after ``source env.sh``."""
    path = shutil.which("experiments")
    assert path, "the experiments command is not on PATH (make setup; source env.sh)"
    return path


@pytest.fixture
def run_cli(experiments_command, tmp_path):
    """Run ``experiments ARGS`` in ``tmp_path``; returns the CompletedProcess."""
    def run(*args: str, env: dict[str, str] | None = None,
            timeout: float = 120.0) -> subprocess.CompletedProcess:
        return subprocess.run([experiments_command, *args], cwd=tmp_path, env=env or os.environ,
                              capture_output=True, text=True, timeout=timeout,
                              stdin=subprocess.DEVNULL)
    return run


@pytest.fixture(scope="session")
def small() -> list[str]:
    """The sweep the tests run: 3 dimensions x 3 seeds, 100,000 points per job."""
    return ["--seeds", "3", "--option", "samples=100000"]


@pytest.fixture(scope="session")
def tables():
    """``tables(out)``: the bytes of ``table.md`` and ``table.csv`` of an output directory."""
    def read(out: Path) -> tuple[bytes, bytes]:
        return (out / "table.md").read_bytes(), (out / "table.csv").read_bytes()
    return read
