"""Shared fixtures: the repository, the `appraise` binary the package is
checked against, and running it."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "examples").glob("*.jsonl"))


@pytest.fixture(scope="session")
def cli() -> pathlib.Path:
    """The command line of this checkout (`APPRAISE_BIN`, else
    target/debug/appraise, built when missing)."""
    given = os.environ.get("APPRAISE_BIN")
    if given:
        return pathlib.Path(given)
    binary = ROOT / "target" / "debug" / "appraise"
    if not binary.exists():
        subprocess.run(["cargo", "build", "--locked", "--bin", "appraise"], cwd=ROOT, check=True)
    return binary


@pytest.fixture
def run_cli(cli):
    """Run the command line; returns (status, stdout, stderr)."""

    def run(*args, cwd=ROOT):
        p = subprocess.run([str(cli), *map(str, args)], cwd=cwd, capture_output=True, text=True)
        return p.returncode, p.stdout, p.stderr

    return run
