"""Shared fixtures: the command-line binary the package is compared with, and test colours."""

from __future__ import annotations

import json
import os
import pathlib
import signal
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _binary():
    given = os.environ.get("METAMER_BIN")
    if given:
        return pathlib.Path(given)
    # The newest build: a stale release binary must not stand in for a fresh debug one.
    built = [ROOT / "target" / p / "metamer" for p in ("release", "debug")]
    built = [b for b in built if b.exists()]
    return max(built, key=lambda b: b.stat().st_mtime) if built else None


@pytest.fixture(scope="session")
def cli_path():
    """The ``metamer`` binary. CI builds it first (``cargo test``) and sets METAMER_REQUIRE_CLI,
    so there a missing binary fails instead of skipping."""
    binary = _binary()
    if binary is None or not binary.exists():
        if os.environ.get("METAMER_REQUIRE_CLI"):
            pytest.fail(f"no metamer binary (looked for {binary or 'target/*/metamer'})")
        pytest.skip("no metamer binary: cargo build first, or set METAMER_BIN")
    return binary


@pytest.fixture(scope="session")
def cli(cli_path):
    """Runs ``metamer ARGS…`` and returns its JSON lines as dicts."""
    binary = cli_path

    def run(*args: str):
        done = subprocess.run(
            [str(binary), *args], capture_output=True, text=True, check=False
        )
        if done.returncode != 0:
            raise AssertionError(f"metamer {' '.join(args)} failed: {done.stderr.strip()}")
        return [json.loads(line) for line in done.stdout.splitlines() if line.strip()]

    return run


@pytest.fixture(scope="session")
def seeded_rgb():
    """200 seeded linear-sRGB colours inside the cube (reachable by S ≥ 0 lights and [0, 1]
    reflectances alike)."""
    return np.random.default_rng(7).uniform(0.02, 0.95, size=(200, 3))


@pytest.fixture
def ctrl_c():
    """Python's own Ctrl-C handler for the test: a runner started in the background of a
    non-interactive shell inherits SIGINT ignored, and Python then never raises
    KeyboardInterrupt, whatever the package does."""
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, before)
