"""Shared fixtures: the repository root as working directory (so model paths and their
labels are the CLI's), and the `spanfe` binary to compare against."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def at_repository_root(monkeypatch):
    monkeypatch.chdir(ROOT)


@pytest.fixture(scope="session")
def spanfe_bin():
    """The CLI: $SPANFE_BIN, or target/release/spanfe of this repository."""
    path = pathlib.Path(os.environ.get("SPANFE_BIN", ROOT / "target" / "release" / "spanfe"))
    if not path.is_file():
        pytest.fail(
            f"no spanfe binary at {path}: run `cargo build --release` or set SPANFE_BIN",
            pytrace=False,
        )
    return str(path)


@pytest.fixture(scope="session")
def cli(spanfe_bin):
    """Runs `spanfe ARGS --format json` from the repository root; returns the parsed JSON."""

    def run(*args):
        out = subprocess.run(
            [spanfe_bin, *args, "--format", "json"],
            cwd=ROOT,
            check=True,
            capture_output=True,
            text=True,
        )
        return json.loads(out.stdout)

    return run


@pytest.fixture(scope="session")
def cli_error(spanfe_bin):
    """Runs a failing `spanfe ARGS`; returns (exit code, the one-line message)."""

    def run(*args):
        out = subprocess.run([spanfe_bin, *args], cwd=ROOT, capture_output=True, text=True)
        assert out.returncode != 0, f"spanfe {' '.join(args)} succeeded"
        line = out.stderr.strip()
        assert line.startswith("spanfe: ") and "\n" not in line, line
        return out.returncode, line[len("spanfe: ") :]

    return run
