"""Shared helpers: the repository root, the release CLI to compare with, and a reader of its CSV files."""

import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def cli_binary() -> Path:
    """The `grancasimir` binary of this checkout ($GRANCASIMIR_BIN, else target/release/grancasimir)."""
    return Path(os.environ.get("GRANCASIMIR_BIN", ROOT / "target" / "release" / "grancasimir"))


@pytest.fixture(scope="session")
def cli():
    """Run the command line from the repository root; returns the completed process."""
    binary = cli_binary()
    if not binary.is_file():
        pytest.fail(f"{binary} not found: build it with `cargo build --release` (python/ci.sh does)")

    def run(*args, check=True):
        done = subprocess.run(
            [str(binary), *map(str, args)], cwd=ROOT, capture_output=True, text=True, timeout=600
        )
        if check and done.returncode != 0:
            raise AssertionError(f"grancasimir {' '.join(map(str, args))} failed:\n{done.stderr}")
        return done

    return run


def read_csv(path):
    """A CSV file of the command line: `#` lines skipped, then the header; columns as arrays (floats parsed
    exactly: the CLI writes the shortest round-trip form) or lists of str where a column is not numeric."""
    lines = [line for line in Path(path).read_text().splitlines() if not line.startswith("#")]
    header = lines[0].split(",")
    rows = [line.split(",") for line in lines[1:]]
    columns = {}
    for i, name in enumerate(header):
        cells = [row[i] for row in rows]
        try:
            columns[name] = np.array([float(c) for c in cells])
        except ValueError:
            columns[name] = cells
    return columns


def assert_bitwise(actual, expected, what=""):
    """Equal float for float, NaN where NaN (no tolerance)."""
    actual = np.asarray(actual, dtype=float).ravel()
    expected = np.asarray(expected, dtype=float).ravel()
    assert actual.shape == expected.shape, f"{what}: shapes {actual.shape} and {expected.shape}"
    same = (actual == expected) | (np.isnan(actual) & np.isnan(expected))
    assert same.all(), f"{what}: {(~same).sum()} values differ, first at {np.argmin(same)}: " \
        f"{actual[~same][:3]} vs {expected[~same][:3]}"


def close(a, b, relative):
    return math.isclose(a, b, rel_tol=relative)
