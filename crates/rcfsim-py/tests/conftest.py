"""Shared fixtures: the repository's root and the command line built from
the same sources (tools/test.sh builds it before pytest runs)."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def cli():
    """Run the rcfsim command line: (exit code, stdout, stderr)."""
    exe = os.environ.get("RCFSIM_BIN", str(ROOT / "target" / "release" / "rcfsim"))
    if not os.path.exists(exe):
        pytest.fail(f"{exe}: build the command line first (cargo build --release), or set RCFSIM_BIN")

    def call(*args, cwd=ROOT):
        p = subprocess.run([exe, *map(str, args)], cwd=cwd, capture_output=True, text=True)
        return p.returncode, p.stdout, p.stderr

    return call
